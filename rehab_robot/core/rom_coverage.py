"""Which share of the human range of motion the exoskeleton can follow.

Poses are drawn uniformly (seeded) in the joint-angle box of a RangeOfMotion (human_arm convention),
mapped to S, E, W by the human arm's forward kinematics, and solved by the batch IK: the share of
poses that solve is the coverage; the failures are counted by IkStatus so a geometry change can be
judged by what it fixes. Three shoulder movements are also reported on their own (the arm moving in
one plane, elbow at 90°, no axial rotation): flexion, abduction and horizontal adduction.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .human_arm import HumanArm, RangeOfMotion, forward_batch
from .ik import IkSolver, IkStatus


@dataclass(frozen=True, kw_only=True)
class RomCoverage:
    """``share`` of ``samples`` poses solved; ``failures`` by IkStatus name; per-movement covered
    ranges [rad] (``movements``: name → (lowest, highest) angle of the contiguous solved range
    around the neutral pose, or None)."""
    samples: int
    share: float
    failures: dict[str, int]
    movements: dict[str, tuple[float, float] | None]


def _movement_range(solver: IkSolver, arm: HumanArm, plane: float, elevations: np.ndarray):
    n = len(elevations)
    S, E, W = forward_batch(arm, np.full(n, plane), elevations, np.zeros(n), np.full(n, math.pi / 2))
    ok = solver.solve_batch(S, E, W).ok
    if not ok.any():
        return None
    solved = elevations[ok]
    return float(solved.min()), float(solved.max())


def rom_coverage(solver: IkSolver, arm: HumanArm, rom: RangeOfMotion | None = None,
                 samples: int = 20000, seed: int = 0) -> RomCoverage:
    """The coverage of ``rom`` (default: a typical adult's) by ``solver`` for ``arm``."""
    rom = rom or RangeOfMotion()
    angles = rom.sample(np.random.default_rng(seed), samples)
    status = solver.solve_batch(*forward_batch(arm, **angles)).status
    failures = {s.name: int(np.sum(status == s)) for s in IkStatus if s != IkStatus.OK and np.any(status == s)}
    elevations = np.linspace(0.0, math.pi, 181)
    movements = {
        'flexion (elevation in the sagittal plane)': _movement_range(solver, arm, math.pi / 2, elevations),
        'abduction (elevation in the frontal plane)': _movement_range(solver, arm, 0.0, elevations),
        'horizontal adduction (plane at 90° elevation)': _plane_range(solver, arm, rom),
    }
    return RomCoverage(samples=samples, share=float(np.mean(status == IkStatus.OK)), failures=failures,
                       movements=movements)


def _plane_range(solver: IkSolver, arm: HumanArm, rom: RangeOfMotion):
    planes = np.linspace(-math.pi / 2, rom.plane_max, 221)
    n = len(planes)
    S, E, W = forward_batch(arm, planes, np.full(n, math.pi / 2), np.zeros(n), np.full(n, math.pi / 2))
    ok = solver.solve_batch(S, E, W).ok
    return (float(planes[ok].min()), float(planes[ok].max())) if ok.any() else None
