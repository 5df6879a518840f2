"""Rigid-body dynamics of the 2-DOF arm (FEL paper, Shahar et al. §2.1) as a double compound pendulum.

Derived afresh (the paper's Lagrangian and eqs. 3.14-3.19 carry typos, DESIGN.md §5) with distributed
mass: segment i has length l_i, mass m_i, centre of mass at c_i from its proximal joint and inertia
I_i about that centre. Coordinates are the URDF's relative joint angles: q1 = shoulder angle of the
upper arm from the downward vertical, q2 = elbow angle of the forearm relative to the upper arm
(both axes parallel, q = 0 hanging straight down). The paper's absolute angles are θ1 = q1,
θ2 = q1 + q2 (see :func:`to_absolute`).

    M(q) q̈ + C(q, q̇) q̇ + G(q) + B q̇ = τ

    M11 = a + d + 2 b cos q2,  M12 = M21 = d + b cos q2,  M22 = d
    a = I1 + m1 c1² + m2 l1²,  b = m2 l1 c2,  d = I2 + m2 c2²
    C q̇ = b sin q2 · (−2 q̇1 q̇2 − q̇2²,  q̇1²)
    G  = (g1 sin q1 + g2 sin(q1 + q2),  g2 sin(q1 + q2)),  g1 = (m1 c1 + m2 l1) g,  g2 = m2 c2 g

B = diag(b1, b2) is optional viscous joint damping [N·m·s/rad]. The potential energy is taken zero
at the hanging rest pose, so the total energy of a swinging arm is positive.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .arm2_params import Arm2Params
from .errors import InvalidInput, check_finite


@dataclass(frozen=True, kw_only=True)
class Arm2Coefficients:
    """The five lumped constants the dynamics depend on (see module docstring).

    a, b, d [kg·m²]; g1, g2 [N·m] (gravity torque amplitudes)."""
    a: float
    b: float
    d: float
    g1: float
    g2: float

    def as_vector(self) -> np.ndarray:
        """(a, b, d, g1, g2): the true parameter vector of :mod:`rehab_robot.core.fel_model`'s regressor."""
        return np.array([self.a, self.b, self.d, self.g1, self.g2])


def coefficients(params: Arm2Params) -> Arm2Coefficients:
    """Lumped constants of the double compound pendulum from segment lengths, masses and inertias."""
    return Arm2Coefficients(
        a=params.i1 + params.m1 * params.c1 ** 2 + params.m2 * params.l1 ** 2,
        b=params.m2 * params.l1 * params.c2,
        d=params.i2 + params.m2 * params.c2 ** 2,
        g1=(params.m1 * params.c1 + params.m2 * params.l1) * params.gravity,
        g2=params.m2 * params.c2 * params.gravity,
    )


def _pair(what: str, values) -> tuple[float, float]:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(what, values, 'must be two numbers') from exc
    if arr.shape != (2,):
        raise InvalidInput(what, values, f'must have 2 elements (shoulder, elbow), got shape {arr.shape}')
    check_finite(what, arr)
    return float(arr[0]), float(arr[1])


def mass_matrix(params: Arm2Params, q: Sequence[float]) -> np.ndarray:
    """Joint-space inertia matrix M(q) [kg·m²] (2×2, symmetric positive definite)."""
    _, q2 = _pair('q', q)
    k = coefficients(params)
    c = math.cos(q2)
    m12 = k.d + k.b * c
    return np.array([[k.a + k.d + 2 * k.b * c, m12], [m12, k.d]])


