"""The straps between arm and exoskeleton (core/cuffs.py)."""
import numpy as np
import pinocchio as pin
import pytest

from rehab_robot.core import circle_task, human_arm
from rehab_robot.core.cuffs import (CUFF_NAMES, CuffCoupling, CuffParams, add_strap_frames, attach,
                                    paired_human_point)
from rehab_robot.core.dh import ExoGeometry
from rehab_robot.core.errors import ConfigurationError
from rehab_robot.core.exo_dynamics import ExoDynamics
from rehab_robot.core.exo9_urdf import exo9_urdf
from rehab_robot.core.human_arm_dynamics import HumanArmDynamics, pose_to_angles
from rehab_robot.core.ik import IkSolver
from rehab_robot.core.patient_profile import PatientProfile

GEOMETRY = ExoGeometry()
PROFILE = PatientProfile()


def _circle_poses(times):
    S, E, W = circle_task.arm_poses(circle_task.CircleTask(), human_arm.HumanArm.from_patient(PROFILE), times)
    return list(zip(S, E, W))


class Rig:
    """Robot and arm strapped together at the circle's first pose (as the plant does)."""

    def __init__(self, params=None):
        self.robot = ExoDynamics.from_urdf(exo9_urdf(GEOMETRY))
        self.human = HumanArmDynamics(PROFILE)
        self.ik = IkSolver.for_patient(GEOMETRY, PROFILE)
        S, E, W = _circle_poses([0.0])[0]
        self.qr, self.qh = self.parallel(S, E, W)
        pin.forwardKinematics(self.robot.model, self.robot.data, self.qr)
        pin.forwardKinematics(self.human.model, self.human.data, self.qh)
        self.attachments = attach(self.robot.model, self.robot.data, self.human.model, self.human.data, GEOMETRY.l_hr)
        self.cuffs = CuffCoupling(*add_strap_frames(self.robot.model, self.human.model, self.attachments), params)
        self.robot.refresh_data()
        self.human.refresh_data()

    def parallel(self, S, E, W):
        return np.array(self.ik.solve(tuple(S), tuple(E), tuple(W))), pose_to_angles(S, E, W)

    def evaluate(self, qr, qh, vr=None, vh=None):
        rm, rd, hm, hd = self.robot.model, self.robot.data, self.human.model, self.human.data
        pin.computeJointJacobians(rm, rd, qr)
        pin.computeJointJacobians(hm, hd, qh)
        vr = np.zeros(9) if vr is None else vr
        vh = np.zeros(4) if vh is None else vh
        return self.cuffs.evaluate(rm, rd, vr, hm, hd, vh)

    def energy(self, qr, qh):
        self.evaluate(qr, qh)
        k = self.cuffs.params.stiffness
        return sum(0.5 * k * np.sum((h - r) ** 2) for r, h in self.cuffs.point_pairs())


def test_paired_point_of_the_robot_elbow_pivot_is_the_human_elbow():
    robot = ExoDynamics.from_urdf(exo9_urdf(GEOMETRY))
    ik = IkSolver.for_patient(GEOMETRY, PROFILE)
    for S, E, W in _circle_poses([0.0, 3.0, 5.0, 7.0]):
        pin.forwardKinematics(robot.model, robot.data, np.array(ik.solve(tuple(S), tuple(E), tuple(W))))
        np.testing.assert_allclose(paired_human_point(robot.model, robot.data, 'elbow_pivot', GEOMETRY.l_hr),
                                   E, atol=1e-9)


def test_straps_are_relaxed_where_they_were_fixed():
    rig = Rig()
    tau_r, tau_h = rig.evaluate(rig.qr, rig.qh)
    np.testing.assert_allclose(rig.cuffs.force_world, 0.0, atol=1e-9)
    np.testing.assert_allclose(tau_r, 0.0, atol=1e-9)
    np.testing.assert_allclose(tau_h, 0.0, atol=1e-9)


def test_straps_stay_relaxed_at_every_parallel_configuration():
    rig = Rig()
    for S, E, W in _circle_poses([2.5, 4.0, 6.0, 8.0]):   # the robot at the IK of other poses of the circle
        qr, qh = rig.parallel(S, E, W)
        rig.evaluate(qr, qh)
        np.testing.assert_allclose(rig.cuffs.force_world, 0.0, atol=1e-8)


def test_a_displaced_arm_loads_the_straps():
    rig = Rig()
    qh = rig.qh.copy()
    qh[3] += 0.1                                   # the patient bends the elbow 0.1 rad inside the cuff
    rig.evaluate(rig.qr, qh)
    forearm = rig.cuffs.force_world[CUFF_NAMES.index('forearm')]
    assert np.linalg.norm(forearm) > 10.0          # ~1.3 cm stretch at 2 kN/m
    np.testing.assert_allclose(rig.cuffs.force_world[CUFF_NAMES.index('upper_arm')], 0.0, atol=1e-9)


def test_strap_torques_are_the_jacobian_transposes_of_equal_and_opposite_forces():
    """τ = −∂U/∂q for both bodies, U = ½k·|h − r|² the straps' energy: the same force F acts on the
    robot and −F on the human, each mapped through its own point Jacobian."""
    rig = Rig()
    rng = np.random.default_rng(5)
    qr = rig.qr + rng.normal(0.0, 0.02, 9)
    qh = rig.qh + rng.normal(0.0, 0.02, 4)
    tau_r, tau_h = rig.evaluate(qr, qh)
    assert np.linalg.norm(rig.cuffs.force_world) > 1.0
    eps = 1e-6
    for q, tau, which in ((qr, tau_r, 'robot'), (qh, tau_h, 'human')):
        for j in range(len(q)):
            dq = np.zeros(len(q))
            dq[j] = eps
            args = lambda d: (qr + d, qh) if which == 'robot' else (qr, qh + d)   # noqa: E731
            grad = (rig.energy(*args(dq)) - rig.energy(*args(-dq))) / (2 * eps)
            assert tau[j] == pytest.approx(-grad, abs=1e-5 * max(1.0, abs(grad)))


def test_strap_damping_only_dissipates():
    rig = Rig(CuffParams(stiffness=2000.0, damping=40.0))
    rng = np.random.default_rng(6)
    for _ in range(20):
        vr, vh = rng.normal(0.0, 0.5, 9), rng.normal(0.0, 0.5, 4)
        tau_r, tau_h = rig.evaluate(rig.qr, rig.qh, vr, vh)   # relaxed: the force is the damper's alone
        assert tau_r @ vr + tau_h @ vh <= 1e-12


@pytest.mark.parametrize('field, value', [('stiffness', 0.0), ('stiffness', float('nan')), ('damping', -1.0)])
def test_strap_parameters_out_of_range_are_refused(field, value):
    with pytest.raises(ConfigurationError):
        CuffParams(**{field: value})
