"""The straps between the patient's arm and the exoskeleton: spring-damper couplings at two cuffs.

Geometry (parallel-motion principle, Tsai et al. eqs. 1-3): the human arm runs parallel to the robot
arm, displaced by l_hr along the robot elbow axis. The robot elbow pivot is O6 = E + l_hr·n̂ with the
elbow frame's z6 = −n̂ (n̂ = V_he/|V_he|, eq. 1), so the human point paired with a robot point p on the
robot upper arm or forearm is p + l_hr·z6 (z6 = z axis of the URDF frame ``elbow_pivot``, the joint-7
axis; it is the same axis on link6 and link7, so p + l_hr·z6 is a point fixed to the robot link).

Each cuff is a 3-D spring-damper between two material points, fixed when the plant starts:
r on the robot link (``upper_arm_cuff`` on link6, ``forearm_cuff`` on link7, shifted by l_hr·z6) and
h on the human segment (upper arm, forearm) at the same place. So the straps are relaxed at the start
and at any configuration where the two arms are again parallel in the same way.

Force on the robot (what the strain gauges feel): F = k·(h − r) + c·(ḣ − ṙ); the human gets −F.
They enter the two bodies' dynamics as joint torques through the Jacobian transposes of the two points:
τ_robot = J_r(q_r)ᵀ·F, τ_human = −J_h(q_h)ᵀ·F.

Defaults: k = 2000 N/m, c = 30 N·s/m per cuff. A padded strap on soft tissue is 1-3 kN/m (a 1 cm
squeeze carries 20 N); c gives a damping ratio of roughly 0.3-0.5 on the forearm's effective mass
(~0.5-1 kg at the cuff), and c/m·dt and √(k/m)·dt stay ≪ 1 at 1 kHz (stable with the plant's
semi-implicit Euler).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import ConfigurationError

CUFF_NAMES = ('upper_arm', 'forearm')
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
ROBOT_CUFF_FRAMES = {'upper_arm': 'upper_arm_cuff', 'forearm': 'forearm_cuff'}
HUMAN_SEGMENT_JOINTS = {'upper_arm': 'shoulder_rotation', 'forearm': 'elbow_flexion'}
ELBOW_FRAME = 'elbow_pivot'


@dataclass(frozen=True, kw_only=True)
class CuffParams:
    """Strap stiffness [N/m] and damping [N·s/m] (the same for both cuffs)."""
    stiffness: float = 2000.0
    damping: float = 30.0

    def __post_init__(self) -> None:
        if not 0.0 < self.stiffness <= 2e4:
            raise ConfigurationError('cuff stiffness', self.stiffness, 'must be within (0, 20000] N/m')
        if not 0.0 <= self.damping <= 500.0:
            raise ConfigurationError('cuff damping', self.damping, 'must be within [0, 500] N·s/m')


@dataclass(frozen=True, kw_only=True)
class CuffAttachment:
    """Where one strap is fixed: a point on a robot joint's body and one on a human joint's body,
    each in that body's frame [m]; ``robot_frame`` is the URDF cuff frame (its axes are the sensor's)."""
    name: str
    robot_joint: int
    robot_local: tuple[float, float, float]
    robot_frame: int
    human_joint: int
    human_local: tuple[float, float, float]


def paired_human_point(robot_model: pin.Model, robot_data: pin.Data, frame: str, l_hr: float) -> np.ndarray:
    """World position [m] of the human point paired with the origin of robot ``frame``: p + l_hr·z6.

    Needs the robot's joint placements up to date (forwardKinematics)."""
    pin.updateFramePlacements(robot_model, robot_data)
    p = robot_data.oMf[robot_model.getFrameId(frame)].translation
    z6 = robot_data.oMf[robot_model.getFrameId(ELBOW_FRAME)].rotation[:, 2]
    return p + l_hr * z6


def attach(robot_model: pin.Model, robot_data: pin.Data, human_model: pin.Model, human_data: pin.Data,
           l_hr: float) -> tuple[CuffAttachment, ...]:
    """Fix the two straps at the current configurations (both datas' joint placements up to date).

    The robot point is the cuff frame's origin shifted by l_hr·z6; the human point is the same world
    point expressed in the human segment's frame, so both straps start relaxed.
    """
    out = []
    for name in CUFF_NAMES:
        fid = robot_model.getFrameId(ROBOT_CUFF_FRAMES[name])
        rj = robot_model.frames[fid].parentJoint
        r_world = paired_human_point(robot_model, robot_data, ROBOT_CUFF_FRAMES[name], l_hr)
        hj = human_model.getJointId(HUMAN_SEGMENT_JOINTS[name])
        out.append(CuffAttachment(
            name=name, robot_joint=rj, robot_frame=fid,
            robot_local=tuple(robot_data.oMi[rj].actInv(r_world)),
            human_joint=hj, human_local=tuple(human_data.oMi[hj].actInv(r_world))))
    return tuple(out)


