"""Rigid-body inertia of simple solids and of bodies made of several of them.

A :class:`Part` is a mass with its centre of mass and its inertia about that centre [kg·m²], in
one body frame; :func:`combine` sums parts with the parallel-axis theorem (Steiner).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput


@dataclass(frozen=True, kw_only=True)
class Part:
    """Mass [kg], centre of mass [m] and inertia about the COM [kg·m²], all in one body frame."""
    mass: float
    com: tuple[float, float, float]
    inertia: np.ndarray


def _check_positive(what: str, value: float) -> None:
    if not value > 0.0:
        raise InvalidInput(what, value, 'must be > 0')


def cylinder(mass: float, radius: float, length: float, start, end=None) -> Part:
    """Solid cylinder [kg, m] whose axis runs from ``start`` to ``end`` (a tube or a rod).

    With ``end`` None (or equal to ``start``) the cylinder is centred on ``start`` with its axis
    along z (a motor housing at a joint). I_axial = m r²/2, I_transverse = m (3r² + L²)/12.
    """
    _check_positive('cylinder mass', mass)
    _check_positive('cylinder radius', radius)
    start = np.asarray(start, dtype=float)
    end = start if end is None else np.asarray(end, dtype=float)
    span = end - start
    if np.linalg.norm(span) > 1e-12:
        axis = span / np.linalg.norm(span)
        length = float(np.linalg.norm(span))
        centre = (start + end) / 2
    else:
        _check_positive('cylinder length', length)
        axis = np.array([0.0, 0.0, 1.0])
        centre = start
    axial = mass * radius ** 2 / 2
    transverse = mass * (3 * radius ** 2 + length ** 2) / 12
    inertia = transverse * np.eye(3) + (axial - transverse) * np.outer(axis, axis)
    return Part(mass=mass, com=tuple(centre), inertia=inertia)


def box(mass: float, size, centre) -> Part:
    """Solid box [kg] of edge lengths ``size`` (x, y, z) [m] centred at ``centre`` [m]."""
    _check_positive('box mass', mass)
    sx, sy, sz = (float(s) for s in size)
    for s in (sx, sy, sz):
        _check_positive('box edge', s)
    inertia = mass / 12 * np.diag([sy ** 2 + sz ** 2, sx ** 2 + sz ** 2, sx ** 2 + sy ** 2])
    return Part(mass=mass, com=tuple(float(c) for c in centre), inertia=inertia)


def combine(parts: list[Part]) -> Part:
    """One rigid body from parts: total mass, common COM, inertia about it (parallel-axis theorem)."""
    if not parts:
        raise InvalidInput('parts', parts, 'need at least one part')
    mass = sum(p.mass for p in parts)
    com = sum(p.mass * np.asarray(p.com) for p in parts) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        r = np.asarray(p.com) - com
        inertia += p.inertia + p.mass * (r @ r * np.eye(3) - np.outer(r, r))
    return Part(mass=mass, com=tuple(com), inertia=(inertia + inertia.T) / 2)


def is_physical(inertia, tol: float = 1e-12) -> bool:
    """True when a 3×3 inertia is symmetric, positive definite and obeys the triangle inequality
    of its principal moments (I_a + I_b >= I_c)."""
    inertia = np.asarray(inertia, dtype=float)
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
        return False
    if not np.allclose(inertia, inertia.T, atol=tol):
        return False
    principal = np.linalg.eigvalsh(inertia)
    if not principal[0] > 0.0:
        return False
    a, b, c = principal
    return bool(a + b >= c - tol)
