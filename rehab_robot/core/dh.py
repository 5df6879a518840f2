"""Denavit-Hartenberg model of the 9-DOF exoskeleton (Tsai et al., Table I).

Convention: standard DH, ``T_i = Rz(theta_i) · Tz(d_i) · Tx(a_i) · Rx(alpha_i)``. The joint variable
``q`` is zero at the home pose: for revolute joints ``theta_i = q_i + home_i``; joint 1 is prismatic
(``d_1 = q_1``) with the constant rotation ``theta_1 = home_1 = pi/2``. V1 and V2 are fixed rows
(theta_V1 = pi/2, theta_V2 = 0). Frame numbering: after row k the chain is at frame k; the named
pivots are O4 (robot shoulder), O6 (robot elbow), O7 (robot wrist) (paper §III).

Table I leaves a2, a3, a4, a8, aV1, d9 and the base placement open; ExoGeometry holds our choices
(see config/exo9_geometry.yaml and README). d6 is the robot upper arm (26-34 cm), a7 the robot
forearm (24-30 cm).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import ConfigurationError

HALF_PI = math.pi / 2
JOINT_NAMES = tuple(f'joint{i}' for i in range(1, 10))
#: DH rows in chain order; None marks a fixed row (V1, V2) that has no joint variable.
ROW_NAMES = ('1', '2', '3', '4', '5', '6', '7', '8', 'V1', 'V2', '9')
UPPER_ARM_RANGE = (0.26, 0.34)  # [m] the robot's upper-arm adjustment (paper §II.A)
FOREARM_RANGE = (0.24, 0.30)    # [m] the robot's forearm adjustment


@dataclass(frozen=True, kw_only=True)
class DHRow:
    """One row of the DH table. Lengths [m], angles [rad]."""
    name: str
    theta: float        # constant part of theta (the home offset for revolute joints)
    d: float            # constant part of d
    a: float
    alpha: float
    joint: str | None   # 'joint1'…'joint9', or None for a fixed row
    prismatic: bool = False


@dataclass(frozen=True, kw_only=True)
class JointLimit:
    """Position [m or rad], velocity [m/s or rad/s] and effort [N or N·m] limits of one joint."""
    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True, kw_only=True)
class ExoGeometry:
    """The exoskeleton's dimensions [m] and the human-robot parallel distance l_hr [m]."""
    a2: float = 0.32
    a3: float = 0.32
    a4: float = 0.12
    d6: float = 0.32          # robot upper arm l_rse
    a7: float = 0.26          # robot forearm l_rew
    a8: float = 0.04
    aV1: float = 0.08
    d9: float = 0.08
    l_hr: float = 0.08        # eq. 2: robot elbow pivot offset along the elbow normal
    base_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)  # frame 0 in world [m]
    limits: dict[str, JointLimit] = field(default_factory=lambda: dict(DEFAULT_LIMITS))

    def __post_init__(self) -> None:
        for name in ('a2', 'a3', 'a4', 'a8', 'aV1', 'd9', 'l_hr'):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ConfigurationError(name, value, 'must be a length within [0, 1] m')
        if not UPPER_ARM_RANGE[0] <= self.d6 <= UPPER_ARM_RANGE[1]:
            raise ConfigurationError('d6', self.d6, f'robot upper arm must be within {UPPER_ARM_RANGE} m')
        if not FOREARM_RANGE[0] <= self.a7 <= FOREARM_RANGE[1]:
            raise ConfigurationError('a7', self.a7, f'robot forearm must be within {FOREARM_RANGE} m')
        if len(self.base_xyz) != 3 or not all(math.isfinite(v) for v in self.base_xyz):
            raise ConfigurationError('base_xyz', self.base_xyz, 'must be three finite numbers [m]')
        missing = set(JOINT_NAMES) - set(self.limits)
        if missing:
            raise ConfigurationError('limits', sorted(missing), 'every joint needs limits')
        for name, lim in self.limits.items():
            if not lim.lower < lim.upper:
                raise ConfigurationError(f'limits.{name}', (lim.lower, lim.upper), 'lower must be < upper')

    def dh_rows(self) -> tuple[DHRow, ...]:
        """The DH table of Table I with this geometry filled in."""
        return (
            DHRow(name='1', theta=HALF_PI, d=0.0, a=0.0, alpha=0.0, joint='joint1', prismatic=True),
            DHRow(name='2', theta=0.0, d=0.0, a=self.a2, alpha=0.0, joint='joint2'),
            DHRow(name='3', theta=0.0, d=0.0, a=self.a3, alpha=0.0, joint='joint3'),
            DHRow(name='4', theta=0.0, d=0.0, a=self.a4, alpha=-HALF_PI, joint='joint4'),
            DHRow(name='5', theta=-HALF_PI, d=0.0, a=0.0, alpha=-HALF_PI, joint='joint5'),
            DHRow(name='6', theta=0.0, d=self.d6, a=0.0, alpha=HALF_PI, joint='joint6'),
            DHRow(name='7', theta=HALF_PI, d=0.0, a=self.a7, alpha=0.0, joint='joint7'),
            DHRow(name='8', theta=0.0, d=0.0, a=self.a8, alpha=HALF_PI, joint='joint8'),
            DHRow(name='V1', theta=HALF_PI, d=0.0, a=self.aV1, alpha=0.0, joint=None),
            DHRow(name='V2', theta=0.0, d=0.0, a=0.0, alpha=-HALF_PI, joint=None),
            DHRow(name='9', theta=0.0, d=self.d9, a=0.0, alpha=0.0, joint='joint9'),
        )


