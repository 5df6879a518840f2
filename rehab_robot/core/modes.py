"""The passive/active mode switch (paper §IV, Fig. 8): where the PID's setpoint comes from.

* PASSIVE: the robot drives the patient along the IK targets (severe paresis).
* ACTIVE: the robot follows the patient's volition: the EMG-gated impedance target (eq. 23).
* HOLD: the robot stays at the pose it had when HOLD began (start-up, pauses, after a re-arm).

A switch never makes the setpoint jump: active mode seeds its target with the setpoint in force,
and after every switch the setpoint moves to the new mode's target at no more than
``transition_speed`` per joint, so the PID's torque changes by at most about K_p·speed·dt per step.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum

import numpy as np

from . import control_defaults as defaults
from .errors import ConfigurationError, InvalidInput
from .arm_follower import ArmFollower, IncrementalFollower
from .impedance import GatedImpedanceTarget, direction_gates
from .joint_vector import N_JOINTS, check_dt, joint_vector


class Mode(Enum):
    """Rehabilitation mode (the switch of the paper's Fig. 8, plus HOLD)."""
    PASSIVE = 'passive'
    ACTIVE = 'active'
    HOLD = 'hold'


@dataclass(frozen=True, kw_only=True)
class ModeConfig:
    """transition_speed per joint [m/s | rad/s]: how fast the setpoint moves to a new mode's target."""
    transition_speed: tuple[float, ...] = defaults.TRANSITION_SPEED

    def __post_init__(self) -> None:
        if len(self.transition_speed) != N_JOINTS or not all(0.0 < v < np.inf for v in self.transition_speed):
            raise ConfigurationError('transition_speed', self.transition_speed, f'needs {N_JOINTS} finite values > 0')


class ModeSwitch:
    """Chooses and smooths the PID setpoint. ``reset`` before use; ``request`` a mode any time."""

    def __init__(self, config: ModeConfig | None = None, impedance: GatedImpedanceTarget | None = None,
                 follower: ArmFollower | None = None):
        """``follower``: active mode's targets become the IK of the arm pose the gated target describes
        (arm_follower.py); without it the joints no movement gates keep their targets."""
        self.config = config or ModeConfig()
        self.impedance = impedance or GatedImpedanceTarget()
        self.follower = None if follower is None else IncrementalFollower(follower)
        self._speed = np.asarray(self.config.transition_speed, dtype=float)
        self.mode = Mode.HOLD
        self._pending: Mode | None = None
        self.setpoint: np.ndarray | None = None
        self.hold_pose: np.ndarray | None = None
        self.transitioning = False

    def reset(self, q) -> None:
        """Start in HOLD at the measured pose ``q`` [m | rad] (also used after a re-arm)."""
        q = joint_vector('q', q)
        self.mode = Mode.HOLD
        self._pending = None
        self.setpoint = q.copy()
        self.hold_pose = q.copy()
        self.transitioning = False

    @property
    def next_mode(self) -> Mode:
        """The mode the next step will run in (a pending request, else the current mode)."""
        return self._pending if self._pending is not None else self.mode

    def request(self, mode: Mode) -> None:
        """Switch to ``mode`` at the next step (a typed Mode; anything else is InvalidInput)."""
        if not isinstance(mode, Mode):
            raise InvalidInput('mode', mode, f'must be one of {[m.name for m in Mode]}')
        self._pending = mode

    def _raw_target(self, q, targets, tau, triggers, dt) -> np.ndarray:
        if self.mode is Mode.PASSIVE:
            if targets is None:
                raise InvalidInput('targets', None, 'passive mode needs the IK joint targets')
            return targets
        if self.mode is Mode.ACTIVE:
            previous = q if self.impedance.target is None else self.impedance.target
            return self._follow(self.impedance.step(q, tau, triggers, dt), previous)
        return self.hold_pose

    def _follow(self, target: np.ndarray, previous: np.ndarray) -> np.ndarray:
        """Active mode's target with the follower's redundancy resolution (the impedance law goes on
        from it); a resolved target outside the allowed range is not taken: ``previous`` stays."""
        if self.follower is None:
            return target
        resolved = self.follower.step(target, previous)
        if not self.impedance.allows(resolved):
            resolved = previous
            self.follower.reset()
        self.impedance.retarget(resolved)
        return resolved.copy()

    def step(self, *, q, targets, interaction_torque, triggers: Mapping[str, bool], dt: float) -> np.ndarray:
        """The setpoint [m | rad] for this period from measured q, IK ``targets`` (passive mode),
        interaction torque [N | N·m] and trigger states (active mode), period ``dt`` [s]."""
        if self.setpoint is None:
            raise InvalidInput('mode switch', None, 'reset(q) must be called before step')
        dt = check_dt(dt)
        q = joint_vector('q', q)
        # Validate everything before any state changes.
        targets = None if targets is None else joint_vector('targets', targets)
        interaction_torque = joint_vector('interaction_torque', interaction_torque)
        direction_gates(self.impedance.config.movement_gates, triggers)
        if self._pending is not None and self._pending is not self.mode:
            if self._pending is Mode.PASSIVE and targets is None:
                raise InvalidInput('targets', None, 'passive mode needs the IK joint targets')
            self.mode = self._pending
            self.transitioning = True
            if self.mode is Mode.ACTIVE:
                self.impedance.reset(self.setpoint)
                if self.follower is not None:
                    self.follower.reset()
            elif self.mode is Mode.HOLD:
                self.hold_pose = q.copy()
        self._pending = None
        raw = self._raw_target(q, targets, interaction_torque, triggers, dt)
        if self.transitioning:
            reach = self._speed * dt
            gap = raw - self.setpoint
            # The transition ends only once the setpoint has caught up exactly: no jump at its end.
            self.transitioning = not bool(np.all(np.abs(gap) <= reach))
            self.setpoint = self.setpoint + np.clip(gap, -reach, reach)
        else:
            self.setpoint = raw.copy()
        return self.setpoint.copy()
