"""Impedance control (paper §IV.B, eqs. 19-20) and the EMG-gated target law (eq. 23).

In active mode the robot's target follows the patient's torque: θd = θ + TC·τ/K (eq. 23), and the
local PID tracks θd. Read literally, TC = 0 gives θd = θ, i.e. zero position error: the untriggered
joint would go limp (no stiffness) and drift wherever gravity-model errors push it. So the law is
applied incrementally — the target *holds* while its movement is not triggered, and while it is
triggered it moves towards θ + τ/K (eq. 23's value), at most ``rate_limit``·dt per step, only in the
directions the triggered movements allow, and never further out of the joint limits / patient ROM.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from . import control_defaults as defaults
from .dh import JOINT_NAMES
from .errors import ConfigurationError, InvalidInput
from .joint_range import JointRange
from .joint_vector import N_JOINTS, check_dt, joint_vector


def impedance_torque(*, stiffness, damping, inertia, position_error, velocity_error=0.0,
                     acceleration_error=0.0) -> np.ndarray:
    """Eq. 19: τ = M_m(θ̈d − θ̈) + B_m(θ̇d − θ̇) + K_m(θd − θ) per joint.

    Gains per joint: stiffness K_m [N·m/rad], damping B_m [N·m·s/rad], inertia M_m [kg·m²]; errors
    θd − θ [rad], θ̇d − θ̇ [rad/s], θ̈d − θ̈ [rad/s²]. Returns τ [N·m].
    """
    return (np.asarray(inertia, dtype=float) * acceleration_error
            + np.asarray(damping, dtype=float) * velocity_error
            + np.asarray(stiffness, dtype=float) * position_error)


def slow_motion_target(theta, tau, stiffness) -> np.ndarray:
    """Eq. 20 (eq. 19 with M_m = B_m = 0): θd = θ + τ/K [rad] from θ [rad], τ [N·m], K [N·m/rad]."""
    return np.asarray(theta, dtype=float) + np.asarray(tau, dtype=float) / np.asarray(stiffness, dtype=float)


def emg_gated_target(theta, tau, stiffness, tc) -> np.ndarray:
    """Eq. 23: θd = θ + TC·τ/K, TC ∈ {0, 1} per joint (the trigger of the movement gating it)."""
    return np.asarray(theta, dtype=float) + np.asarray(tc, dtype=float) * np.asarray(tau, dtype=float) / np.asarray(
        stiffness, dtype=float)


@dataclass(frozen=True, kw_only=True)
class ImpedanceConfig:
    """Active-mode target law (eq. 23) parameters, one value per joint.

    stiffness K [N/m | N·m/rad]; rate_limit: fastest target motion [m/s | rad/s]; margin: distance
    kept inside the joint limits / ROM [m | rad]; movement_gates: movement name → {joint name:
    direction of q it may move (+1, −1, 0 = both)} (control_defaults.MOVEMENT_GATES explains them).
    """
    stiffness: tuple[float, ...] = defaults.IMPEDANCE_STIFFNESS
    rate_limit: tuple[float, ...] = defaults.TARGET_RATE_LIMIT
    margin: tuple[float, ...] = defaults.TARGET_MARGIN
    movement_gates: Mapping[str, Mapping[str, int]] = field(default_factory=lambda: dict(defaults.MOVEMENT_GATES))

    def __post_init__(self) -> None:
        for name in ('stiffness', 'rate_limit', 'margin'):
            values = getattr(self, name)
            positive = name != 'margin'
            if len(values) != N_JOINTS or not all(np.isfinite(v) and (v > 0 if positive else v >= 0) for v in values):
                raise ConfigurationError(name, values, f'needs {N_JOINTS} finite values ' + ('> 0' if positive else '>= 0'))
        for movement, joints in self.movement_gates.items():
            for joint, direction in joints.items():
                if joint not in JOINT_NAMES:
                    raise ConfigurationError(f'movement_gates.{movement}', joint, 'unknown joint name')
                if direction not in (-1, 0, 1):
                    raise ConfigurationError(f'movement_gates.{movement}.{joint}', direction, 'must be -1, 0 or +1')


def direction_gates(movement_gates: Mapping[str, Mapping[str, int]],
                    triggers: Mapping[str, bool]) -> tuple[np.ndarray, np.ndarray]:
    """Which joints may move up (+q) and down (−q) given the movements' trigger states (eq. 22).

    A movement absent from ``triggers`` counts as not triggered; a name that is not a configured
    movement raises InvalidInput (a typo must not silently disable a gate).
    """
    unknown = sorted(set(triggers) - set(movement_gates))
    if unknown:
        raise InvalidInput('triggers', dict(triggers), f'unknown movement {unknown[0]!r} '
                           f'(known: {", ".join(sorted(movement_gates))})')
    up = np.zeros(N_JOINTS, dtype=bool)
    down = np.zeros(N_JOINTS, dtype=bool)
    for movement, active in triggers.items():
        if not isinstance(active, (bool, np.bool_)):
            raise InvalidInput(f'triggers.{movement}', active, 'must be True or False')
        if not active:
            continue
        for joint, direction in movement_gates[movement].items():
            i = JOINT_NAMES.index(joint)
            up[i] |= direction >= 0
            down[i] |= direction <= 0
    return up, down


class GatedImpedanceTarget:
    """The active-mode target θd (eq. 23, rate-limited, direction-gated, kept inside the range)."""

    def __init__(self, config: ImpedanceConfig | None = None, joint_range: JointRange | None = None):
        self.config = config or ImpedanceConfig()
        self._k = np.asarray(self.config.stiffness, dtype=float)
        self._rate = np.asarray(self.config.rate_limit, dtype=float)
        self._lower, self._upper = (joint_range or JointRange()).allowed(self.config.margin)
        self.target: np.ndarray | None = None
        self.tc = np.zeros(N_JOINTS)

    def reset(self, target) -> None:
        """Seed θd [m | rad] (the setpoint in force when active mode starts, so it does not jump)."""
        self.target = joint_vector('target', target)
        self.tc = np.zeros(N_JOINTS)

    def allows(self, target) -> bool:
        """True when every joint of ``target`` [m | rad] is inside the allowed range (with the margin)."""
        t = np.asarray(target, dtype=float)
        return bool(np.all((self._lower <= t) & (t <= self._upper)))

    def retarget(self, target) -> None:
        """Replace θd by ``target`` [m | rad] (a redundancy resolution of the last step's θd)."""
        self.target = joint_vector('target', target)

    def step(self, theta, tau, triggers: Mapping[str, bool], dt: float) -> np.ndarray:
        """Advance θd one period ``dt`` [s] from the measured θ [m | rad], interaction τ [N | N·m]
        and the movements' trigger states; returns a copy of θd. InvalidInput before any change."""
        dt = check_dt(dt)
        theta = joint_vector('theta', theta)
        tau = joint_vector('interaction_torque', tau)
        up, down = direction_gates(self.config.movement_gates, triggers)
        if self.target is None:
            self.reset(theta)
        previous = self.target
        wanted = emg_gated_target(theta, tau, self._k, 1.0) - previous
        step = np.clip(wanted, -self._rate * dt, self._rate * dt)
        step = np.where((step > 0) & up | (step < 0) & down, step, 0.0)
        # Never further outside the allowed range than we already are (a seed outside must not jump).
        self.target = np.clip(previous + step, np.minimum(self._lower, previous), np.maximum(self._upper, previous))
        self.tc = (up | down).astype(float)
        return self.target.copy()
