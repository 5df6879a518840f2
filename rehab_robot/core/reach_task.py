"""Point-to-point reaching (the FEL paper's PCST, eq. 3.21, in 3-D): the wrist moves between two points.

A lap is one trial out and back: from A = shoulder + ``start_offset`` to B = shoulder + ``end_offset``
in ``period``/2 along a straight line with the minimum-jerk profile σ(s) = 10s³ − 15s⁴ + 6s⁵, then back
to A in ``period``/2 the same way. Every movement starts and ends at rest (zero velocity and
acceleration), so trials can follow each other without a pause. The task lasts laps·period.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput
from .minimum_jerk import minimum_jerk


@dataclass(frozen=True, kw_only=True)
class ReachTask:
    """The two wrist points as offsets from the shoulder [m, world axes], the trial time [s] and count."""
    start_offset: tuple[float, float, float] = (0.0, 0.30, -0.15)
    end_offset: tuple[float, float, float] = (0.10, 0.45, 0.05)
    period: float = 4.0
    laps: int = 1

    def __post_init__(self) -> None:
        for name in ('start_offset', 'end_offset'):
            value = getattr(self, name)
            if len(value) != 3 or not all(math.isfinite(v) for v in value):
                raise InvalidInput(name, value, 'must be three finite numbers [m]')
        if not math.dist(self.start_offset, self.end_offset) >= 0.01:
            raise InvalidInput('end_offset', self.end_offset, 'must be at least 1 cm from start_offset')
        if not 0.5 <= self.period <= 600.0:
            raise InvalidInput('period', self.period, 'must be within [0.5, 600] s')
        if not (isinstance(self.laps, int) and 1 <= self.laps <= 1000):
            raise InvalidInput('laps', self.laps, 'must be an integer within [1, 1000]')

    @property
    def duration(self) -> float:
        """How long the task takes [s]."""
        return self.laps * self.period


def wrist_target(task: ReachTask, shoulder, t) -> tuple[np.ndarray, np.ndarray]:
    """Wrist target positions [m] and velocities [m/s] (each N×3, world) at times ``t`` [s] in [0, duration]."""
    t = np.atleast_1d(np.asarray(t, float))
    if not (np.all(np.isfinite(t)) and t.min() >= 0.0 and t.max() <= task.duration):
        raise InvalidInput('t', (float(np.min(t)), float(np.max(t))), f'must lie within [0, {task.duration}] s')
    a = np.asarray(shoulder, float) + task.start_offset
    b = np.asarray(shoulder, float) + task.end_offset
    half = task.period / 2.0
    into = np.minimum(t - task.period * np.minimum(np.floor(t / task.period), task.laps - 1), task.period)
    back = into > half
    s = np.where(back, into - half, into)
    out_leg, back_leg = minimum_jerk(a, b, half, s), minimum_jerk(b, a, half, s)
    pos = np.where(back[:, None], back_leg.position, out_leg.position)
    vel = np.where(back[:, None], back_leg.velocity, out_leg.velocity)
    return pos, vel


def lap_of(task: ReachTask, t: float) -> int:
    """The lap (1 … laps) under way at time ``t`` [s]."""
    return int(min(task.laps, math.floor(t / task.period) + 1))