def bias_torque(params: Arm2Params, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
    """Coriolis and centrifugal torque C(q, q̇) q̇ [N·m] (no gravity, no damping)."""
    _, q2 = _pair('q', q)
    qd1, qd2 = _pair('qd', qd)
    h = coefficients(params).b * math.sin(q2)
    return np.array([-h * (2 * qd1 * qd2 + qd2 * qd2), h * qd1 * qd1])


def gravity_torque(params: Arm2Params, q: Sequence[float]) -> np.ndarray:
    """Gravity torque G(q) [N·m]: the torque that holds the arm still at q."""
    q1, q2 = _pair('q', q)
    k = coefficients(params)
    s12 = math.sin(q1 + q2)
    return np.array([k.g1 * math.sin(q1) + k.g2 * s12, k.g2 * s12])


def inverse_dynamics(params: Arm2Params, q: Sequence[float], qd: Sequence[float], qdd: Sequence[float],
                     damping: Sequence[float] = (0.0, 0.0)) -> np.ndarray:
    """Joint torque τ [N·m] that produces acceleration q̈ [rad/s²] at state (q [rad], q̇ [rad/s])."""
    qd_arr = np.array(_pair('qd', qd))
    return (mass_matrix(params, q) @ np.array(_pair('qdd', qdd)) + bias_torque(params, q, qd)
            + gravity_torque(params, q) + np.array(_pair('damping', damping)) * qd_arr)


def forward_dynamics(params: Arm2Params, q: Sequence[float], qd: Sequence[float], tau: Sequence[float],
                     damping: Sequence[float] = (0.0, 0.0)) -> np.ndarray:
    """Joint acceleration q̈ [rad/s²] under joint torque τ [N·m] at state (q [rad], q̇ [rad/s])."""
    x = (*_pair('q', q), *_pair('qd', qd))
    f = state_derivative_fn(params, damping)
    return np.array(f(x, _pair('tau', tau))[2:])


def state_derivative_fn(params: Arm2Params, damping: Sequence[float] = (0.0, 0.0)
                        ) -> Callable[[Sequence[float], Sequence[float]], tuple[float, float, float, float]]:
    """A fast float-only ``f(x, τ) -> ẋ`` for x = (q1, q2, q̇1, q̇2) [rad, rad/s] and τ [N·m].

    Inputs are not checked (it runs 4000 times per simulated second); callers check at their
    boundary. The 2×2 solve is written out by Cramer's rule; det M = (a + d)d − d² − b² cos² q2 > 0.
    """
    b1, b2 = _pair('damping', damping)
    if not (b1 >= 0 and b2 >= 0):
        raise InvalidInput('damping', damping, 'viscous damping must be ≥ 0 [N·m·s/rad]')
    k = coefficients(params)
    a, b, d, g1, g2 = k.a, k.b, k.d, k.g1, k.g2
    sin, cos = math.sin, math.cos

    def f(x, tau):
        q1, q2, qd1, qd2 = x
        c2, s2 = cos(q2), sin(q2)
        s12 = sin(q1 + q2)
        m11 = a + d + 2 * b * c2
        m12 = d + b * c2
        h = b * s2
        r1 = tau[0] - (-h * (2 * qd1 * qd2 + qd2 * qd2) + g1 * sin(q1) + g2 * s12 + b1 * qd1)
        r2 = tau[1] - (h * qd1 * qd1 + g2 * s12 + b2 * qd2)
        det = m11 * d - m12 * m12
        return (qd1, qd2, (d * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det)

    return f


def kinetic_energy(params: Arm2Params, q: Sequence[float], qd: Sequence[float]) -> float:
    """Kinetic energy ½ q̇ᵀ M(q) q̇ [J] (translation of both centres of mass plus rotation)."""
    v = np.array(_pair('qd', qd))
    return float(0.5 * v @ mass_matrix(params, q) @ v)


def potential_energy(params: Arm2Params, q: Sequence[float]) -> float:
    """Gravitational potential energy [J], zero at the hanging rest pose q = 0."""
    q1, q2 = _pair('q', q)
    k = coefficients(params)
    return k.g1 * (1 - math.cos(q1)) + k.g2 * (1 - math.cos(q1 + q2))


def total_energy(params: Arm2Params, q: Sequence[float], qd: Sequence[float]) -> float:
    """Mechanical energy K + P [J]; constant for the free, undamped arm."""
    return kinetic_energy(params, q, qd) + potential_energy(params, q)


def to_absolute(q: Sequence[float]) -> np.ndarray:
    """Joint angles (q1, q2) [rad] → the paper's absolute segment angles (θ1, θ2) = (q1, q1 + q2)."""
    q1, q2 = _pair('q', q)
    return np.array([q1, q1 + q2])


def to_relative(theta: Sequence[float]) -> np.ndarray:
    """The paper's absolute angles (θ1, θ2) [rad] → joint angles (q1, q2) = (θ1, θ2 − θ1)."""
    t1, t2 = _pair('theta', theta)
    return np.array([t1, t2 - t1])