#: Joint limits [m | rad], velocities, efforts. Chosen to cover the circle task and the human range
#: of motion the robot follows, and to keep the elbow 5° short of full extension (the singularity
#: where the elbow normal V_he vanishes).
DEFAULT_LIMITS = {
    'joint1': JointLimit(lower=0.60, upper=1.60, velocity=0.25, effort=400.0),
    'joint2': JointLimit(lower=-math.pi, upper=math.pi, velocity=1.5, effort=60.0),
    'joint3': JointLimit(lower=-math.pi, upper=math.pi, velocity=1.5, effort=60.0),
    'joint4': JointLimit(lower=-math.pi, upper=math.pi, velocity=1.5, effort=40.0),
    'joint5': JointLimit(lower=-1.50, upper=1.50, velocity=1.5, effort=40.0),
    'joint6': JointLimit(lower=-math.pi, upper=math.pi, velocity=1.5, effort=20.0),
    'joint7': JointLimit(lower=-2.62, upper=-0.087, velocity=2.0, effort=20.0),
    'joint8': JointLimit(lower=-1.2, upper=1.2, velocity=2.0, effort=5.0),
    'joint9': JointLimit(lower=-1.5, upper=1.5, velocity=2.0, effort=5.0),
}


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH transform Rz(theta)·Tz(d)·Tx(a)·Rx(alpha) as a 4×4 array."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def dh_frames(geometry: ExoGeometry, q) -> dict[str, np.ndarray]:
    """World poses (4×4) of every DH frame at joint values ``q`` (9 values, joint1…joint9).

    Keys are the row names of ROW_NAMES ('1' … '9', 'V1', 'V2') plus '0' (the base).
    """
    q = np.asarray(q, dtype=float)
    if q.shape != (9,):
        raise ValueError(f'q must have 9 values, got shape {q.shape}')
    T = np.eye(4)
    T[:3, 3] = geometry.base_xyz
    frames = {'0': T.copy()}
    index = {name: i for i, name in enumerate(JOINT_NAMES)}
    for row in geometry.dh_rows():
        theta, d = row.theta, row.d
        if row.joint is not None:
            if row.prismatic:
                d += q[index[row.joint]]
            else:
                theta += q[index[row.joint]]
        T = T @ dh_transform(theta, d, row.a, row.alpha)
        frames[row.name] = T.copy()
    return frames


def home_q() -> np.ndarray:
    """Joint values at the DH table's home pose (all zero except the column height d1 [m]).

    A kinematic reference, not a pose to command: its elbow is fully extended (q7 = 0), the singular
    pose the joint7 limit keeps the robot 5° away from.
    """
    q = np.zeros(9)
    q[0] = 1.10
    return q
