"""The circle-drawing task (Tsai et al. §V): a 24 cm circle in a frontal (x-z) plane in front of the
shoulder, at shoulder height, drawn clockwise as the patient sees it.

The patient looks along +y with x to their right and z up, so the wrist target is
p(φ) = c + r·(sin(φ0 + φ)·x̂ + cos(φ0 + φ)·ẑ): φ0 = 0 starts at the top (12 o'clock) and growing φ
moves it to the patient's right (3 o'clock) — clockwise for them (angular velocity along +y).

The phase φ(t) starts and stops at rest: during the first and last ``ramp_time`` seconds its rate
follows the minimum-jerk scaling σ (eq. 3.21) from 0 to the cruise rate 2π/period and back, so the
wrist's velocity and acceleration are continuous and zero at both ends. The whole task lasts
laps·period + ramp_time.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from . import human_arm
from .errors import InvalidInput
from .minimum_jerk import scaling, scaling_integral


class ElbowStrategy(enum.Enum):
    """How the arm's redundancy (the elbow's swivel about the shoulder-wrist axis) is resolved."""
    MINIMUM_MOVEMENT = 'minimum_movement'   # the paper's passive mode: nearest the previous elbow
    FIXED_SWIVEL = 'fixed_swivel'           # the same swivel (CircleTask.swivel) at every pose


@dataclass(frozen=True, kw_only=True)
class CircleTask:
    """Circle geometry [m], timing [s] and where the drawing starts [rad, clock angle from the top].

    ``centre`` None puts the centre ``depth`` in front of the shoulder at shoulder height (x = the
    shoulder's x); a given ``centre`` [m, world] overrides that and ``depth`` is then unused.
    ``swivel`` [rad] is the elbow's swivel at the first pose (0 = hanging lowest); after it the elbow
    moves as little as possible (MINIMUM_MOVEMENT, passive mode) or keeps that swivel (FIXED_SWIVEL).
    Minimum movement is greedy, so it does not close: for the default patient the swivel drifts by
    about −0.8 rad per lap (the elbow climbs inward); use FIXED_SWIVEL for long sessions.
    """
    diameter: float = 0.24
    depth: float = 0.45
    centre: tuple[float, float, float] | None = None
    period: float = 8.0
    laps: float = 1.0
    ramp_time: float = 2.0
    start_angle: float = 0.0
    swivel: float = 0.0
    elbow: ElbowStrategy = ElbowStrategy.MINIMUM_MOVEMENT
    clockwise: bool = True   # as the patient sees it; False mirrors the path about the vertical diameter

    def __post_init__(self) -> None:
        for name, lo, hi in (('diameter', 0.01, 1.0), ('depth', 0.05, 1.0), ('period', 0.5, 600.0),
                             ('laps', 0.05, 1000.0), ('ramp_time', 0.0, 600.0)):
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise InvalidInput(name, value, f'must be within [{lo}, {hi}]')
        if not self.ramp_time <= self.laps * self.period:
            raise InvalidInput('ramp_time', self.ramp_time,
                               f'the start and stop ramps must fit in laps·period = {self.laps * self.period} s')
        for name in ('start_angle', 'swivel'):
            if not math.isfinite(getattr(self, name)):
                raise InvalidInput(name, getattr(self, name), 'must be finite [rad]')
        if self.centre is not None and (len(self.centre) != 3 or not all(math.isfinite(v) for v in self.centre)):
            raise InvalidInput('centre', self.centre, 'must be three finite numbers [m]')

    @property
    def duration(self) -> float:
        """How long the task takes [s]."""
        return self.laps * self.period + self.ramp_time

    def centre_for(self, shoulder) -> np.ndarray:
        """The circle's centre [m] for a shoulder at ``shoulder`` [m]."""
        if self.centre is not None:
            return np.asarray(self.centre, float)
        return np.asarray(shoulder, float) + np.array([0.0, self.depth, 0.0])

    def times(self, rate: float) -> np.ndarray:
        """Sample times [s] from 0 to the end (included) at ``rate`` [Hz]."""
        if not 0.1 <= rate <= 10000.0:
            raise InvalidInput('rate', rate, 'must be within [0.1, 10000] Hz')
        n = int(math.floor(self.duration * rate + 1e-9))
        t = np.arange(n + 1) / rate
        return t if t[-1] >= self.duration - 1e-12 else np.append(t, self.duration)


def phase(task: CircleTask, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Phase φ [rad], its rate [rad/s] and acceleration [rad/s²] at times ``t`` [s] in [0, duration]."""
    t = np.atleast_1d(np.asarray(t, float))
    if not (np.all(np.isfinite(t)) and t.min() >= 0.0 and t.max() <= task.duration):
        raise InvalidInput('t', (float(np.min(t)), float(np.max(t))), f'must lie within [0, {task.duration}] s')
    w0, tr, end = 2.0 * math.pi / task.period, task.ramp_time, task.duration
    total = 2.0 * math.pi * task.laps
    phi = w0 * (tr / 2.0 + (t - tr))
    rate = np.full_like(t, w0)
    acc = np.zeros_like(t)
    if tr > 0.0:
        start, stop = t < tr, t > end - tr
        s = t[start] / tr
        sig, dsig = scaling(s)[:2]
        phi[start], rate[start], acc[start] = w0 * tr * scaling_integral(s), w0 * sig, w0 / tr * dsig
        s = (end - t[stop]) / tr
        sig, dsig = scaling(s)[:2]
        phi[stop], rate[stop], acc[stop] = total - w0 * tr * scaling_integral(s), w0 * sig, -w0 / tr * dsig
    return phi, rate, acc


def wrist_target(task: CircleTask, shoulder, t) -> tuple[np.ndarray, np.ndarray]:
    """Wrist target positions [m] and velocities [m/s] (each N×3, world) at times ``t`` [s]."""
    phi, rate, _ = phase(task, t)
    c = task.centre_for(shoulder)
    r = task.diameter / 2.0
    a = task.start_angle + phi
    sa, ca = np.sin(a), np.cos(a)
    mirror = 1.0 if task.clockwise else -1.0   # counter-clockwise = the path mirrored in x about c
    zero = np.zeros_like(a)
    pos = c + r * np.column_stack([mirror * sa, zero, ca])
    vel = r * rate[:, None] * np.column_stack([mirror * ca, zero, -sa])
    return pos, vel


def arm_poses(task: CircleTask, arm: human_arm.HumanArm, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shoulder, elbow and wrist [m] (each N×3) following the circle at times ``t`` [s], the elbow by
    the task's ElbowStrategy from its initial swivel. Raises WristOutOfReach when the circle leaves
    the arm's reach."""
    W, _ = wrist_target(task, arm.shoulder, t)
    E = np.empty_like(W)
    previous = None
    tracking = task.elbow is ElbowStrategy.MINIMUM_MOVEMENT
    for i, w in enumerate(W):
        pose = human_arm.inverse(arm, w, previous_elbow=previous, swivel=task.swivel)
        E[i] = pose.elbow
        if tracking:
            previous = pose.elbow
    S = np.broadcast_to(np.asarray(arm.shoulder, float), W.shape).copy()
    return S, E, W
