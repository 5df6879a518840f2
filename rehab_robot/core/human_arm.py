"""The patient's right arm as three points: shoulder S, elbow E, wrist W (world frame [m]).

Joint-angle convention (ISB-like, Y-X-Y of the humerus translated to `world`: x right, y forward,
z up), all [rad]:

* ``plane`` — plane of elevation: the azimuth of the upper arm's plane, 0 = frontal plane (abduction,
  arm to the right), +π/2 = sagittal plane in front (forward flexion), −π/2 = behind (extension),
  > π/2 = across the body (horizontal adduction);
* ``elevation`` — angle between the upper arm and the downward vertical (0 hanging, π/2 horizontal);
* ``rotation`` — humeral axial rotation, positive internal (the flexed forearm swings toward the body);
* ``flexion`` — elbow flexion, 0 = straight.

Humerus orientation R = Rz(plane)·Ry(−elevation)·Rz(rotation) applied to the rest pose (upper arm
along −z, forearm flexing toward +y): u = R·(−z), forearm f = R·(cos(flexion)·(−z) + sin(flexion)·y).
At plane = elevation = rotation = 0 with 90° flexion the forearm points forward.

The inverse places the elbow for a wrist target: it lies on a circle about the S–W axis (swivel
angle 0 = the elbow lowest, positive raising it outward: e2 = e1 × ŵ). The paper's passive
mode resolves this redundancy by minimum elbow movement: the point of the circle nearest the previous
elbow.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput, UnreachablePose

HALF_PI = 0.5 * math.pi


class WristOutOfReach(UnreachablePose):
    """The wrist target is farther from (or nearer to) the shoulder than the arm can reach."""

    def __init__(self, distance: float, reach_min: float, reach_max: float):
        super().__init__('wrist target out of the arm\'s reach', distance=distance,
                         reach_min=reach_min, reach_max=reach_max)


@dataclass(frozen=True, kw_only=True)
class HumanArm:
    """Segment lengths [m] (shoulder→elbow, elbow→wrist centres) and the shoulder in `world` [m]."""
    upper_arm_length: float
    forearm_length: float
    shoulder: tuple[float, float, float]

    def __post_init__(self) -> None:
        for name in ('upper_arm_length', 'forearm_length'):
            if not 0.05 <= getattr(self, name) <= 1.0:
                raise InvalidInput(name, getattr(self, name), 'must be a segment length within [0.05, 1] m')
        if len(self.shoulder) != 3 or not all(math.isfinite(v) for v in self.shoulder):
            raise InvalidInput('shoulder', self.shoulder, 'must be three finite numbers [m]')
        object.__setattr__(self, 'shoulder', tuple(float(v) for v in self.shoulder))

    @classmethod
    def from_patient(cls, patient) -> 'HumanArm':
        """The arm of a PatientProfile."""
        return cls(upper_arm_length=patient.upper_arm_length, forearm_length=patient.forearm_length,
                   shoulder=tuple(patient.shoulder_position))


@dataclass(frozen=True, kw_only=True)
class ArmAngles:
    """Human arm joint angles [rad] in the convention of this module."""
    plane: float
    elevation: float
    rotation: float
    flexion: float


@dataclass(frozen=True, kw_only=True)
class ArmPose:
    """Shoulder, elbow and wrist centres in `world` [m]."""
    shoulder: tuple[float, float, float]
    elbow: tuple[float, float, float]
    wrist: tuple[float, float, float]


@dataclass(frozen=True, kw_only=True)
class RangeOfMotion:
    """A typical adult's range of motion [rad] (AAOS-style clinical values).

    Flexion/abduction up to 180°, extension 60°, horizontal adduction (plane of elevation beyond the
    sagittal plane) up to 130°, internal rotation 70°, external 90°, elbow flexion 0-150°. The
    maximum elevation depends on the plane: it falls linearly from 180° (frontal plane) to the
    extension limit (plane −90°).
    """
    flexion: float = math.radians(180.0)
    extension: float = math.radians(60.0)
    abduction: float = math.radians(180.0)
    plane_max: float = math.radians(130.0)
    internal_rotation: float = math.radians(70.0)
    external_rotation: float = math.radians(90.0)
    elbow_flexion: float = math.radians(150.0)

    def max_elevation(self, plane):
        """Largest elevation [rad] in the plane of elevation ``plane`` [rad] (floats or arrays)."""
        behind = self.abduction + (self.abduction - self.extension) * np.asarray(plane) / HALF_PI
        front = np.where(np.asarray(plane) <= HALF_PI, self.abduction + (self.flexion - self.abduction)
                         * np.asarray(plane) / HALF_PI, self.flexion)
        return np.where(np.asarray(plane) < 0.0, behind, front)

    def contains(self, angles: ArmAngles) -> bool:
        """Whether ``angles`` lie inside this range of motion."""
        return bool(-HALF_PI <= angles.plane <= self.plane_max
                    and 0.0 <= angles.elevation <= self.max_elevation(angles.plane)
                    and -self.external_rotation <= angles.rotation <= self.internal_rotation
                    and 0.0 <= angles.flexion <= self.elbow_flexion)

    def sample(self, rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
        """``n`` poses drawn uniformly inside the range (arrays ``plane``, ``elevation``, ``rotation``,
        ``flexion`` [rad]); elevation uniform in its plane's range."""
        plane = rng.uniform(-HALF_PI, self.plane_max, n)
        return dict(plane=plane, elevation=rng.uniform(0.0, 1.0, n) * self.max_elevation(plane),
                    rotation=rng.uniform(-self.external_rotation, self.internal_rotation, n),
                    flexion=rng.uniform(0.0, self.elbow_flexion, n))


