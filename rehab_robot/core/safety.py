"""Protective stop (DESIGN §7): the checks, their typed reasons, and the latch that needs a re-arm.

The checks only compare numbers: the node measures input ages on a steady clock and says whether
the robot is still there. Each failed check is a ``SafetyViolation`` carrying a ``StopReason`` and
a ``SafetyLimitExceeded`` with the offending joint (or input / sensor), value and limit. Checks are
written so that NaN fails them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from . import control_defaults as defaults
from .dh import JOINT_NAMES
from .errors import ConfigurationError, RehabRobotError, SafetyLimitExceeded
from .joint_range import JointRange
from .joint_vector import N_JOINTS, check_dt


class StopReason(Enum):
    """Why the protective stop latched."""
    ROBOT_LOST = 'robot_lost'
    STALE_JOINT_STATE = 'stale_joint_state'
    STALE_INTERACTION = 'stale_interaction'
    STALE_TARGETS = 'stale_targets'
    STALE_TRIGGERS = 'stale_triggers'
    JOINT_POSITION = 'joint_position'
    PATIENT_ROM = 'patient_rom'
    JOINT_SPEED = 'joint_speed'
    INTERACTION_TORQUE = 'interaction_torque'
    INTERACTION_FORCE = 'interaction_force'
    TORQUE = 'torque'
    INVALID_INPUT = 'invalid_input'
    OPERATOR = 'operator'


#: Reasons after which the measured joint state cannot be trusted: the hold must not feed it back.
BLIND_REASONS = frozenset({StopReason.ROBOT_LOST, StopReason.STALE_JOINT_STATE})


@dataclass(frozen=True, kw_only=True)
class SafetyViolation:
    """One failed check: the reason and the error holding joint/input, value and limit."""
    reason: StopReason
    error: SafetyLimitExceeded

    def __str__(self) -> str:
        return f'{self.reason.value}: {self.error}'


@dataclass(frozen=True, kw_only=True)
class InputAges:
    """Age of the newest valid sample of each input [s], on a steady clock (not sim time).

    ``targets`` and ``triggers`` are only checked in the modes that use them (passive / active);
    left at infinity they fail that check, so a node that forgets them cannot run those modes.
    """
    joint_state: float
    interaction: float
    targets: float = math.inf
    triggers: float = math.inf


@dataclass(frozen=True, kw_only=True)
class SafetyConfig:
    """Limits of the protective stop (defaults and reasons: control_defaults)."""
    max_joint_speed: tuple[float, ...] = defaults.MAX_JOINT_SPEED               # [m/s | rad/s]
    max_interaction_torque: tuple[float, ...] = defaults.MAX_INTERACTION_TORQUE  # [N | N·m]
    max_interaction_force: float = defaults.MAX_INTERACTION_FORCE               # [N] per cuff sensor
    torque_saturation_time: float = defaults.TORQUE_SATURATION_TIME             # [s]
    max_age_joint_state: float = defaults.MAX_AGE_JOINT_STATE                   # [s]
    max_age_interaction: float = defaults.MAX_AGE_INTERACTION
    max_age_targets: float = defaults.MAX_AGE_TARGETS
    max_age_triggers: float = defaults.MAX_AGE_TRIGGERS
    max_consecutive_invalid: int = defaults.MAX_CONSECUTIVE_INVALID

    def __post_init__(self) -> None:
        for name in ('max_joint_speed', 'max_interaction_torque'):
            values = getattr(self, name)
            if len(values) != N_JOINTS or not all(0.0 < v < math.inf for v in values):
                raise ConfigurationError(name, values, f'needs {N_JOINTS} finite values > 0')
        for name in ('max_interaction_force', 'torque_saturation_time', 'max_age_joint_state',
                     'max_age_interaction', 'max_age_targets', 'max_age_triggers'):
            if not 0.0 < getattr(self, name) < math.inf:
                raise ConfigurationError(name, getattr(self, name), 'must be finite and > 0')
        if not (isinstance(self.max_consecutive_invalid, int) and self.max_consecutive_invalid >= 1):
            raise ConfigurationError('max_consecutive_invalid', self.max_consecutive_invalid, 'must be an integer >= 1')


def _violation(reason: StopReason, what: str, value: float, limit, quantity: str) -> SafetyViolation:
    return SafetyViolation(reason=reason, error=SafetyLimitExceeded(what, float(value), limit, quantity))


def check_robot(present: bool) -> list[SafetyViolation]:
    """ROBOT_LOST when the node reports the robot gone (no publisher of its joint states)."""
    if present is True:
        return []
    return [SafetyViolation(reason=StopReason.ROBOT_LOST,
                            error=SafetyLimitExceeded('robot', 0.0, 'present', 'presence'))]


def check_ages(ages: InputAges, config: SafetyConfig, *, targets: bool, triggers: bool) -> list[SafetyViolation]:
    """Stale inputs: each age [s] must be within [0, its maximum]; targets/triggers only if used."""
    checks = [(StopReason.STALE_JOINT_STATE, 'joint_state', ages.joint_state, config.max_age_joint_state),
              (StopReason.STALE_INTERACTION, 'interaction', ages.interaction, config.max_age_interaction)]
    if targets:
        checks.append((StopReason.STALE_TARGETS, 'joint_targets', ages.targets, config.max_age_targets))
    if triggers:
        checks.append((StopReason.STALE_TRIGGERS, 'triggers', ages.triggers, config.max_age_triggers))
    return [_violation(reason, what, age, limit, 'age [s]')
            for reason, what, age, limit in checks if not 0.0 <= age <= limit]


def _outside(reason: StopReason, values: np.ndarray, lower: np.ndarray, upper: np.ndarray,
             quantity: str) -> list[SafetyViolation]:
    bad = ~((lower <= values) & (values <= upper))
    return [_violation(reason, JOINT_NAMES[i], values[i], (float(lower[i]), float(upper[i])), quantity)
            for i in np.flatnonzero(bad)]


def check_positions(q: np.ndarray, joint_range: JointRange) -> list[SafetyViolation]:
    """Joint positions [m | rad] outside the robot's joint limits, then outside the patient's ROM."""
    violations = _outside(StopReason.JOINT_POSITION, q, *joint_range.joint_limits(), 'position')
    return violations or _outside(StopReason.PATIENT_ROM, q, *joint_range.rom(), 'position (patient ROM)')


def check_speeds(qd: np.ndarray, config: SafetyConfig) -> list[SafetyViolation]:
    """Joint speeds [m/s | rad/s] above the limit."""
    limit = np.asarray(config.max_joint_speed)
    return _outside(StopReason.JOINT_SPEED, qd, -limit, limit, 'speed')


def check_interaction(tau: np.ndarray, forces, config: SafetyConfig) -> list[SafetyViolation]:
    """Interaction torque per joint [N | N·m] and force magnitude per cuff sensor [N] above their limits."""
    limit = np.asarray(config.max_interaction_torque)
    violations = _outside(StopReason.INTERACTION_TORQUE, tau, -limit, limit, 'interaction torque')
    for i, force in enumerate(() if forces is None else forces):
        if not 0.0 <= force <= config.max_interaction_force:
            violations.append(_violation(StopReason.INTERACTION_FORCE, f'force_sensor[{i}]', force,
                                         config.max_interaction_force, 'force magnitude [N]'))
    return violations


class TorqueSaturationMonitor:
    """TORQUE stop when a joint's torque demand stays beyond its effort limit for too long."""

    def __init__(self, config: SafetyConfig | None = None):
        self.config = config or SafetyConfig()
        self.saturated_for = np.zeros(N_JOINTS)  # [s] per joint

    def reset(self) -> None:
        self.saturated_for = np.zeros(N_JOINTS)

    def update(self, demand: np.ndarray, limit: np.ndarray, dt: float) -> list[SafetyViolation]:
        """Add ``dt`` [s] to each joint whose |demand| [N·m] exceeds ``limit``; zero the others."""
        dt = check_dt(dt)
        saturated = ~(np.abs(demand) <= limit)
        self.saturated_for = np.where(saturated, self.saturated_for + dt, 0.0)
        too_long = self.saturated_for > self.config.torque_saturation_time
        return [_violation(StopReason.TORQUE, JOINT_NAMES[i], demand[i], float(limit[i]),
                           f'torque demand saturated for {self.saturated_for[i]:.3f} s')
                for i in np.flatnonzero(too_long)]


