"""onset_latency: trigger rising edge → wrist speed crossing a threshold, on synthetic step signals."""
from __future__ import annotations

import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.onset_latency import onset_latencies

FS = 100.0
T = np.arange(0, 10.0, 1 / FS)


def _ramps(starts, slope=0.5, duration=1.0):
    """Speed [m/s]: zero, then a linear rise at ``slope`` [m/s²] from each start for ``duration`` s."""
    v = np.zeros_like(T)
    for s in starts:
        inside = (T >= s) & (T < s + duration)
        v[inside] = slope * (T[inside] - s)
    return v


def test_latency_is_the_time_from_edge_to_threshold_crossing():
    v = _ramps([2.0, 6.0])                            # crosses 0.02 m/s 40 ms after each start
    got = onset_latencies([1.7, 5.5], T, v, threshold=0.02)
    assert got.latencies == pytest.approx((0.3 + 0.04, 0.5 + 0.04), abs=1e-9)
    assert (got.already_moving, got.no_onset, got.edges) == (0, 0, 2)


def test_a_speed_step_between_samples_is_located_by_interpolation():
    v = np.where(T >= 3.0, 0.1, 0.0)                  # 0 → 0.1 m/s between 2.99 and 3.00 s
    got = onset_latencies([2.5], T, v, threshold=0.05)
    assert got.latencies == pytest.approx((0.495,), abs=1e-9)


def test_an_edge_while_already_moving_has_no_latency():
    v = _ramps([1.0], duration=3.0)
    got = onset_latencies([2.0], T, v, threshold=0.02)
    assert (got.latencies, got.already_moving, got.no_onset) == ((), 1, 0)


def test_an_edge_without_movement_in_the_window_is_no_onset():
    v = _ramps([5.0])
    got = onset_latencies([1.0, 4.0], T, v, threshold=0.02, max_latency=2.0)
    assert got.no_onset == 1 and got.latencies == pytest.approx((1.04,))


def test_edges_outside_the_record_are_not_judged():
    got = onset_latencies([-1.0, 20.0], T, _ramps([2.0]))
    assert got.edges == 0


def test_bad_input_is_refused():
    with pytest.raises(InvalidInput, match='threshold'):
        onset_latencies([1.0], T, _ramps([2.0]), threshold=float('nan'))
    with pytest.raises(InvalidInput, match='finite'):
        onset_latencies([float('nan')], T, _ramps([2.0]))
    with pytest.raises(InvalidInput, match='increasing'):
        onset_latencies([1.0], T[::-1], _ramps([2.0]))