def forward_batch(arm: HumanArm, plane, elevation, rotation, flexion) -> tuple[np.ndarray, ...]:
    """S, E, W (each N×3 [m]) for arrays of joint angles [rad] (convention in the module docstring)."""
    plane, elevation = np.asarray(plane, float), np.asarray(elevation, float)
    rotation, flexion = np.asarray(rotation, float), np.asarray(flexion, float)
    cp, sp = np.cos(plane), np.sin(plane)
    ce, se = np.cos(elevation), np.sin(elevation)
    cr, sr = np.cos(rotation), np.sin(rotation)
    # R = Rz(plane)·Ry(−elevation)·Rz(rotation); u = R·(−z), and R·y (the flexion direction)
    u = np.stack([cp * se, sp * se, -ce], axis=-1)
    ry = np.stack([-cp * ce * sr - sp * cr, -sp * ce * sr + cp * cr, -se * sr], axis=-1)
    f = np.cos(flexion)[..., None] * u + np.sin(flexion)[..., None] * ry
    S = np.broadcast_to(np.asarray(arm.shoulder, float), u.shape)
    E = S + arm.upper_arm_length * u
    W = E + arm.forearm_length * f
    return S, E, W


def forward(arm: HumanArm, angles: ArmAngles) -> ArmPose:
    """The arm pose for one set of joint angles."""
    S, E, W = forward_batch(arm, [angles.plane], [angles.elevation], [angles.rotation], [angles.flexion])
    return ArmPose(shoulder=tuple(S[0]), elbow=tuple(E[0]), wrist=tuple(W[0]))


@dataclass(frozen=True, kw_only=True)
class ElbowCircle:
    """Where the elbow can be for a given wrist: centre [m], radius [m], axis ŵ (S→W) and the in-plane
    basis e1 (swivel 0: lowest, or a fallback when ŵ is vertical) and e2 = e1 × ŵ (positive swivel
    raises the elbow outward, to the right of a right arm reaching forward)."""
    centre: np.ndarray
    radius: float
    axis: np.ndarray
    e1: np.ndarray
    e2: np.ndarray


