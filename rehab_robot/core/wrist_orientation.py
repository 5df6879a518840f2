"""The hand's orientation on /human/arm_pose ↔ the robot's two wrist angles (joints 8 and 9).

Convention: the wrist pose's orientation is the rotation R of the hand *relative to its neutral
posture*, in world axes; identity = neutral wrist (no flexion, no pronation). The shoulder and elbow
orientations carry nothing. With f̂ = (W−E)/|W−E| the forearm and n̂ the elbow normal of eq. 1
(V_he = (W−E) × (S−E), normalised), the robot's wrist can follow

    R = Rot(n̂, wrist_flexion) · Rot(−f̂, pronation)

— flexion about the elbow axis (positive in the elbow-flexion sense), then pronation about the
flexed hand's long axis (positive pronates the right forearm) — exactly what core.ik's q8 = −wrist_flexion
and q9 = pronation produce (checked by forward kinematics in the tests). The third rotation, radial/
ulnar deviation about n̂ × f̂ (f̂ × n̂ here), has no robot joint: more than ``deviation_tolerance`` of it
is refused (WristDeviation), never silently dropped.

Quaternions are (x, y, z, w), as in geometry_msgs/Quaternion.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput, UnreachablePose

#: How far from unit norm a quaternion may be [1] (float32 round trips stay well inside).
UNIT_TOLERANCE = 1e-6


class WristDeviation(UnreachablePose):
    """The hand is turned about the axis the robot's wrist cannot turn about (radial/ulnar deviation)."""

    def __init__(self, deviation: float, tolerance: float):
        self.deviation, self.tolerance = deviation, tolerance
        super().__init__('wrist radial/ulnar deviation: the robot wrist has no joint for it',
                         deviation=deviation, tolerance=tolerance)


@dataclass(frozen=True, kw_only=True)
class WristAngles:
    """The robot wrist's targets [rad] (core.ik.IkSolver.solve's ``wrist_flexion``, ``pronation``)."""
    wrist_flexion: float
    pronation: float


NEUTRAL = WristAngles(wrist_flexion=0.0, pronation=0.0)


def forearm_basis(shoulder, elbow, wrist) -> np.ndarray:
    """3×3 columns (−f̂, f̂ × n̂, n̂): the hand axis, the deviation axis and the elbow normal (eq. 1)."""
    S, E, W = (np.asarray(p, float) for p in (shoulder, elbow, wrist))
    fore = W - E
    n = np.cross(fore, S - E)
    norm_f, norm_n = float(np.linalg.norm(fore)), float(np.linalg.norm(n))
    if not (norm_f > 0.0 and norm_n > 1e-12 * norm_f):
        raise InvalidInput('arm pose', (S.tolist(), E.tolist(), W.tolist()),
                           'elbow straight or segments of zero length: the forearm frame is undefined')
    f, n = fore / norm_f, n / norm_n
    return np.column_stack([-f, np.cross(f, n), n])


def quaternion_matrix(quaternion) -> np.ndarray:
    """The rotation matrix of a unit quaternion (x, y, z, w); InvalidInput unless finite and unit."""
    q = np.asarray(quaternion, float)
    if q.shape != (4,) or not np.all(np.isfinite(q)):
        raise InvalidInput('quaternion', quaternion, 'must be four finite numbers (x, y, z, w)')
    norm = float(np.linalg.norm(q))
    if not abs(norm - 1.0) <= UNIT_TOLERANCE:
        raise InvalidInput('quaternion', quaternion, f'must have unit norm (got {norm:.9g})')
    x, y, z, w = q / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_quaternion(R: np.ndarray) -> np.ndarray:
    """The unit quaternion (x, y, z, w), w ≥ 0, of a rotation matrix (Shepperd's method)."""
    R = np.asarray(R, float)
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = np.array([(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[i], q[j], q[k] = s / 4, (R[j, i] + R[i, j]) / s, (R[k, i] + R[i, k]) / s
        q[3] = (R[k, j] - R[j, k]) / s
    q /= np.linalg.norm(q)
    return -q if q[3] < 0.0 else q


def wrist_angles(shoulder, elbow, wrist, quaternion, deviation_tolerance: float) -> WristAngles:
    """Wrist flexion and pronation [rad] of the hand rotation ``quaternion`` (x, y, z, w) at arm pose S, E, W [m].

    R expressed in forearm_basis is Rz(flexion)·Ry(deviation)·Rx(pronation); ``deviation`` [rad] beyond
    ``deviation_tolerance`` [rad] raises WristDeviation. The identity is NEUTRAL exactly.
    """
    if not 0.0 <= deviation_tolerance <= math.pi / 2:
        raise InvalidInput('deviation_tolerance', deviation_tolerance, 'must be within [0, π/2] rad')
    R = quaternion_matrix(quaternion)
    if np.array_equal(R, np.eye(3)):   # the usual case: exactly neutral, not neutral ± rounding, and
        return NEUTRAL                 # no forearm frame needed (a straight elbow is the IK's to refuse)
    L = forearm_basis(shoulder, elbow, wrist)
    local = L.T @ R @ L
    deviation = math.asin(min(1.0, max(-1.0, -float(local[2, 0]))))
    if not abs(deviation) <= deviation_tolerance:
        raise WristDeviation(deviation, deviation_tolerance)
    return WristAngles(wrist_flexion=math.atan2(float(local[1, 0]), float(local[0, 0])),
                       pronation=math.atan2(float(local[2, 1]), float(local[2, 2])))


def wrist_quaternion(shoulder, elbow, wrist, angles: WristAngles) -> np.ndarray:
    """The hand rotation (x, y, z, w) that wrist_angles maps back to ``angles`` (no deviation)."""
    a, c = angles.wrist_flexion, angles.pronation
    if not (math.isfinite(a) and math.isfinite(c)):
        raise InvalidInput('wrist angles', (a, c), 'must be finite [rad]')
    ca, sa, cc, sc = math.cos(a), math.sin(a), math.cos(c), math.sin(c)
    local = np.array([[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]]) @ np.array(
        [[1.0, 0.0, 0.0], [0.0, cc, -sc], [0.0, sc, cc]])
    L = forearm_basis(shoulder, elbow, wrist)
    return matrix_quaternion(L @ local @ L.T)
