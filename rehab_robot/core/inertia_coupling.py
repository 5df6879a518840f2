"""Inertia coupling of the joint PIDs: C(q) = M(q)·diag(1/J), the per-joint PID mapped onto the coupled robot.

Each joint's PID is placed for one inertia J (pid.pole_placement_gains: a triple pole at −ω on
J·s²). The robot is one coupled body: joints 2-4 have vertical axes and move one another's links, so
with the PID's torques applied as they are the closed loop's fastest mode, max eig(M(q)⁻¹·K_d), was
~650 1/s over the workspace — stable with no command delay (lockstep), but past its phase margin
beyond ~2.4 ms of delay: real-time sessions rang at ~25 Hz on joints 2/4/6 into joint-speed stops.

Mapping the PID's feedback u through C(q) (computed-torque control: τ = M(q)·J⁻¹·u + feed-forward)
makes every joint's loop the one the gains were placed for, J·s² → the triple pole at −ω, whatever
the others do: the fastest mode is 3ω (28-38 1/s), and the loop tolerates tens of ms of delay. Where
M(q) is diagonal and equal to J, C is the identity and nothing changes. M includes the drives'
reflected rotor inertia (computed_torque.DriveModel.armature), which the URDF lacks.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import control_defaults as defaults
from .errors import ConfigurationError
from .joint_vector import N_JOINTS, joint_vector

MassMatrix = Callable[[np.ndarray], np.ndarray]


class InertiaCoupling:
    """``coupling(q)`` → C(q) = (M(q) + diag(armature))·diag(1/J) (9×9, dimensionless per joint pair)."""

    def __init__(self, mass_matrix: MassMatrix, *, placed_inertia=defaults.JOINT_INERTIA,
                 armature=defaults.DRIVE_ARMATURE):
        """``mass_matrix`` q [m | rad] → M(q) [kg | kg·m²] (e.g. ExoModel.mass_matrix); ``placed_inertia``
        J [kg | kg·m²], what the PID gains were placed for; ``armature`` [kg | kg·m²] added on the diagonal."""
        j = np.asarray(placed_inertia, dtype=float)
        a = np.asarray(armature, dtype=float)
        if j.shape != (N_JOINTS,) or not np.all(np.isfinite(j) & (j > 0.0)):
            raise ConfigurationError('placed_inertia', placed_inertia, f'needs {N_JOINTS} finite values > 0')
        if a.shape != (N_JOINTS,) or not np.all(np.isfinite(a) & (a >= 0.0)):
            raise ConfigurationError('armature', armature, f'needs {N_JOINTS} finite values >= 0')
        self._mass_matrix = mass_matrix
        self._inv_j = 1.0 / j
        self._armature = np.diag(a)

    def __call__(self, q) -> np.ndarray:
        m = np.asarray(self._mass_matrix(joint_vector('q', q)), dtype=float)
        if m.shape != (N_JOINTS, N_JOINTS) or not np.all(np.isfinite(m)):
            raise ConfigurationError('mass_matrix(q)', m.shape, f'must be a finite {N_JOINTS}×{N_JOINTS} matrix')
        return (m + self._armature) * self._inv_j[None, :]