class ProtectiveStopActive(RehabRobotError):
    """An action needs a running controller but the protective stop is latched."""

    def __init__(self, violation: SafetyViolation, action: str):
        self.violation = violation
        self.action = action
        super().__init__(f'cannot {action}: protective stop latched ({violation}); re-arm first')


class RearmRefused(RehabRobotError):
    """Re-arming was refused because a cause of the stop (or another one) is still present."""

    def __init__(self, violations: list[SafetyViolation]):
        self.violations = list(violations)
        super().__init__('re-arm refused while ' + '; '.join(str(v) for v in self.violations))


class ProtectiveStop:
    """The latch: the first violation stops the robot, and only ``rearm`` with no violation clears it."""

    def __init__(self):
        self.violation: SafetyViolation | None = None

    @property
    def stopped(self) -> bool:
        return self.violation is not None

    def trip(self, violations: list[SafetyViolation]) -> bool:
        """Latch the first of ``violations`` (if not already stopped). True when stopped afterwards."""
        if self.violation is None and violations:
            self.violation = violations[0]
        return self.stopped

    def rearm(self, current: list[SafetyViolation]) -> None:
        """Clear the stop; RearmRefused (and still stopped) while ``current`` holds any violation."""
        if current:
            raise RearmRefused(current)
        self.violation = None
