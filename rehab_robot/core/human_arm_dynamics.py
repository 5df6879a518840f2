"""The patient's arm as a 4-DOF rigid-body chain (Pinocchio model built in code).

Joints (``HUMAN_JOINT_NAMES``), all revolute, the shoulder's three at the fixed shoulder position of
the PatientProfile (`world` frame, x right, y forward, z up), in this order:

* ``shoulder_flexion``  about world +x: raises the hanging arm forward (0 = hanging, π/2 = forward);
* ``shoulder_abduction`` about the (flexed) −y axis: swings the arm out to the patient's right;
* ``shoulder_rotation`` about the upper arm's own axis (internal rotation positive);
* ``elbow_flexion`` about the upper arm's local +x at the elbow (0 = straight, π/2 = right angle).

At q = 0 the arm hangs straight down: S = shoulder_position, E = S − L_u·ẑ, W = E − L_f·ẑ, with L_u, L_f
the profile's upper_arm_length and forearm_length — the same segment lengths as core/human_arm.py.
This X-Y'-Z' shoulder sequence is singular only when the upper arm points straight sideways (±x), far
from the circle task in front of the shoulder.

Inertias are uniform rods about their centre of mass (radius 4.5 cm upper arm, 3.5 cm forearm, for the
small axial term); the upper arm's centre of mass is at 0.436·L_u from the shoulder and the forearm +
hand's at 0.682·L_f from the elbow (Winter, *Biomechanics and Motor Control of Human Movement*, Table
4.1): the hand's mass moves the forearm's centre of mass distally.

The passive joint model is what a relaxed arm does: a weak spring toward a hanging neutral pose, viscous
damping, and a stiff (but tissue-soft) spring-damper beyond the anatomical range of motion.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .errors import ConfigurationError, InvalidInput
from .patient_profile import PatientProfile

HUMAN_JOINT_NAMES = ('shoulder_flexion', 'shoulder_abduction', 'shoulder_rotation', 'elbow_flexion')
NQ_HUMAN = len(HUMAN_JOINT_NAMES)
UPPER_ARM_COM = 0.436   # fraction of L_u from the shoulder (Winter Table 4.1)
FOREARM_COM = 0.682     # fraction of L_f from the elbow, forearm + hand (Winter Table 4.1)
UPPER_ARM_RADIUS = 0.045  # [m] only for the small inertia about the segment's own axis
FOREARM_RADIUS = 0.035    # [m]
GRAVITY = np.array([0.0, 0.0, -9.81])  # [m/s²]


@dataclass(frozen=True, kw_only=True)
class HumanJointPassive:
    """Passive behaviour of one human joint.

    ``stiffness`` [N·m/rad] pulls toward ``neutral`` [rad]; ``damping`` [N·m·s/rad] is viscous;
    beyond [``lower``, ``upper``] [rad] (the range of motion) a stop of ``stop_stiffness`` [N·m/rad]
    and ``stop_damping`` [N·m·s/rad] pushes back.
    """
    neutral: float
    stiffness: float
    damping: float
    lower: float
    upper: float
    stop_stiffness: float = 60.0
    stop_damping: float = 1.0

    def __post_init__(self) -> None:
        for name in ('stiffness', 'damping', 'stop_stiffness', 'stop_damping'):
            if not 0.0 <= getattr(self, name) < 1e5:
                raise ConfigurationError(name, getattr(self, name), 'must be within [0, 1e5)')
        if not self.lower < self.upper:
            raise ConfigurationError('lower/upper', (self.lower, self.upper), 'lower must be < upper [rad]')
        if not self.lower <= self.neutral <= self.upper:
            raise ConfigurationError('neutral', self.neutral, f'must lie in [{self.lower}, {self.upper}] rad')


#: A relaxed adult arm: ~1 N·m/rad of passive stiffness, 0.3-1 N·m·s/rad of damping (the order of
#: magnitude of published passive joint measurements: a dropped arm swings with a damping ratio of
#: ~0.25 at the shoulder, ~0.5 at the elbow), range of motion of a healthy shoulder and elbow.
DEFAULT_PASSIVE = (
    HumanJointPassive(neutral=0.0, stiffness=1.0, damping=1.0, lower=-0.9, upper=3.0),
    HumanJointPassive(neutral=0.1, stiffness=1.0, damping=1.0, lower=-0.5, upper=2.6),
    HumanJointPassive(neutral=0.0, stiffness=0.5, damping=0.2, lower=-1.3, upper=1.3),
    HumanJointPassive(neutral=0.3, stiffness=0.5, damping=0.3, lower=0.0, upper=2.5),
)


@dataclass(frozen=True, kw_only=True)
class HumanArmParams:
    """The passive joint model, one HumanJointPassive per joint of HUMAN_JOINT_NAMES."""
    passive: tuple[HumanJointPassive, ...] = field(default_factory=lambda: DEFAULT_PASSIVE)

    def __post_init__(self) -> None:
        if len(self.passive) != NQ_HUMAN:
            raise ConfigurationError('passive', len(self.passive), f'needs {NQ_HUMAN} joints')


def _rod(mass: float, length: float, radius: float, com: float) -> pin.Inertia:
    """A uniform rod along −z of the body frame, centre of mass at −com·length."""
    axial = 0.5 * mass * radius ** 2
    transverse = mass * (3.0 * radius ** 2 + length ** 2) / 12.0
    return pin.Inertia(mass, np.array([0.0, 0.0, -com * length]),
                       np.diag([transverse, transverse, axial]))


def build_human_model(profile: PatientProfile) -> pin.Model:
    """The Pinocchio model of the patient's arm (joints HUMAN_JOINT_NAMES; frames shoulder, elbow, wrist).

    Lengths [m] and masses [kg] from ``profile``; gravity −9.81 m/s² along world z.
    """
    lu, lf = profile.upper_arm_length, profile.forearm_length
    model = pin.Model()
    model.name = 'human_arm'
    model.gravity = pin.Motion(GRAVITY, np.zeros(3))
    root = pin.SE3(np.eye(3), np.array(profile.shoulder_position, dtype=float))
    j_flex = model.addJoint(0, pin.JointModelRX(), root, 'shoulder_flexion')
    j_abd = model.addJoint(j_flex, pin.JointModelRevoluteUnaligned(np.array([0.0, -1.0, 0.0])),
                           pin.SE3.Identity(), 'shoulder_abduction')
    j_rot = model.addJoint(j_abd, pin.JointModelRZ(), pin.SE3.Identity(), 'shoulder_rotation')
    model.appendBodyToJoint(j_rot, _rod(profile.upper_arm_mass, lu, UPPER_ARM_RADIUS, UPPER_ARM_COM),
                            pin.SE3.Identity())
    j_elb = model.addJoint(j_rot, pin.JointModelRX(), pin.SE3(np.eye(3), np.array([0.0, 0.0, -lu])),
                           'elbow_flexion')
    model.appendBodyToJoint(j_elb, _rod(profile.forearm_mass, lf, FOREARM_RADIUS, FOREARM_COM),
                            pin.SE3.Identity())
    model.addFrame(pin.Frame('shoulder', j_rot, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    model.addFrame(pin.Frame('elbow', j_elb, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    model.addFrame(pin.Frame('wrist', j_elb, pin.SE3(np.eye(3), np.array([0.0, 0.0, -lf])),
                             pin.FrameType.OP_FRAME))
    return model


class HumanArmDynamics:
    """Forward dynamics of the patient's arm: passive joints, gravity, external joint torques.

    Holds the Pinocchio model/data and precomputed frame ids; it has no state of its own (the plant
    owns q, v). After ``update_kinematics(q)`` the data holds joint placements and Jacobians.
    """

    def __init__(self, profile: PatientProfile, params: HumanArmParams | None = None):
        self.profile = profile
        self.params = params or HumanArmParams()
        self.model = build_human_model(profile)
        self.data = self.model.createData()
        p = self.params.passive
        self._neutral = np.array([j.neutral for j in p])
        self._k = np.array([j.stiffness for j in p])
        self._b = np.array([j.damping for j in p])
        self._lower = np.array([j.lower for j in p])
        self._upper = np.array([j.upper for j in p])
        self._k_stop = np.array([j.stop_stiffness for j in p])
        self._b_stop = np.array([j.stop_damping for j in p])
        self.upper_arm_joint = self.model.getJointId('shoulder_rotation')
        self.forearm_joint = self.model.getJointId('elbow_flexion')
        self.frame_ids = {name: self.model.getFrameId(name) for name in ('shoulder', 'elbow', 'wrist')}

    def refresh_data(self) -> None:
        """Create the Pinocchio Data anew (after frames were added to the model)."""
        self.data = self.model.createData()

    # --- kinematics ---------------------------------------------------------------------------
    def update_kinematics(self, q: np.ndarray) -> None:
        """Joint placements and Jacobians at q [rad] into self.data."""
        pin.computeJointJacobians(self.model, self.data, q)

    def joint_points(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World positions [m] of shoulder S, elbow E and wrist W at q [rad]."""
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return tuple(self.data.oMf[self.frame_ids[n]].translation.copy() for n in ('shoulder', 'elbow', 'wrist'))

    # --- dynamics -----------------------------------------------------------------------------
    def passive_torque(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Passive joint torques [N·m] of the relaxed arm at (q [rad], v [rad/s]): spring, damping, stops."""
        tau = -self._k * (q - self._neutral) - self._b * v
        pen = q - np.minimum(np.maximum(q, self._lower), self._upper)   # 0 inside the range of motion
        if pen @ pen > 0.0:
            stop = -self._k_stop * pen - (pen != 0.0) * self._b_stop * v
            tau += stop * (stop * pen <= 0.0)   # a stop pushes back, never pulls in
        return tau

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Joint accelerations [rad/s²] under gravity and total joint torque ``tau`` [N·m] (ABA)."""
        return pin.aba(self.model, self.data, q, v, tau)

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """Joint torques [N·m] that hold the arm still against gravity at q."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def energy(self, q: np.ndarray, v: np.ndarray) -> float:
        """Kinetic + gravitational potential energy [J] (no passive springs)."""
        return float(pin.computeKineticEnergy(self.model, self.data, q, v)
                     + pin.computePotentialEnergy(self.model, self.data, q))


def hanging_pose() -> np.ndarray:
    """The relaxed neutral pose [rad] (arm hanging, slight elbow flexion)."""
    return np.array([j.neutral for j in DEFAULT_PASSIVE])


def pose_to_angles(shoulder, elbow, wrist) -> np.ndarray:
    """Joint angles [rad] that point the upper arm S→E and the forearm E→W (positions in `world` [m]).

    Only directions are used (segment lengths come from the profile). With the elbow straight the
    upper arm's rotation is undefined and is set to 0.
    """
    s, e, w = (np.asarray(x, dtype=float) for x in (shoulder, elbow, wrist))
    u, f = e - s, w - e
    nu, nf = np.linalg.norm(u), np.linalg.norm(f)
    if not (nu > 1e-6 and nf > 1e-6):
        raise InvalidInput('arm pose', (s.tolist(), e.tolist(), w.tolist()),
                           'shoulder, elbow and wrist must be distinct finite points')
    u, f = u / nu, f / nf
    # u = (sin b, cos b·sin a, −cos b·cos a) for flexion a, abduction b (module docstring)
    b = math.asin(max(-1.0, min(1.0, u[0])))
    a = math.atan2(u[1], -u[2])
    r0 = pin.utils.rotate('x', a) @ pin.utils.rotate('y', -b)
    fl = r0.T @ f
    # fl = (−sin c·sin d, cos c·sin d, −cos d) for rotation c, elbow flexion d
    d = math.acos(max(-1.0, min(1.0, -fl[2])))
    c = math.atan2(-fl[0], fl[1]) if math.sin(d) > 1e-6 else 0.0
    return np.array([a, b, c, d])
