"""Small pure helpers that write URDF XML text (no file IO).

Every number is written with ``repr`` (the shortest text that reads back as the same float), so
the generated URDF is byte-for-byte stable and reads back exactly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from .errors import InvalidInput


@dataclass(frozen=True, kw_only=True)
class Inertial:
    """Mass [kg], centre of mass in the link frame [m], inertia about the COM in link axes [kg·m²]."""
    mass: float
    com: tuple[float, float, float]
    inertia: np.ndarray  # 3×3, symmetric


def fmt(value: float) -> str:
    """A float as URDF text: shortest round-trip repr; -0.0 is written as 0.0 for stable text."""
    value = float(value)
    if not math.isfinite(value):
        raise InvalidInput('URDF number', value, 'must be finite')
    if value == 0.0:
        value = 0.0
    return repr(value)


def vec(values) -> str:
    """Three numbers as a space-separated URDF vector."""
    values = tuple(values)
    if len(values) != 3:
        raise InvalidInput('URDF vector', values, 'must have 3 components')
    return ' '.join(fmt(v) for v in values)


def origin(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> str:
    """``<origin>``: translation [m] and roll-pitch-yaw [rad] (R = Rz(yaw)·Ry(pitch)·Rx(roll))."""
    return f'<origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>'


def inertial(spec: Inertial) -> str:
    """``<inertial>`` block of a link (COM origin, link-frame axes)."""
    I = np.asarray(spec.inertia, dtype=float)
    return (
        '<inertial>'
        f'{origin(spec.com)}'
        f'<mass value="{fmt(spec.mass)}"/>'
        f'<inertia ixx="{fmt(I[0, 0])}" ixy="{fmt(I[0, 1])}" ixz="{fmt(I[0, 2])}" '
        f'iyy="{fmt(I[1, 1])}" iyz="{fmt(I[1, 2])}" izz="{fmt(I[2, 2])}"/>'
        '</inertial>'
    )


def link(name: str, spec: Inertial | None = None, visuals: tuple[str, ...] = ()) -> str:
    """``<link>``, with an inertial block when ``spec`` is given (a massless frame otherwise) and
    the given ``<visual>`` elements (what viewers such as Foxglove and RViz draw)."""
    if spec is None and not visuals:
        return f'  <link name={quoteattr(name)}/>'
    body = ([inertial(spec)] if spec is not None else []) + list(visuals)
    return f'  <link name={quoteattr(name)}>\n    ' + '\n    '.join(body) + '\n  </link>'


def cylinder_visual(start, end, radius: float, *, length: float | None = None) -> str:
    """``<visual>`` of a cylinder [m] from ``start`` to ``end`` (link frame); with ``length`` given, a
    cylinder of that length centred on ``start`` along the link's z axis instead (a joint housing)."""
    import math
    if length is not None:
        centre, rpy, height = tuple(start), (0.0, 0.0, 0.0), length
    else:
        d = [e - s for s, e in zip(start, end)]
        height = math.sqrt(sum(c * c for c in d))
        centre = tuple((s + e) / 2 for s, e in zip(start, end))
        # Rz(yaw)·Ry(pitch) turns the cylinder's z axis onto the segment.
        rpy = (0.0, math.atan2(math.hypot(d[0], d[1]), d[2]), math.atan2(d[1], d[0]))
    return (f'<visual>{origin(centre, rpy)}<geometry><cylinder radius="{fmt(radius)}" '
            f'length="{fmt(height)}"/></geometry></visual>')


@dataclass(frozen=True, kw_only=True)
class Limit:
    """URDF ``<limit>``: position [m|rad], velocity [m/s|rad/s], effort [N|N·m]."""
    lower: float
    upper: float
    velocity: float
    effort: float


def joint(name: str, kind: str, parent: str, child: str, *, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0),
          axis=(0.0, 0.0, 1.0), limit: Limit | None = None) -> str:
    """``<joint>`` of type ``fixed``, ``revolute`` or ``prismatic``.

    The child frame is ``parent · origin(xyz, rpy) · motion(q about/along axis)``; moving joints need
    a ``limit``.
    """
    if kind not in ('fixed', 'revolute', 'prismatic'):
        raise InvalidInput('joint type', kind, "must be 'fixed', 'revolute' or 'prismatic'")
    lines = [f'  <joint name={quoteattr(name)} type="{kind}">',
             f'    <parent link={quoteattr(parent)}/>',
             f'    <child link={quoteattr(child)}/>',
             f'    {origin(xyz, rpy)}']
    if kind != 'fixed':
        if limit is None:
            raise InvalidInput(f'joint {name} limit', None, 'a moving joint needs limits')
        lines.append(f'    <axis xyz="{vec(axis)}"/>')
        lines.append(f'    <limit lower="{fmt(limit.lower)}" upper="{fmt(limit.upper)}" '
                     f'velocity="{fmt(limit.velocity)}" effort="{fmt(limit.effort)}"/>')
    lines.append('  </joint>')
    return '\n'.join(lines)


def robot(name: str, elements: list[str], comment: str = '') -> str:
    """A complete URDF document from link/joint elements (newline-terminated)."""
    head = ['<?xml version="1.0"?>']
    if comment:
        if '--' in comment:
            raise InvalidInput('URDF comment', comment, "must not contain '--'")
        head.append(f'<!-- {comment} -->')
    head.append(f'<robot name={quoteattr(name)}>')
    return '\n'.join(head + elements + ['</robot>']) + '\n'
