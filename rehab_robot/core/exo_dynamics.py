"""Forward dynamics of the exoskeleton as hardware: rigid bodies, drives, friction, stops, saturation.

The rigid-body part is Pinocchio's ABA on the exo9 URDF (through core/exo_model.py). On top of it,
per joint (a typed JointDrive record):

* reflected motor inertia (``armature``, J_rotor·N², added to the mass matrix's diagonal — Pinocchio's
  ABA includes ``model.armature``). Geared drives have it; it also keeps the light wrist joints (whose
  link inertia about their own axis is ~1e-5 kg·m²) well conditioned;
* friction τ_f = −b·v − F_c·tanh(v / v_s): viscous plus Coulomb, smoothed with tanh so the force is a
  continuous function of the velocity (no stick-slip switching inside a 1 ms step);
* motor torque saturation at the URDF effort limits (the motor cannot produce more: this is physics,
  not input checking — a non-finite or wrong-sized command is refused with InvalidInput);
* joint limit stops: a stiff spring-damper that acts only beyond the URDF position limits and only
  pushes back.

Integration: semi-implicit (symplectic) Euler at dt = 1 ms, ``v ← v + dt·a(q, v); q ← q + dt·v``.
Why this one: it needs one ABA per step (the plant's budget is 100 µs per step for the robot, the human
arm and the cuffs together, so RK4's four evaluations are out), and unlike explicit Euler it does not
pump energy into the oscillatory parts (stops, cuff springs): for a constant mass matrix it is
symplectic, and on this configuration-dependent chain its energy error stays bounded and small at 1 kHz
(test_exo_dynamics checks it on the free robot). Stability is checked when the parameters are built:
the stop stiffness comes from a target stop frequency with ω·dt ≤ 0.5, and every joint's
friction slope (b + F_c/v_s) must satisfy dt·slope/armature ≤ 1. Because M(q) ≥ diag(armature), that
bounds the largest eigenvalue of dt·M⁻¹·D, so the explicit friction update can neither oscillate nor
diverge, whatever the pose.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .dh import JOINT_NAMES
from .errors import ConfigurationError, InvalidInput
from .exo_model import ExoModel

DT = 1e-3  # [s] the plant's fixed step


@dataclass(frozen=True, kw_only=True)
class JointDrive:
    """One joint's drive: reflected inertia [kg·m² | kg], viscous [N·m·s/rad | N·s/m] and Coulomb
    [N·m | N] friction, and the tanh smoothing velocity v_s [rad/s | m/s] of the Coulomb term."""
    armature: float
    viscous: float
    coulomb: float
    coulomb_velocity: float = 0.02

    def __post_init__(self) -> None:
        for name in ('armature', 'viscous', 'coulomb'):
            if not 0.0 <= getattr(self, name) < 1e4:
                raise ConfigurationError(name, getattr(self, name), 'must be within [0, 1e4)')
        if not 1e-4 <= self.coulomb_velocity <= 10.0:
            raise ConfigurationError('coulomb_velocity', self.coulomb_velocity, 'must be within [1e-4, 10]')

    @property
    def friction_slope(self) -> float:
        """Largest d(friction)/dv [N·m·s/rad]: at v = 0, b + F_c/v_s."""
        return self.viscous + self.coulomb / self.coulomb_velocity


#: Plausible geared drives: a lead-screw column (joint 1), Faulhaber-class motors with ~100:1
#: gearheads at the shoulder (2-6), smaller ones at the elbow and wrist. Backdrivable enough for
#: impedance control (Coulomb friction a few % of the effort limit).
DEFAULT_DRIVES = {
    'joint1': JointDrive(armature=2.0, viscous=40.0, coulomb=15.0),
    'joint2': JointDrive(armature=0.05, viscous=0.5, coulomb=0.5),
    'joint3': JointDrive(armature=0.05, viscous=0.5, coulomb=0.5),
    'joint4': JointDrive(armature=0.05, viscous=0.5, coulomb=0.5),
    'joint5': JointDrive(armature=0.05, viscous=0.5, coulomb=0.5),
    'joint6': JointDrive(armature=0.02, viscous=0.2, coulomb=0.3),
    'joint7': JointDrive(armature=0.02, viscous=0.2, coulomb=0.3),
    'joint8': JointDrive(armature=0.005, viscous=0.02, coulomb=0.05),
    'joint9': JointDrive(armature=0.005, viscous=0.02, coulomb=0.05),
}


@dataclass(frozen=True, kw_only=True)
class ExoDynamicsParams:
    """Drives per joint, the stops' natural frequency [rad/s] and damping ratio, the step [s].

    ``friction=False`` turns friction off (for energy checks); the armature stays.
    """
    drives: dict[str, JointDrive] = field(default_factory=lambda: dict(DEFAULT_DRIVES))
    stop_frequency: float = 300.0
    stop_damping_ratio: float = 0.7
    dt: float = DT
    friction: bool = True

    def __post_init__(self) -> None:
        missing = set(JOINT_NAMES) - set(self.drives)
        if missing:
            raise ConfigurationError('drives', sorted(missing), 'every joint needs a drive')
        if not 1e-5 <= self.dt <= 0.01:
            raise ConfigurationError('dt', self.dt, 'must be within [1e-5, 0.01] s')
        if not 0.0 < self.stop_frequency * self.dt <= 0.5:
            raise ConfigurationError('stop_frequency', self.stop_frequency,
                                     f'ω·dt must be within (0, 0.5] for a stable stop (dt = {self.dt} s)')
        if not 0.0 <= self.stop_damping_ratio <= 2.0:
            raise ConfigurationError('stop_damping_ratio', self.stop_damping_ratio, 'must be within [0, 2]')
        for name, drive in self.drives.items():
            if not drive.armature > 0.0:
                raise ConfigurationError(f'drives.{name}.armature', drive.armature,
                                         'must be > 0 (it bounds the stiff parts of the step)')
            if self.friction and not self.dt * drive.friction_slope / drive.armature <= 1.0:
                raise ConfigurationError(
                    f'drives.{name}', drive.friction_slope,
                    f'friction slope b + Fc/v_s too steep for dt = {self.dt} s and armature '
                    f'{drive.armature} (need dt·slope/armature ≤ 1): raise coulomb_velocity')


class ExoDynamics:
    """The exoskeleton's forward dynamics with drives (see module docstring). Stateless: the caller
    owns (q, v) as numpy arrays; ``step`` updates them in place."""

    def __init__(self, exo: ExoModel, params: ExoDynamicsParams | None = None):
        self.params = params or ExoDynamicsParams()
        self.exo = exo
        self.model, self.data = exo.model, exo.data
        ids = [self.model.getJointId(n) for n in JOINT_NAMES]
        if [self.model.joints[i].idx_v for i in ids] != list(range(9)):
            # Our arrays are passed straight to Pinocchio: the URDF must keep the chain order.
            raise ConfigurationError('URDF joint order', [self.model.names[i] for i in ids],
                                     'joint1 … joint9 must be Pinocchio joints 1 … 9 in order')
        drives = [self.params.drives[n] for n in JOINT_NAMES]
        self.armature = np.array([d.armature for d in drives])
        self.model.armature = self.armature.copy()
        on = 1.0 if self.params.friction else 0.0
        self.viscous = on * np.array([d.viscous for d in drives])
        self.coulomb = on * np.array([d.coulomb for d in drives])
        self.coulomb_velocity = np.array([d.coulomb_velocity for d in drives])
        self.lower, self.upper = exo.limits()
        self.effort = self.model.effortLimit.copy()
        self._neg_effort = -self.effort
        self._inv_coulomb_velocity = 1.0 / self.coulomb_velocity
        w = self.params.stop_frequency
        self.stop_stiffness = self.armature * w * w
        self.stop_damping = 2.0 * self.params.stop_damping_ratio * w * self.armature
        self.dt = self.params.dt
        self._tau = np.zeros(9)

    @classmethod
    def from_urdf(cls, urdf_xml: str, params: ExoDynamicsParams | None = None) -> 'ExoDynamics':
        """A private ExoModel of ``urdf_xml`` (its armature is set here, so it is not shared)."""
        return cls(ExoModel(urdf_xml), params)

    def refresh_data(self) -> None:
        """Create the Pinocchio Data anew (after frames were added to the model); ExoModel shares it."""
        self.data = self.exo.data = self.model.createData()

    # --- parts of the joint torque ------------------------------------------------------------
    def saturate(self, tau_command: np.ndarray) -> np.ndarray:
        """The torque the motors deliver [N·m | N]: the command clipped at ±effort (URDF)."""
        return np.minimum(np.maximum(tau_command, self._neg_effort), self.effort)

    def friction_torque(self, v: np.ndarray) -> np.ndarray:
        """Joint friction [N·m | N] at velocity v: −b·v − F_c·tanh(v / v_s)."""
        return -self.viscous * v - self.coulomb * np.tanh(v * self._inv_coulomb_velocity)

    def stop_torque(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Joint-limit stop torque [N·m | N]: spring-damper beyond the limits, pushing back only."""
        pen = q - np.minimum(np.maximum(q, self.lower), self.upper)   # 0 inside the limits
        return self._stop(pen, v)

    def _stop(self, pen: np.ndarray, v: np.ndarray) -> np.ndarray:
        tau = -self.stop_stiffness * pen - (pen != 0.0) * self.stop_damping * v
        return tau * (tau * pen <= 0.0)   # a stop pushes out of the limit, it never pulls in

    def joint_torque(self, q: np.ndarray, v: np.ndarray, tau_command: np.ndarray) -> np.ndarray:
        """Saturated motor torque + friction + stops [N·m | N] (the drives' share of the joint torque)."""
        tau = np.minimum(np.maximum(tau_command, self._neg_effort), self.effort)
        tau -= self.viscous * v
        tau -= self.coulomb * np.tanh(v * self._inv_coulomb_velocity)
        pen = q - np.minimum(np.maximum(q, self.lower), self.upper)
        if pen @ pen > 0.0:   # most steps are inside every limit
            tau += self._stop(pen, v)
        return tau

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau_command: np.ndarray,
                     tau_external: np.ndarray | None = None) -> np.ndarray:
        """Joint accelerations [rad/s² | m/s²]: ABA with saturated motor torque, friction, stops,
        gravity and the external joint torque ``tau_external`` (e.g. Jᵀ·F of the cuffs)."""
        tau = self.joint_torque(q, v, tau_command)
        if tau_external is not None:
            tau += tau_external
        return pin.aba(self.model, self.data, q, v, tau)

    def step(self, q: np.ndarray, v: np.ndarray, tau_command: np.ndarray,
             tau_external: np.ndarray | None = None) -> None:
        """Advance (q, v) in place by dt with semi-implicit Euler. Inputs are checked first, so a bad
        command leaves the state untouched."""
        check_joint_vector('torque command', tau_command)
        if tau_external is not None:
            check_joint_vector('external torque', tau_external)
        a = self.acceleration(q, v, tau_command, tau_external)
        v += self.dt * a
        q += self.dt * v

    def energy(self, q: np.ndarray, v: np.ndarray) -> float:
        """Kinetic (links + armature) + gravitational potential energy [J]."""
        kinetic = pin.computeKineticEnergy(self.model, self.data, q, v)
        return float(kinetic + pin.computePotentialEnergy(self.model, self.data, q))

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """Joint torques [N·m | N] that hold the robot still against gravity at q."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()


def check_joint_vector(what: str, values) -> np.ndarray:
    """Raise InvalidInput unless ``values`` is 9 finite numbers (joint1 … joint9); return the array."""
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInput(what, values, 'must be 9 numbers (joint1 … joint9)') from None
    if arr.shape != (9,):
        raise InvalidInput(what, arr.shape, 'needs 9 values (joint1 … joint9)')
    if not np.isfinite(arr).all():
        raise InvalidInput(what, arr.tolist(), 'must be finite (no NaN or infinity)')
    return arr

