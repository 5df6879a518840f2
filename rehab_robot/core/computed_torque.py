"""Computed-torque feed-forward for tracking a joint trajectory (passive mode).

τ_ff = M(q)·q̈d + C(q, q̇d)·q̇d + g(q)  (rigid bodies, RNEA at the measured pose with the desired
velocity and acceleration; eq. 19 with the robot's own inertia) + J_m·q̈d (the drives' reflected
rotor inertia, which the URDF does not hold) + b·q̇d + F_c·tanh(q̇d / v_s) (the drives' viscous and
Coulomb friction at the desired velocity). The PID then only corrects what the model misses (the
patient's arm on its straps, model errors), so it tracks a moving target with a fraction of the
error feedback alone leaves; gravity g(q) stays the controller's own term, so this function
returns τ_ff − g(q).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import control_defaults as defaults
from .errors import ConfigurationError
from .joint_vector import N_JOINTS

#: Rigid-body inverse dynamics (q, v, a) → τ [N·m | N], e.g. ExoModel.inverse_dynamics.
InverseDynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True, kw_only=True)
class DriveModel:
    """Per joint: reflected inertia [kg·m² | kg], viscous friction [N·m·s/rad | N·s/m], Coulomb
    friction [N·m | N] and its tanh smoothing velocity [rad/s | m/s] (control_defaults.DRIVE_*)."""
    armature: tuple[float, ...] = defaults.DRIVE_ARMATURE
    viscous: tuple[float, ...] = defaults.DRIVE_VISCOUS
    coulomb: tuple[float, ...] = defaults.DRIVE_COULOMB
    coulomb_velocity: tuple[float, ...] = defaults.DRIVE_COULOMB_VELOCITY

    def __post_init__(self) -> None:
        for name in ('armature', 'viscous', 'coulomb', 'coulomb_velocity'):
            values = getattr(self, name)
            positive = name == 'coulomb_velocity'
            if len(values) != N_JOINTS or not all(
                    (0.0 < v < np.inf) if positive else (0.0 <= v < np.inf) for v in values):
                raise ConfigurationError(name, values, f'needs {N_JOINTS} finite values ' + ('> 0' if positive else '>= 0'))


class ComputedTorque:
    """τ_ff − g(q) for a desired velocity and acceleration (module docstring)."""

    def __init__(self, inverse_dynamics: InverseDynamics, drives: DriveModel | None = None):
        self.inverse_dynamics = inverse_dynamics
        d = drives or DriveModel()
        self._armature = np.asarray(d.armature, dtype=float)
        self._viscous = np.asarray(d.viscous, dtype=float)
        self._coulomb = np.asarray(d.coulomb, dtype=float)
        self._inv_vs = 1.0 / np.asarray(d.coulomb_velocity, dtype=float)
        self._zero = np.zeros(N_JOINTS)

    def feedforward(self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
        """τ_ff − g(q) [N·m | N] at the measured pose q [m | rad] for the desired velocity [m/s | rad/s]
        and acceleration [m/s² | rad/s²]. The rigid part is ID(q, v, a) − ID(q, 0, 0), the same
        computation twice, so at rest it is exactly zero (standing still, the torque does not flicker)."""
        rigid = (np.asarray(self.inverse_dynamics(q, velocity, acceleration), dtype=float)
                 - np.asarray(self.inverse_dynamics(q, self._zero, self._zero), dtype=float))
        return (rigid + self._armature * acceleration + self._viscous * velocity
                + self._coulomb * np.tanh(velocity * self._inv_vs))
