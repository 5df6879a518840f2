"""The robot's transform tree as robot_state_publisher publishes it: one transform per URDF joint.

For every URDF joint the transform from its parent link to its child link is
``origin(xyz, rpy) · motion(q)``: a turn by ``q`` [rad] about ``axis`` (revolute, continuous), a slide
by ``q`` [m] along it (prismatic), nothing (fixed). Fixed joints never change, so they are published
once on /tf_static; every other joint goes on /tf for each joint state that names it. What
robot_state_publisher (Jazzy) does at the edges, and this module copies:

* a joint state's names that are no URDF joint are ignored; a movable joint the state does not name
  gets no transform (its last one stays valid downstream);
* a ``<mimic joint=… multiplier=… offset=…>`` joint follows its leader: q = multiplier·q_leader + offset;
* ``floating`` joints are skipped (no transform at all); ``planar`` joints are treated as fixed (what
  kdl_parser turns them into).

The URDF text is parsed here (as urdfdom does) rather than read back from Pinocchio: Pinocchio folds
fixed joints into frames and keeps no parent-link / child-link / axis record per URDF joint, which is
exactly what /tf carries. Rotations are unit quaternions ``(x, y, z, w)``; URDF ``rpy`` means
``R = Rz(yaw)·Ry(pitch)·Rx(roll)``.
"""
from __future__ import annotations

import enum
import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput


class JointKind(enum.Enum):
    FIXED = 'fixed'
    REVOLUTE = 'revolute'
    CONTINUOUS = 'continuous'
    PRISMATIC = 'prismatic'
    FLOATING = 'floating'
    PLANAR = 'planar'


#: Kinds whose transform depends on the joint position (published on /tf).
MOVING_KINDS = frozenset((JointKind.REVOLUTE, JointKind.CONTINUOUS, JointKind.PRISMATIC))


@dataclass(frozen=True, kw_only=True)
class Transform:
    """The pose of ``child`` in ``parent``: translation [m] and unit quaternion (x, y, z, w)."""
    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]

    def matrix(self) -> np.ndarray:
        """The 4×4 homogeneous matrix of this transform."""
        T = np.eye(4)
        T[:3, :3] = quaternion_matrix(self.rotation)
        T[:3, 3] = self.translation
        return T


@dataclass(frozen=True, kw_only=True)
class Mimic:
    """``<mimic>``: this joint's position is ``multiplier · q(joint) + offset``."""
    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True, kw_only=True)
class UrdfJoint:
    """One URDF joint: its kind, links, origin (a Transform parent → joint frame) and unit axis."""
    name: str
    kind: JointKind
    origin: Transform
    axis: tuple[float, float, float]
    mimic: Mimic | None = None

    @property
    def parent(self) -> str:
        return self.origin.parent

    @property
    def child(self) -> str:
        return self.origin.child


