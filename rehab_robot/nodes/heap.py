"""The garbage collector's pauses in a loop node: start-up's objects frozen out of its walks.

A full (generation 2) collection walks every object the process holds, and a node with Pinocchio,
SciPy and rclpy loaded holds a lot. Measured in a real-time session: 44-68 ms full collections in
sim_hardware, each one a stale /joint_states at the controller (50 ms limit). :func:`freeze_heap` after
start-up takes what start-up built out of the collector's walks, so a full collection walks only what
the loop created since.
"""
from __future__ import annotations

import gc


def freeze_heap() -> int:
    """Collect garbage, then move every object alive now to the collector's permanent generation
    (``gc.freeze``): later collections, full ones included, skip them. Call it once start-up (or a late
    start-up step such as building a model) is over; refcounting still frees frozen objects, and the
    collector keeps working on everything created later. Returns how many objects are frozen in all."""
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()