def add_strap_frames(robot_model: pin.Model, human_model: pin.Model, attachments: tuple[CuffAttachment, ...]
                     ) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Add an operational frame at each strap end (``strap_<cuff>``) to both models; return their ids.

    The robot's strap frame has the cuff frame's axes (the sensors' axes), so its world rotation is
    the sensor frame's. Pinocchio frame Jacobians and placements are then one call each — a strap
    end is evaluated 2000 times a second per body. The models' Data must be created anew afterwards.
    """
    robot_ids, human_ids = [], []
    for a in attachments:
        cuff = robot_model.frames[a.robot_frame]
        placement = pin.SE3(cuff.placement.rotation, np.array(a.robot_local))
        robot_ids.append(robot_model.addFrame(pin.Frame(f'strap_{a.name}', a.robot_joint, a.robot_frame,
                                                        placement, pin.FrameType.OP_FRAME)))
        parent = human_model.getFrameId(human_model.names[a.human_joint])
        human_ids.append(human_model.addFrame(pin.Frame(f'strap_{a.name}', a.human_joint, parent,
                                                        pin.SE3(np.eye(3), np.array(a.human_local)),
                                                        pin.FrameType.OP_FRAME)))
    return tuple(robot_ids), tuple(human_ids)


class CuffCoupling:
    """Evaluates the two straps: forces and the joint torques they put on robot and human.

    Built on the strap frames of ``add_strap_frames``. ``evaluate`` needs both datas after
    ``pin.computeJointJacobians`` at the current q; velocities are passed in. Both straps are stacked
    (6 rows) so one matrix-vector product serves both.
    """

    def __init__(self, robot_frames: tuple[int, ...], human_frames: tuple[int, ...],
                 params: CuffParams | None = None):
        self.robot_frames, self.human_frames = robot_frames, human_frames
        self.params = params or CuffParams()
        self._rows = [slice(3 * i, 3 * i + 3) for i in range(len(robot_frames))]
        self._Jr: np.ndarray | None = None
        self._Jh: np.ndarray | None = None
        self._pr = np.zeros(3 * len(robot_frames))
        self._ph = np.zeros(3 * len(robot_frames))
        self._rotations = [np.eye(3) for _ in robot_frames]
        self._F = np.zeros(3 * len(robot_frames))

    @property
    def force_world(self) -> np.ndarray:
        """The last evaluated force of the human on each cuff [N], `world`, rows CUFF_NAMES (a view)."""
        return self._F.reshape(-1, 3)

    def point_pairs(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """World positions [m] (r, h) of each strap's robot and human ends at the last evaluation."""
        return [(self._pr[rows].copy(), self._ph[rows].copy()) for rows in self._rows]

    def evaluate(self, robot_model: pin.Model, robot_data: pin.Data, v_robot: np.ndarray,
                 human_model: pin.Model, human_data: pin.Data, v_human: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """(τ_robot [N·m | N] (9), τ_human [N·m] (4)) of the straps; forces kept in ``force_world``."""
        if self._Jr is None:
            self._Jr = np.zeros((len(self._pr), robot_model.nv))
            self._Jh = np.zeros((len(self._ph), human_model.nv))
        for i, (fr, fh, rows) in enumerate(zip(self.robot_frames, self.human_frames, self._rows)):
            self._Jr[rows] = pin.getFrameJacobian(robot_model, robot_data, fr, _LWA)[:3]
            M = pin.updateFramePlacement(robot_model, robot_data, fr)
            self._pr[rows] = M.translation
            self._rotations[i] = M.rotation
            self._Jh[rows] = pin.getFrameJacobian(human_model, human_data, fh, _LWA)[:3]
            self._ph[rows] = pin.updateFramePlacement(human_model, human_data, fh).translation
        k, c = self.params.stiffness, self.params.damping
        self._F = F = k * (self._ph - self._pr) + c * (self._Jh @ v_human - self._Jr @ v_robot)
        return self._Jr.T @ F, -(self._Jh.T @ F)

    def local_forces(self) -> np.ndarray:
        """The last evaluated forces on the robot in the cuff (sensor) frames [N], rows CUFF_NAMES."""
        return np.array([self._F[rows] @ R for rows, R in zip(self._rows, self._rotations)])