# -- quaternions (x, y, z, w) -----------------------------------------------------------------------
def quaternion_multiply(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    """Hamilton product ``a ⊗ b`` (rotation b first, then a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def axis_angle_quaternion(axis: Sequence[float], angle: float) -> tuple[float, float, float, float]:
    """Rotation by ``angle`` [rad] about the unit vector ``axis``."""
    s = math.sin(angle / 2.0)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2.0))


def rpy_quaternion(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """URDF roll-pitch-yaw [rad] as a quaternion: ``Rz(yaw)·Ry(pitch)·Rx(roll)``."""
    qz = axis_angle_quaternion((0.0, 0.0, 1.0), yaw)
    qy = axis_angle_quaternion((0.0, 1.0, 0.0), pitch)
    qx = axis_angle_quaternion((1.0, 0.0, 0.0), roll)
    return quaternion_multiply(quaternion_multiply(qz, qy), qx)


def quaternion_matrix(q: Sequence[float]) -> np.ndarray:
    """3×3 rotation matrix of the unit quaternion ``q`` = (x, y, z, w)."""
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _rotate(q: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    return tuple(quaternion_matrix(q) @ np.asarray(v, dtype=float))


# -- URDF parsing ------------------------------------------------------------------------------------
def _floats(element: ET.Element | None, attribute: str, default: str, what: str, n: int = 3) -> tuple[float, ...]:
    text = default if element is None else element.get(attribute, default)
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        raise InvalidInput(what, text, f'must be {n} numbers') from None
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise InvalidInput(what, text, f'must be {n} finite numbers')
    return values


def _link_attr(joint: ET.Element, tag: str, name: str) -> str:
    element = joint.find(tag)
    link = None if element is None else element.get('link')
    if not link:
        raise InvalidInput(f'joint {name} <{tag} link=…>', link, 'is missing')
    return link


def _parse_joint(element: ET.Element) -> UrdfJoint:
    name = element.get('name') or ''
    if not name:
        raise InvalidInput('URDF joint name', name, 'is missing')
    try:
        kind = JointKind(element.get('type'))
    except ValueError:
        raise InvalidInput(f'joint {name} type', element.get('type'),
                           f'must be one of {", ".join(k.value for k in JointKind)}') from None
    parent, child = _link_attr(element, 'parent', name), _link_attr(element, 'child', name)
    origin = element.find('origin')
    xyz = _floats(origin, 'xyz', '0 0 0', f'joint {name} origin xyz')
    rpy = _floats(origin, 'rpy', '0 0 0', f'joint {name} origin rpy')
    axis = np.asarray(_floats(element.find('axis'), 'xyz', '1 0 0', f'joint {name} axis'))
    norm = float(np.linalg.norm(axis))
    if kind in MOVING_KINDS and not norm > 0.0:
        raise InvalidInput(f'joint {name} axis', axis.tolist(), 'must not be the zero vector')
    mimic = None
    m = element.find('mimic')
    if m is not None:
        leader = m.get('joint')
        if not leader:
            raise InvalidInput(f'joint {name} <mimic joint=…>', leader, 'is missing')
        mult, = _floats(m, 'multiplier', '1', f'joint {name} mimic multiplier', 1)
        offset, = _floats(m, 'offset', '0', f'joint {name} mimic offset', 1)
        mimic = Mimic(joint=leader, multiplier=mult, offset=offset)
    return UrdfJoint(name=name, kind=kind, mimic=mimic,
                     axis=tuple(axis / norm) if norm > 0.0 else (1.0, 0.0, 0.0),
                     origin=Transform(parent=parent, child=child, translation=xyz, rotation=rpy_quaternion(*rpy)))


def parse_urdf_joints(urdf_xml: str) -> tuple[UrdfJoint, ...]:
    """Every ``<joint>`` of a URDF document, in document order."""
    try:
        root = ET.fromstring(urdf_xml)
    except ET.ParseError as exc:
        raise InvalidInput('URDF', f'{len(urdf_xml)} characters', f'is not well-formed XML ({exc})') from None
    if root.tag != 'robot':
        raise InvalidInput('URDF root element', root.tag, "must be <robot>")
    joints = tuple(_parse_joint(e) for e in root.findall('joint'))
    names = [j.name for j in joints]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InvalidInput('URDF joint names', dup, 'must be unique')
    for j in joints:
        if j.mimic is not None and j.mimic.joint not in names:
            raise InvalidInput(f'joint {j.name} mimics', j.mimic.joint, 'is no joint of this URDF')
    return joints


# -- the tree ----------------------------------------------------------------------------------------
class TfTree:
    """The transforms robot_state_publisher would publish for one URDF."""

    def __init__(self, joints: Iterable[UrdfJoint]):
        joints = tuple(joints)
        self.static: tuple[Transform, ...] = tuple(
            j.origin for j in joints if j.kind in (JointKind.FIXED, JointKind.PLANAR))
        self.moving: tuple[UrdfJoint, ...] = tuple(j for j in joints if j.kind in MOVING_KINDS)

    @classmethod
    def from_urdf(cls, urdf_xml: str) -> 'TfTree':
        return cls(parse_urdf_joints(urdf_xml))

    @property
    def moving_joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.moving)

    def static_transforms(self) -> tuple[Transform, ...]:
        """The fixed joints' transforms (for /tf_static, published once)."""
        return self.static

    def transforms(self, names: Sequence[str], positions: Sequence[float]) -> list[Transform]:
        """The movable joints' transforms at a joint state (for /tf), in URDF order.

        ``names`` / ``positions`` as in sensor_msgs/JointState [rad | m]; unknown names are ignored and
        joints the state does not name are left out (robot_state_publisher's rules).
        """
        names, positions = list(names), list(positions)
        if len(names) != len(positions):
            raise InvalidInput('joint state', f'{len(names)} names, {len(positions)} positions',
                               'needs one position per name')
        bad = [n for n, p in zip(names, positions) if not math.isfinite(p)]
        if bad:
            raise InvalidInput('joint positions', {n: positions[names.index(n)] for n in bad},
                               'must be finite (no NaN or infinity)')
        q = dict(zip(names, (float(p) for p in positions)))
        out = []
        for j in self.moving:
            if j.mimic is not None:
                if j.mimic.joint not in q:
                    continue
                value = j.mimic.multiplier * q[j.mimic.joint] + j.mimic.offset
            elif j.name in q:
                value = q[j.name]
            else:
                continue
            out.append(joint_transform(j, value))
        return out


def joint_transform(joint: UrdfJoint, q: float) -> Transform:
    """Parent link → child link of ``joint`` at position ``q`` [rad | m]: ``origin · motion(q)``."""
    o = joint.origin
    if joint.kind is JointKind.PRISMATIC:
        step = _rotate(o.rotation, tuple(a * q for a in joint.axis))
        return Transform(parent=o.parent, child=o.child, rotation=o.rotation,
                         translation=tuple(t + s for t, s in zip(o.translation, step)))
    if joint.kind in (JointKind.REVOLUTE, JointKind.CONTINUOUS):
        return Transform(parent=o.parent, child=o.child, translation=o.translation,
                         rotation=quaternion_multiply(o.rotation, axis_angle_quaternion(joint.axis, q)))
    raise InvalidInput(f'joint {joint.name} type', joint.kind.value, 'does not move')


def world_poses(transforms: Iterable[Transform], root: str) -> dict[str, np.ndarray]:
    """4×4 pose in ``root`` of every link reachable from ``root`` by composing ``transforms``."""
    children: dict[str, list[Transform]] = {}
    for t in transforms:
        children.setdefault(t.parent, []).append(t)
    poses = {root: np.eye(4)}
    stack = [root]
    while stack:
        parent = stack.pop()
        for t in children.get(parent, ()):
            if t.child in poses:
                raise InvalidInput('transform tree', t.child, 'has more than one parent (or a cycle)')
            poses[t.child] = poses[parent] @ t.matrix()
            stack.append(t.child)
    return poses
