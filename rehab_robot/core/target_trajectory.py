"""The passive-mode setpoint between IK targets: position, velocity and acceleration at control time.

The IK targets come at 100 Hz (every 10 ms) while the controller runs at 500 Hz. Tracking the
10 ms staircase itself makes the PID kick every fifth period and leaves it no feed-forward: the
trajectory's velocity and acceleration are what computed-torque feed-forward needs (eq. 19's
M·θ̈d term, computed_torque.py). So the targets are treated as samples of a smooth trajectory:
the quadratic through the last three stamped targets (Newton's divided differences, any spacing)
gives q_d(t), q̇_d(t), q̈_d(t), extrapolated from the newest sample to the control time t by at
most ``max_extrapolation`` (beyond it the setpoint stops there: a late target must not carry the
arm further on a guess). Samples further apart than ``max_gap`` start a new trajectory (a restart
or a dropped stream): until three close samples are in, the derivatives are zero (a one-sample
"trajectory" is a hold, two give a constant velocity).
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError, InvalidInput
from .joint_vector import N_JOINTS, joint_vector


@dataclass(frozen=True, kw_only=True)
class TrajectoryConfig:
    """max_extrapolation [s]: furthest the setpoint runs ahead of the newest target; max_gap [s]: a
    longer pause between targets starts a new trajectory (derivatives from zero)."""
    max_extrapolation: float = 0.02
    max_gap: float = 0.035

    def __post_init__(self) -> None:
        for name in ('max_extrapolation', 'max_gap'):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ConfigurationError(name, value, 'must be within [0, 1] s')


@dataclass(frozen=True, kw_only=True)
class Setpoint:
    """Where the joints should be at t: position [m | rad], velocity [m/s | rad/s], acceleration [m/s² | rad/s²]."""
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


class TargetTrajectory:
    """The last three targets (stamp [s], q) and the quadratic through them."""

    def __init__(self, config: TrajectoryConfig | None = None):
        self.config = config or TrajectoryConfig()
        self._samples: deque[tuple[float, np.ndarray]] = deque(maxlen=3)

    def reset(self) -> None:
        self._samples.clear()

    @property
    def newest_stamp(self) -> float | None:
        return self._samples[-1][0] if self._samples else None

    def add(self, stamp: float, q) -> None:
        """A target ``q`` [m | rad] stamped ``stamp`` [s]. The same stamp again is ignored (the node
        hands the newest target every period); an older one, or a non-finite stamp, is InvalidInput."""
        if not math.isfinite(stamp):
            raise InvalidInput('target stamp [s]', stamp, 'must be finite')
        q = joint_vector('targets', q)
        if self._samples:
            last = self._samples[-1][0]
            if stamp == last:
                return
            if stamp < last:
                raise InvalidInput('target stamp [s]', stamp, f'older than the previous target ({last} s)')
            if stamp - last > self.config.max_gap:
                self._samples.clear()
        self._samples.append((float(stamp), q))

    def at(self, t: float) -> Setpoint:
        """The setpoint at control time ``t`` [s] (InvalidInput before the first target)."""
        if not self._samples:
            raise InvalidInput('target trajectory', None, 'no target yet')
        if not math.isfinite(t):
            raise InvalidInput('time [s]', t, 'must be finite')
        t2, q2 = self._samples[-1]
        zero = np.zeros(N_JOINTS)
        if len(self._samples) == 1:
            return Setpoint(position=q2.copy(), velocity=zero, acceleration=zero.copy())
        t1, q1 = self._samples[-2]
        d21 = (q2 - q1) / (t2 - t1)                     # first divided difference at the newest pair
        if len(self._samples) == 2:
            acc = zero
        else:
            t0, q0 = self._samples[0]
            d10 = (q1 - q0) / (t1 - t0)
            acc = 2.0 * (d21 - d10) / (t2 - t0)          # 2 × the second divided difference
        tau = min(max(t - t2, 0.0), self.config.max_extrapolation)
        # q(t) = q2 + (d21 + ½·acc·(t2 − t1))·τ + ½·acc·τ² is the Newton form of the same quadratic
        v2 = d21 + 0.5 * acc * (t2 - t1)
        position = q2 + v2 * tau + 0.5 * acc * tau * tau
        velocity = v2 + acc * tau
        if t - t2 > self.config.max_extrapolation:      # stopped at the cap: no motion is expected any more
            return Setpoint(position=position, velocity=zero, acceleration=zero.copy())
        return Setpoint(position=position, velocity=velocity, acceleration=acc.copy())
