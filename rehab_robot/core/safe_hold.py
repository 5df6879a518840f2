"""What the robot does while the protective stop is latched: a soft, damped hold with gravity compensation.

A patient is strapped in, so dropping to zero torque (the arm falls with the patient's arm in it)
and a stiff position hold (pushing hard against a patient in spasm) are both wrong. The hold is

    τ = clip(K_h·(q_hold − q) − B_h·q̇, ±τ_h) + g(q),  then clipped to the effort limits,

around the pose where the stop happened: it carries the arm's weight, brakes motion by damping and
resists the patient only softly. When the joint state itself is untrustworthy (stale or the robot
lost) feedback on it would act on old data, so only gravity compensation at the last valid pose is
commanded (``feedback=False``); the hardware's own watchdog/brakes must take over from there.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import control_defaults as defaults
from .errors import ConfigurationError
from .joint_vector import N_JOINTS
from .pid import PidGains

_PID = PidGains()


@dataclass(frozen=True, kw_only=True)
class HoldConfig:
    """Hold gains per joint: stiffness K_h [N/m | N·m/rad], damping B_h [N·s/m | N·m·s/rad],
    feedback torque limit τ_h and effort limit [N | N·m]."""
    stiffness: tuple[float, ...] = tuple(defaults.HOLD_STIFFNESS_FRACTION * k for k in _PID.kp)
    damping: tuple[float, ...] = tuple(defaults.HOLD_DAMPING_FRACTION * k for k in _PID.kd)
    torque_limit: tuple[float, ...] = tuple(defaults.HOLD_TORQUE_FRACTION * e for e in defaults.EFFORT_LIMITS)
    effort_limit: tuple[float, ...] = defaults.EFFORT_LIMITS

    def __post_init__(self) -> None:
        for name in ('stiffness', 'damping', 'torque_limit', 'effort_limit'):
            values = getattr(self, name)
            if len(values) != N_JOINTS or not all(0.0 <= v < np.inf for v in values):
                raise ConfigurationError(name, values, f'needs {N_JOINTS} finite values >= 0')


def hold_torque(config: HoldConfig, *, hold_pose: np.ndarray, q: np.ndarray, qd: np.ndarray,
                gravity: np.ndarray, feedback: bool = True, coupling: np.ndarray | None = None) -> np.ndarray:
    """The safe-hold torque [N | N·m] at joint state q [m | rad], q̇ [m/s | rad/s], gravity torque g(q).

    ``coupling`` C(q) (inertia_coupling.py): the PD acts as C·PD, like the PID, so the hold's damping
    does not ring the coupled joints under command delay."""
    effort = np.asarray(config.effort_limit)
    if not feedback:
        return np.clip(gravity, -effort, effort)
    limit = np.asarray(config.torque_limit)
    pd = np.asarray(config.stiffness) * (hold_pose - q) - np.asarray(config.damping) * qd
    if coupling is not None:
        pd = np.asarray(coupling) @ pd
    return np.clip(np.clip(pd, -limit, limit) + gravity, -effort, effort)
