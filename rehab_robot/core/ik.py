"""Human-to-robot inverse kinematics of the 9-DOF exoskeleton (Tsai et al. §III, eqs. 1-17, corrected).

Given the human shoulder S, elbow E and wrist W (world [m]), the parallel-motion principle fixes the
robot's pivots (u = (E−S)/|E−S| the upper arm, f = (W−E)/|W−E| the forearm):

* eq. 1: V_he = V_hew × V_hes = (W−E) × (S−E), the elbow normal n̂ = V_he/|V_he| (lateral of a right
  arm);
* eq. 2: O6 = E + l_hr·n̂;  eq. 3: O4 = O6 − d6·u (robot upper arm parallel to the human's);
  O7 = O6 + a7·f (= W + l_hr·n̂ when a7 equals the patient's forearm).

The DH chain (core/dh.py) then gives a closed form (DESIGN §5): with the heading frame H (x_h = the
horizontal projection of u, z_h = up, y_h = z_h × x_h) the chain has z4 = y_h and z5 = u, so

* eq. 17: q1 = d1 = O4.z − base.z (frames 1-4 all lie at height d1);
* eq. 11 (made consistent): O3 = O4 − a4·x_h;
* eqs. 12-14 (eq. 13's atan2 arguments swapped back): the planar links a2, a3 from the column axis to O3,
  cosθ3 = D, θ3 = atan2(±√(1−D²), D), θ2 = atan2(y3', x3') − atan2(a3·sinθ3, a2 + a3·cosθ3) with
  (x3', y3') = O3 in frame 1 (rotated by θ1 = π/2 about world z: x3' = Y, y3' = −X);
* eqs. 15-16 (corrected): the joint angles about the vertical add up to the heading ψ = atan2(u_y, u_x)
  of x4, so θ4 = ψ − π/2 − θ2 − θ3;
* eq. 9: q5 = θ5 + π/2 = −(elevation of the upper arm above the horizontal);
* eqs. 7-8: z6 = −n̂ (the elbow axis), θ6 = atan2(z6·x5, −z6·y5);
* eqs. 4-5: q7 = θ7 − π/2 = θ_hsew − π = −(elbow flexion);
* q8, q9 (the wrist, coaxial with the human's): q8 turns the hand about z7 (∥ the elbow axis, through
  O7 and W), q9 about the handle's long axis (z_V2 = −hand direction). Inputs: ``wrist_flexion``
  (positive in the elbow-flexion sense, so q8 = −wrist_flexion) and ``pronation`` (positive pronates
  the right forearm, q9 = pronation).

Branches: the planar 2-link has two solutions. ELBOW_OUT (θ3 ≥ 0) puts the link joint O2 to the right of
the line column → O3 seen from above: for the base behind and to the right of a right shoulder (the
default placement) that is out at the patient's right side, ~30 cm lateral of the shoulder; ELBOW_IN
puts it behind the patient's back. When tracking, the branch inside the limits nearest the previous
solution wins (continuity); without a previous solution the configured branch, else the other one.

Singularities and bad inputs raise typed errors (below), never NaN and never a silent clamp. The
single-pose solver is plain ``math`` on floats (it runs in the control loop); ``solve_batch`` is the
same math vectorised in numpy and agrees with it to rounding (numpy's SIMD atan2 differs from libm's
by an ulp).
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from .dh import JOINT_NAMES, ExoGeometry
from .errors import InvalidInput, UnreachablePose

TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi


class IkStatus(enum.IntEnum):
    """Outcome of one pose (the batch solver's per-pose code; each error class carries its own)."""
    OK = 0
    NON_FINITE = 1
    SEGMENT_LENGTH = 2
    ELBOW_EXTENDED = 3
    UPPER_ARM_VERTICAL = 4
    PLANAR_OUT_OF_REACH = 5
    JOINT_LIMIT = 6


class PlanarBranch(enum.IntEnum):
    """Sign of θ3 in the planar links a2-a3 (eq. 13's ±)."""
    ELBOW_OUT = 1   # θ3 ≥ 0: the link joint O2 away from the patient (for the default base placement)
    ELBOW_IN = -1


# --- errors ---------------------------------------------------------------------------------------

class NonFiniteArmPose(InvalidInput):
    """A shoulder, elbow or wrist coordinate is NaN or infinite."""
    status = IkStatus.NON_FINITE

    def __init__(self, point: str, value: object):
        super().__init__(point, value, 'every coordinate must be finite [m]')


class SegmentLengthMismatch(InvalidInput):
    """A measured arm segment disagrees with the configured patient."""
    status = IkStatus.SEGMENT_LENGTH

    def __init__(self, segment: str, measured: float, configured: float, tolerance: float):
        self.segment, self.measured, self.configured, self.tolerance = segment, measured, configured, tolerance
        super().__init__(f'{segment} length', measured,
                         f'differs from the configured patient ({configured:.4f} m) by more than '
                         f'{tolerance:.4f} m')


class ElbowExtended(UnreachablePose):
    """The elbow is (nearly) straight: the elbow normal V_he (eq. 1) and with it the elbow axis vanish."""
    status = IkStatus.ELBOW_EXTENDED

    def __init__(self, flexion: float, minimum: float):
        super().__init__('elbow nearly fully extended: the elbow axis is undefined, the robot holds its '
                         'last posture', elbow_flexion=flexion, minimum=minimum)


class UpperArmVertical(UnreachablePose):
    """The upper arm is within the cone about the vertical where the heading of x4 is undefined."""
    status = IkStatus.UPPER_ARM_VERTICAL

    def __init__(self, angle_from_vertical: float, cone: float):
        super().__init__('upper arm (nearly) vertical: the heading of the robot shoulder is undefined',
                         angle_from_vertical=angle_from_vertical, cone=cone)


class PlanarOutOfReach(UnreachablePose):
    """O3 lies outside the annulus the planar links a2, a3 reach about the column axis."""
    status = IkStatus.PLANAR_OUT_OF_REACH

    def __init__(self, distance: float, reach_min: float, reach_max: float):
        super().__init__('robot shoulder out of reach of the horizontal links a2, a3',
                         distance=distance, reach_min=reach_min, reach_max=reach_max)


class JointLimitExceeded(UnreachablePose):
    """A joint of the solution lies outside its limit."""
    status = IkStatus.JOINT_LIMIT

    def __init__(self, joint: str, value: float, lower: float, upper: float):
        self.joint = joint
        super().__init__(f'{joint} outside its limit', joint=joint, value=value, lower=lower, upper=upper)


# --- configuration --------------------------------------------------------------------------------

@dataclass(frozen=True, kw_only=True)
class IkOptions:
    """Thresholds of the singularity checks and the branch choice.

    min_elbow_flexion [rad]: poses straighter than this are refused (default 5°, the joint7 limit).
    vertical_cone [rad]: upper arm closer than this to the vertical is refused (default 3°).
    length_tolerance [m]: allowed disagreement of |E−S|, |W−E| with the patient's lengths (1 cm).
    planar_reach_margin [m]: O3 must stay this far inside the planar links' annulus (1 mm), where
    the two branches meet and joint speeds diverge.
    """
    min_elbow_flexion: float = math.radians(5.0)
    vertical_cone: float = math.radians(3.0)
    length_tolerance: float = 0.01
    planar_reach_margin: float = 1e-3
    planar_branch: PlanarBranch = PlanarBranch.ELBOW_OUT

    def __post_init__(self) -> None:
        for name, lo, hi in (('min_elbow_flexion', 0.0, HALF_PI), ('vertical_cone', 0.0, HALF_PI),
                             ('length_tolerance', 0.0, 0.1), ('planar_reach_margin', 0.0, 0.1)):
            value = getattr(self, name)
            if not lo < value <= hi:
                raise InvalidInput(name, value, f'must be within ({lo}, {hi}]')
        object.__setattr__(self, 'planar_branch', PlanarBranch(self.planar_branch))


@dataclass(frozen=True, kw_only=True)
class BatchIkResult:
    """Joints (N×9, JOINT_NAMES order, NaN on failed rows so they cannot be used by mistake) and the
    per-pose IkStatus codes (N,); ``ok`` is the mask of solved poses."""
    q: np.ndarray
    status: np.ndarray

    @property
    def ok(self) -> np.ndarray:
        return self.status == IkStatus.OK


def wrap(angle: float) -> float:
    """``angle`` [rad] wrapped to (−π, π]."""
    w = angle - TWO_PI * round(angle / TWO_PI)
    return w + TWO_PI if w <= -math.pi else w


def _wrap_array(angle: np.ndarray) -> np.ndarray:
    w = angle - TWO_PI * np.rint(angle / TWO_PI)
    return np.where(w <= -math.pi, w + TWO_PI, w)


# --- the single-pose solver (plain floats) ---------------------------------------------------------

def _unit(x: float, y: float, z: float) -> tuple[float, float, float, float]:
    n = math.sqrt(x * x + y * y + z * z)
    return x / n, y / n, z / n, n


def _check_finite(shoulder, elbow, wrist) -> None:
    for name, p in (('shoulder', shoulder), ('elbow', elbow), ('wrist', wrist)):
        if len(p) != 3:
            raise InvalidInput(name, p, 'must have three coordinates [m]')
        if not (math.isfinite(p[0]) and math.isfinite(p[1]) and math.isfinite(p[2])):
            raise NonFiniteArmPose(name, tuple(p))


def _planar_branches(X: float, Y: float, a2: float, a3: float, lo: float, hi: float):
    """Both (θ2, θ3) of eqs. 12-14 for O3 at (X, Y) [m] from the column axis; ELBOW_OUT first."""
    r2 = X * X + Y * Y
    r = math.sqrt(r2)
    if not lo <= r <= hi:
        raise PlanarOutOfReach(r, lo, hi)
    D = (r2 - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
    s = math.sqrt(max(0.0, 1.0 - D * D))  # rounding only: |D| <= 1 inside the reach checked above
    bearing = math.atan2(-X, Y)            # O3 in frame 1: (x3', y3') = (Y, −X)
    out = (wrap(bearing - math.atan2(a3 * s, a2 + a3 * D)), math.atan2(s, D))
    inn = (wrap(bearing - math.atan2(-a3 * s, a2 + a3 * D)), math.atan2(-s, D))
    return out, inn


def _check_limits(q, limits, first: int = 0) -> None:
    """Raise JointLimitExceeded for the first joint of ``q`` (joint index ``first`` on) outside its limit."""
    for i, value in enumerate(q, start=first):
        lo, hi = limits[i]
        if not lo <= value <= hi:
            raise JointLimitExceeded(JOINT_NAMES[i], value, lo, hi)


def _branch_ok(q2: float, q3: float, q4: float, limits) -> bool:
    return (limits[1][0] <= q2 <= limits[1][1] and limits[2][0] <= q3 <= limits[2][1]
            and limits[3][0] <= q4 <= limits[3][1])


def _angle_distance(a: tuple, b) -> float:
    return abs(wrap(a[0] - b[1])) + abs(wrap(a[1] - b[2])) + abs(wrap(a[2] - b[3]))


@dataclass(frozen=True, kw_only=True)
class IkSolver:
    """The human-to-robot IK for one robot geometry and one patient's segment lengths [m]."""
    geometry: ExoGeometry
    upper_arm_length: float
    forearm_length: float
    options: IkOptions = field(default_factory=IkOptions)
    _limits: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ('upper_arm_length', 'forearm_length'):
            value = getattr(self, name)
            if not 0.05 <= value <= 1.0:
                raise InvalidInput(name, value, 'must be a segment length within [0.05, 1] m')
        limits = tuple((self.geometry.limits[j].lower, self.geometry.limits[j].upper) for j in JOINT_NAMES)
        object.__setattr__(self, '_limits', limits)

    @classmethod
    def for_patient(cls, geometry: ExoGeometry, patient, options: IkOptions | None = None) -> 'IkSolver':
        """A solver for a PatientProfile's segment lengths on ``geometry``."""
        return cls(geometry=geometry, upper_arm_length=patient.upper_arm_length,
                   forearm_length=patient.forearm_length, options=options or IkOptions())

    @property
    def planar_reach(self) -> tuple[float, float]:
        """The annulus [m] about the column axis where O3 may lie (with the margin)."""
        g, m = self.geometry, self.options.planar_reach_margin
        return abs(g.a2 - g.a3) + m, g.a2 + g.a3 - m

    def solve(self, shoulder, elbow, wrist, previous=None, wrist_flexion: float = 0.0,
              pronation: float = 0.0) -> tuple[float, ...]:
        """Robot joints (q1 [m], q2…q9 [rad], JOINT_NAMES order) for the human pose S, E, W [m].

        ``previous`` (9 joint values) selects the planar branch nearest to it (tracking) and takes
        each revolute joint's 2π-equivalent nearest to it, so a joint that would have to jump
        across its ±π limit raises JointLimitExceeded instead of flipping. Raises the typed errors
        of this module (all InvalidInput or UnreachablePose).
        """
        _check_finite(shoulder, elbow, wrist)
        if previous is not None and len(previous) != 9:
            raise InvalidInput('previous', previous, 'must hold the 9 joint values of the last solution')
        if not (math.isfinite(wrist_flexion) and math.isfinite(pronation)):
            raise InvalidInput('wrist_flexion/pronation', (wrist_flexion, pronation), 'must be finite [rad]')
        g, opt = self.geometry, self.options
        ux, uy, uz, l_up = _unit(elbow[0] - shoulder[0], elbow[1] - shoulder[1], elbow[2] - shoulder[2])
        fx, fy, fz, l_fore = _unit(wrist[0] - elbow[0], wrist[1] - elbow[1], wrist[2] - elbow[2])
        self._check_lengths(l_up, l_fore)
        # eq. 1 normalised: V_hew × V_hes = l_fore·l_up·(u × f)
        nx, ny, nz = uy * fz - uz * fy, uz * fx - ux * fz, ux * fy - uy * fx
        sin_flex = math.sqrt(nx * nx + ny * ny + nz * nz)
        flexion = math.atan2(sin_flex, ux * fx + uy * fy + uz * fz)   # eq. 4: π − θ_hsew
        if not flexion >= opt.min_elbow_flexion:
            raise ElbowExtended(flexion, opt.min_elbow_flexion)
        nx, ny, nz = nx / sin_flex, ny / sin_flex, nz / sin_flex
        horiz = math.sqrt(ux * ux + uy * uy)
        if not horiz >= math.sin(opt.vertical_cone):
            raise UpperArmVertical(math.atan2(horiz, abs(uz)), opt.vertical_cone)
        hx, hy = ux / horiz, uy / horiz                                # x_h; y_h = (−hy, hx, 0)
        # eqs. 2-3: the robot elbow and shoulder pivots
        o6x, o6y, o6z = elbow[0] + g.l_hr * nx, elbow[1] + g.l_hr * ny, elbow[2] + g.l_hr * nz
        o4x, o4y, o4z = o6x - g.d6 * ux, o6y - g.d6 * uy, o6z - g.d6 * uz
        base = g.base_xyz
        q1 = o4z - base[2]                                             # eq. 17
        psi = math.atan2(uy, ux)
        branches = _planar_branches(o4x - g.a4 * hx - base[0], o4y - g.a4 * hy - base[1],
                                    g.a2, g.a3, *self.planar_reach)
        q2, q3 = self._choose_branch(branches, psi, previous)
        q4 = wrap(psi - HALF_PI - q2 - q3)                             # eqs. 15-16 corrected
        q5 = -math.atan2(uz, horiz)                                    # eq. 9: θ5 + π/2
        # eqs. 7-8: z6 = −n̂; x5 = cosθ5·x_h − sinθ5·z_h = −uz·x_h + horiz·z_h, y5 = −y_h
        q6 = math.atan2(uz * (nx * hx + ny * hy) - horiz * nz, nx * hy - ny * hx)
        if previous is not None:   # a revolute joint cannot jump by 2π between two poses
            q2, q3, q4, q6 = (previous[1] + wrap(q2 - previous[1]), previous[2] + wrap(q3 - previous[2]),
                              previous[3] + wrap(q4 - previous[3]), previous[5] + wrap(q6 - previous[5]))
        q = (q1, q2, q3, q4, q5, q6, -flexion, 0.0 - wrist_flexion, pronation)
        _check_limits(q, self._limits)
        return q

    def _check_lengths(self, l_up: float, l_fore: float) -> None:
        tol = self.options.length_tolerance
        if not abs(l_up - self.upper_arm_length) <= tol:
            raise SegmentLengthMismatch('upper arm', l_up, self.upper_arm_length, tol)
        if not abs(l_fore - self.forearm_length) <= tol:
            raise SegmentLengthMismatch('forearm', l_fore, self.forearm_length, tol)

    def _choose_branch(self, branches, psi: float, previous) -> tuple[float, float]:
        """(q2, q3) of the branch inside the limits, nearest ``previous`` or else the configured one."""
        limits = self._limits
        if self.options.planar_branch is PlanarBranch.ELBOW_IN:
            branches = (branches[1], branches[0])
        candidates = []
        for q2, q3 in branches:
            q4 = wrap(psi - HALF_PI - q2 - q3)
            if _branch_ok(q2, q3, q4, limits):
                candidates.append((q2, q3, q4))
        if not candidates:   # report the preferred branch's offending joint
            q2, q3 = branches[0]
            _check_limits((q2, q3, wrap(psi - HALF_PI - q2 - q3)), limits, first=1)
        if previous is not None and len(candidates) == 2:
            if _angle_distance(candidates[1], previous) < _angle_distance(candidates[0], previous):
                return candidates[1][0], candidates[1][1]
        return candidates[0][0], candidates[0][1]

    def solve_batch(self, shoulder, elbow, wrist, previous=None, wrist_flexion=0.0,
                    pronation=0.0) -> BatchIkResult:
        """The same IK vectorised over N poses: arrays (N, 3) [m] → BatchIkResult.

        ``previous`` (N×9, optional) plays the role of ``solve``'s per pose. A row's status is the
        code of the error ``solve`` would raise for it (same order of checks).
        """
        return _solve_batch(self, np.asarray(shoulder, float), np.asarray(elbow, float),
                            np.asarray(wrist, float), previous, wrist_flexion, pronation)


# --- the batch solver (numpy) ---------------------------------------------------------------------

def _set(status: np.ndarray, bad: np.ndarray, code: IkStatus) -> None:
    status[(status == IkStatus.OK) & bad] = code


def _solve_batch(solver: IkSolver, S, E, W, previous, wrist_flexion, pronation) -> BatchIkResult:
    if not (S.ndim == 2 and S.shape[1] == 3 and S.shape == E.shape == W.shape):
        raise InvalidInput('shoulder/elbow/wrist', (S.shape, E.shape, W.shape), 'must all be arrays (N, 3) [m]')
    g, opt, limits = solver.geometry, solver.options, solver._limits
    n = S.shape[0]
    status = np.zeros(n, dtype=np.int8)
    with np.errstate(all='ignore'):
        _set(status, ~np.all(np.isfinite(np.hstack([S, E, W])), axis=1), IkStatus.NON_FINITE)
        up, fore = E - S, W - E
        l_up = np.sqrt(up[:, 0] ** 2 + up[:, 1] ** 2 + up[:, 2] ** 2)
        l_fore = np.sqrt(fore[:, 0] ** 2 + fore[:, 1] ** 2 + fore[:, 2] ** 2)
        _set(status, ~(np.abs(l_up - solver.upper_arm_length) <= opt.length_tolerance), IkStatus.SEGMENT_LENGTH)
        _set(status, ~(np.abs(l_fore - solver.forearm_length) <= opt.length_tolerance), IkStatus.SEGMENT_LENGTH)
        ux, uy, uz = up[:, 0] / l_up, up[:, 1] / l_up, up[:, 2] / l_up
        fx, fy, fz = fore[:, 0] / l_fore, fore[:, 1] / l_fore, fore[:, 2] / l_fore
        nx, ny, nz = uy * fz - uz * fy, uz * fx - ux * fz, ux * fy - uy * fx
        sin_flex = np.sqrt(nx * nx + ny * ny + nz * nz)
        flexion = np.arctan2(sin_flex, ux * fx + uy * fy + uz * fz)
        _set(status, ~(flexion >= opt.min_elbow_flexion), IkStatus.ELBOW_EXTENDED)
        nx, ny, nz = nx / sin_flex, ny / sin_flex, nz / sin_flex
        horiz = np.sqrt(ux * ux + uy * uy)
        _set(status, ~(horiz >= math.sin(opt.vertical_cone)), IkStatus.UPPER_ARM_VERTICAL)
        hx, hy = ux / horiz, uy / horiz
        o6x, o6y, o6z = E[:, 0] + g.l_hr * nx, E[:, 1] + g.l_hr * ny, E[:, 2] + g.l_hr * nz
        o4x, o4y, o4z = o6x - g.d6 * ux, o6y - g.d6 * uy, o6z - g.d6 * uz
        q1 = o4z - g.base_xyz[2]
        psi = np.arctan2(uy, ux)
        X, Y = o4x - g.a4 * hx - g.base_xyz[0], o4y - g.a4 * hy - g.base_xyz[1]
        q2, q3 = _planar_batch(solver, X, Y, psi, previous, status)
        q4 = _wrap_array(psi - HALF_PI - q2 - q3)
        q5 = -np.arctan2(uz, horiz)
        q6 = np.arctan2(uz * (nx * hx + ny * hy) - horiz * nz, nx * hy - ny * hx)
        if previous is not None:
            prev = np.asarray(previous, float)
            q2, q3 = prev[:, 1] + _wrap_array(q2 - prev[:, 1]), prev[:, 2] + _wrap_array(q3 - prev[:, 2])
            q4, q6 = prev[:, 3] + _wrap_array(q4 - prev[:, 3]), prev[:, 5] + _wrap_array(q6 - prev[:, 5])
        q = np.column_stack([q1, q2, q3, q4, q5, q6, -flexion,
                             np.broadcast_to(0.0 - np.asarray(wrist_flexion, float), (n,)),
                             np.broadcast_to(np.asarray(pronation, float), (n,))])
        if not (np.all(np.isfinite(wrist_flexion)) and np.all(np.isfinite(pronation))):
            raise InvalidInput('wrist_flexion/pronation', (wrist_flexion, pronation), 'must be finite [rad]')
        for i in range(9):
            _set(status, ~((limits[i][0] <= q[:, i]) & (q[:, i] <= limits[i][1])), IkStatus.JOINT_LIMIT)
    q[status != IkStatus.OK] = np.nan
    return BatchIkResult(q=q, status=status)


def _planar_batch(solver: IkSolver, X, Y, psi, previous, status):
    """Vectorised eqs. 12-14 with the branch choice of IkSolver._choose_branch."""
    g, limits = solver.geometry, solver._limits
    lo, hi = solver.planar_reach
    r2 = X * X + Y * Y
    r = np.sqrt(r2)
    _set(status, ~((lo <= r) & (r <= hi)), IkStatus.PLANAR_OUT_OF_REACH)
    D = (r2 - g.a2 * g.a2 - g.a3 * g.a3) / (2.0 * g.a2 * g.a3)
    s = np.sqrt(np.maximum(0.0, 1.0 - D * D))
    bearing = np.arctan2(-X, Y)
    first = 1.0 if solver.options.planar_branch is PlanarBranch.ELBOW_OUT else -1.0
    cand = []
    for sign in (first, -first):
        q2 = _wrap_array(bearing - np.arctan2(sign * g.a3 * s, g.a2 + g.a3 * D))
        q3 = np.arctan2(sign * s, D)
        q4 = _wrap_array(psi - HALF_PI - q2 - q3)
        ok = ((limits[1][0] <= q2) & (q2 <= limits[1][1]) & (limits[2][0] <= q3) & (q3 <= limits[2][1])
              & (limits[3][0] <= q4) & (q4 <= limits[3][1]))
        cand.append((q2, q3, q4, ok))
    use_second = ~cand[0][3] & cand[1][3]
    if previous is not None:
        prev = np.asarray(previous, float)
        if prev.shape != (X.shape[0], 9):
            raise InvalidInput('previous', prev.shape, f'must be an array ({X.shape[0]}, 9)')
        dist = [np.abs(_wrap_array(c[0] - prev[:, 1])) + np.abs(_wrap_array(c[1] - prev[:, 2]))
                + np.abs(_wrap_array(c[2] - prev[:, 3])) for c in cand]
        use_second |= cand[0][3] & cand[1][3] & (dist[1] < dist[0])
    # neither branch inside the limits: keep the preferred one, the limit check below flags it
    q2 = np.where(use_second, cand[1][0], cand[0][0])
    q3 = np.where(use_second, cand[1][1], cand[0][1])
    return q2, q3