def elbow_circle(arm: HumanArm, wrist) -> ElbowCircle:
    """The circle of elbow positions for the wrist at ``wrist`` [m] (law of cosines on S-E-W).

    Raises WristOutOfReach when |W − S| is outside [|l1 − l2|, l1 + l2], InvalidInput when non-finite.
    When S–W is within 1e-9 of vertical, "lowest" is undefined and swivel 0 points backward (−y).
    """
    W = np.asarray(wrist, float)
    if W.shape != (3,) or not np.all(np.isfinite(W)):
        raise InvalidInput('wrist', wrist, 'must be three finite numbers [m]')
    S = np.asarray(arm.shoulder)
    l1, l2 = arm.upper_arm_length, arm.forearm_length
    sw = W - S
    d = float(np.linalg.norm(sw))
    if not abs(l1 - l2) <= d <= l1 + l2:
        raise WristOutOfReach(d, abs(l1 - l2), l1 + l2)
    axis = sw / d
    along = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d)
    radius = math.sqrt(max(0.0, l1 * l1 - along * along))  # rounding only, d checked above
    e1 = _perpendicular(np.array([0.0, 0.0, -1.0]), axis)
    if np.linalg.norm(e1) < 1e-9:
        e1 = _perpendicular(np.array([0.0, -1.0, 0.0]), axis)
    e1 = e1 / np.linalg.norm(e1)
    return ElbowCircle(centre=S + along * axis, radius=radius, axis=axis, e1=e1, e2=np.cross(e1, axis))


def _perpendicular(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    return v - (v @ axis) * axis


def elbow_at_swivel(circle: ElbowCircle, swivel: float) -> np.ndarray:
    """The elbow [m] at swivel angle ``swivel`` [rad] (0 = lowest)."""
    return circle.centre + circle.radius * (math.cos(swivel) * circle.e1 + math.sin(swivel) * circle.e2)


def swivel_of(circle: ElbowCircle, elbow) -> float:
    """The swivel angle [rad] of the point of the circle nearest ``elbow``."""
    r = np.asarray(elbow, float) - circle.centre
    return math.atan2(float(r @ circle.e2), float(r @ circle.e1))


def inverse(arm: HumanArm, wrist, previous_elbow=None, swivel: float = 0.0) -> ArmPose:
    """The arm pose reaching ``wrist`` [m].

    With ``previous_elbow`` [m] the elbow is the point of its circle nearest it (minimum elbow
    movement, the paper's passive mode); otherwise it sits at ``swivel`` [rad] (default 0: lowest).
    """
    circle = elbow_circle(arm, wrist)
    if previous_elbow is not None:
        prev = np.asarray(previous_elbow, float)
        if prev.shape != (3,) or not np.all(np.isfinite(prev)):
            raise InvalidInput('previous_elbow', previous_elbow, 'must be three finite numbers [m]')
        swivel = swivel_of(circle, prev)
    elif not math.isfinite(swivel):
        raise InvalidInput('swivel', swivel, 'must be finite [rad]')
    E = elbow_at_swivel(circle, swivel)
    return ArmPose(shoulder=arm.shoulder, elbow=tuple(E.tolist()), wrist=tuple(float(v) for v in wrist))


def angles_of(pose: ArmPose) -> ArmAngles:
    """Joint angles [rad] of a pose (the inverse of ``forward`` away from the hanging-arm gimbal lock,
    where plane and rotation are not separable and plane is set to 0)."""
    S, E, W = (np.asarray(p, float) for p in (pose.shoulder, pose.elbow, pose.wrist))
    u = (E - S) / np.linalg.norm(E - S)
    f = (W - E) / np.linalg.norm(W - E)
    elevation = math.atan2(math.hypot(u[0], u[1]), -u[2])
    plane = math.atan2(u[1], u[0]) if math.hypot(u[0], u[1]) > 1e-12 else 0.0
    flexion = math.atan2(float(np.linalg.norm(np.cross(u, f))), float(u @ f))
    # R·y at rotation 0 and R·x at rotation 0 span the plane ⊥ u; the forearm's direction in it gives rotation
    cp, sp, ce, se = math.cos(plane), math.sin(plane), math.cos(elevation), math.sin(elevation)
    y0 = np.array([-sp, cp, 0.0])
    x0 = np.array([cp * ce, sp * ce, se])
    perp = f - (f @ u) * u
    rotation = math.atan2(-float(perp @ x0), float(perp @ y0)) if np.linalg.norm(perp) > 1e-12 else 0.0
    return ArmAngles(plane=plane, elevation=elevation, rotation=rotation, flexion=flexion)
