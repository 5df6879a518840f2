"""The exoskeleton's rigid-body model: a thin layer over Pinocchio built from the URDF text.

Everything here takes and returns joint-space arrays in the order ``joint1 … joint9``
(dh.JOINT_NAMES), whatever order Pinocchio keeps internally. Frame quantities are in ``world``;
Jacobians are LOCAL_WORLD_ALIGNED (the frame's origin velocity, world axes), rows
``(vx, vy, vz, wx, wy, wz)``.

One ExoModel holds one Pinocchio ``Data`` workspace: it is not safe to share between threads.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from .dh import JOINT_NAMES, ExoGeometry
from .errors import InvalidInput


class UnknownFrame(InvalidInput):
    """A frame name the model does not have."""


class ExoModel:
    """Kinematics and dynamics of the exoskeleton from its URDF (``pinocchio.buildModelFromXML``)."""

    def __init__(self, urdf_xml: str, joint_names: tuple[str, ...] = JOINT_NAMES):
        self.model = pin.buildModelFromXML(urdf_xml)
        self.data = self.model.createData()
        self.joint_names = tuple(joint_names)
        missing = [n for n in self.joint_names if not self.model.existJointName(n)]
        if missing or self.model.nq != len(self.joint_names) or self.model.nv != len(self.joint_names):
            raise InvalidInput('URDF joints', list(self.model.names)[1:],
                               f'must be exactly the 1-DOF joints {self.joint_names}')
        ids = [self.model.getJointId(n) for n in self.joint_names]
        #: Pinocchio's q / v index of each of our joints, in our order.
        self._iq = np.array([self.model.joints[i].idx_q for i in ids])
        self._iv = np.array([self.model.joints[i].idx_v for i in ids])

    @classmethod
    def from_geometry(cls, geometry: ExoGeometry) -> 'ExoModel':
        """The model of the URDF that core.exo9_urdf generates for ``geometry``."""
        from .exo9_urdf import exo9_urdf
        return cls(exo9_urdf(geometry))

    @property
    def n(self) -> int:
        """Number of joints (9)."""
        return len(self.joint_names)

    def joint_index(self, name: str) -> int:
        """Index of joint ``name`` in our arrays (joint1 → 0)."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise InvalidInput('joint name', name, f'unknown (known: {", ".join(self.joint_names)})') from None

    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) position limits [m | rad] from the URDF, our order."""
        return (self.model.lowerPositionLimit[self._iq].copy(),
                self.model.upperPositionLimit[self._iq].copy())

    def has_frame(self, name: str) -> bool:
        return self.model.existFrame(name)

    def frame_id(self, name: str) -> int:
        """Pinocchio frame index of the URDF link ``name``."""
        if not self.model.existFrame(name):
            raise UnknownFrame('frame', name, 'is not a link of this URDF')
        return self.model.getFrameId(name)

    # -- conversions -------------------------------------------------------------------------------
    def _vector(self, what: str, values) -> np.ndarray:
        values = np.asarray(values, dtype=float)
        if values.shape != (self.n,):
            raise InvalidInput(what, values.shape, f'must have {self.n} values (joint1 … joint{self.n})')
        if not np.all(np.isfinite(values)):
            raise InvalidInput(what, values.tolist(), 'must be finite (no NaN or infinity)')
        out = np.empty(self.n)
        out[self._iv if what != 'q' else self._iq] = values
        return out

    def _to_ours(self, pin_vector: np.ndarray) -> np.ndarray:
        return np.asarray(pin_vector)[self._iv].copy()

    # -- kinematics --------------------------------------------------------------------------------
    def frame_pose(self, q, frame: str) -> np.ndarray:
        """4×4 world pose of ``frame`` at joint values ``q`` [m | rad]."""
        fid = self.frame_id(frame)
        pin.framesForwardKinematics(self.model, self.data, self._vector('q', q))
        return self.data.oMf[fid].homogeneous.copy()

    def frame_poses(self, q, frames) -> dict[str, np.ndarray]:
        """4×4 world poses of several frames at one configuration (one FK pass)."""
        ids = {name: self.frame_id(name) for name in frames}
        pin.framesForwardKinematics(self.model, self.data, self._vector('q', q))
        return {name: self.data.oMf[fid].homogeneous.copy() for name, fid in ids.items()}

    def frame_position(self, q, frame: str) -> np.ndarray:
        """World position [m] of ``frame``'s origin at ``q``."""
        return self.frame_pose(q, frame)[:3, 3]

    def frame_jacobian(self, q, frame: str) -> np.ndarray:
        """6×n Jacobian of ``frame`` (LOCAL_WORLD_ALIGNED): rows 0-2 the origin's linear velocity
        [m/s], rows 3-5 the angular velocity [rad/s] per unit joint velocity, columns joint1 …"""
        fid = self.frame_id(frame)
        J = pin.computeFrameJacobian(self.model, self.data, self._vector('q', q), fid,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return J[:, self._iv].copy()

    def frame_kinematics(self, q, frames) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """(4×4 world pose, 6×n LOCAL_WORLD_ALIGNED Jacobian) of several frames from one kinematics pass.

        Same values as :meth:`frame_pose` and :meth:`frame_jacobian`, at a fraction of the cost when a
        caller needs both for several frames (the force driver at 500 Hz).
        """
        ids = {name: self.frame_id(name) for name in frames}
        pin.computeJointJacobians(self.model, self.data, self._vector('q', q))
        pin.updateFramePlacements(self.model, self.data)
        out = {}
        for name, fid in ids.items():
            J = pin.getFrameJacobian(self.model, self.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            out[name] = (self.data.oMf[fid].homogeneous.copy(), J[:, self._iv].copy())
        return out

    # -- dynamics ----------------------------------------------------------------------------------
    def gravity_torque(self, q) -> np.ndarray:
        """Joint torques [N·m | N] that hold the robot still against gravity at ``q``."""
        return self._to_ours(pin.computeGeneralizedGravity(self.model, self.data, self._vector('q', q)))

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia matrix M(q) (n×n, symmetric positive definite)."""
        M = pin.crba(self.model, self.data, self._vector('q', q))
        M = np.triu(M) + np.triu(M, 1).T   # crba fills the upper triangle only
        return M[np.ix_(self._iv, self._iv)].copy()

    def inverse_dynamics(self, q, v, a) -> np.ndarray:
        """Joint torques τ = M(q)a + C(q, v)v + g(q) (RNEA) [N·m | N]."""
        return self._to_ours(pin.rnea(self.model, self.data, self._vector('q', q),
                                      self._vector('v', v), self._vector('a', a)))

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Joint accelerations [rad/s² | m/s²] under torques ``tau`` (ABA), no friction or contact."""
        return self._to_ours(pin.aba(self.model, self.data, self._vector('q', q),
                                     self._vector('v', v), self._vector('tau', tau)))
