"""ExoModel: FK matches the DH table, Jacobians and gravity match finite differences, ABA ∘ RNEA = id."""
import numpy as np
import pinocchio as pin
import pytest

from rehab_robot import config
from rehab_robot.core.dh import JOINT_NAMES, dh_frames, home_q
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.exo_model import ExoModel, UnknownFrame

GEOMETRY = config.load_geometry()
MODEL = ExoModel.from_geometry(GEOMETRY)


def _configs(n, seed=1):
    rng = np.random.default_rng(seed)
    lo, hi = MODEL.limits()
    return [rng.uniform(lo, hi) for _ in range(n)]


def test_joint_order_and_limits_follow_the_geometry():
    assert MODEL.joint_names == JOINT_NAMES
    assert MODEL.joint_index('joint7') == 6
    lo, hi = MODEL.limits()
    assert lo.tolist() == [GEOMETRY.limits[n].lower for n in JOINT_NAMES]
    assert hi.tolist() == [GEOMETRY.limits[n].upper for n in JOINT_NAMES]


def test_frame_positions_match_the_dh_frames():
    for q in _configs(20):
        F = dh_frames(GEOMETRY, q)
        poses = MODEL.frame_poses(q, ['shoulder_pivot', 'elbow_pivot', 'wrist_pivot'])
        np.testing.assert_allclose(MODEL.frame_position(q, 'elbow_pivot'), F['6'][:3, 3], atol=1e-12)
        for frame, row in (('shoulder_pivot', '4'), ('elbow_pivot', '6'), ('wrist_pivot', '7')):
            np.testing.assert_allclose(poses[frame], F[row], atol=1e-12)


@pytest.mark.parametrize('frame', ['upper_arm_cuff', 'forearm_cuff', 'handle'])
def test_frame_jacobian_matches_finite_differences(frame):
    h = 1e-6
    for q in _configs(5, seed=2):
        J = MODEL.frame_jacobian(q, frame)
        assert J.shape == (6, 9)
        R0 = MODEL.frame_pose(q, frame)[:3, :3]
        for k in range(9):
            dq = np.zeros(9)
            dq[k] = h
            plus, minus = MODEL.frame_pose(q + dq, frame), MODEL.frame_pose(q - dq, frame)
            np.testing.assert_allclose(J[:3, k], (plus[:3, 3] - minus[:3, 3]) / (2 * h), atol=1e-8)
            dR = (plus[:3, :3] - minus[:3, :3]) / (2 * h) @ R0.T   # skew(ω) in world axes
            np.testing.assert_allclose(J[3:, k], [dR[2, 1], dR[0, 2], dR[1, 0]], atol=1e-8)


def test_gravity_torque_is_the_gradient_of_potential_energy():
    h = 1e-6
    for q in _configs(5, seed=3):
        grad = np.zeros(9)
        for k in range(9):
            dq = np.zeros(9)
            dq[k] = h
            grad[k] = (pin.computePotentialEnergy(MODEL.model, MODEL.data, q + dq)
                       - pin.computePotentialEnergy(MODEL.model, MODEL.data, q - dq)) / (2 * h)
        np.testing.assert_allclose(MODEL.gravity_torque(q), grad, atol=1e-6)


def test_column_lift_carries_the_whole_moving_weight():
    total_mass = sum(MODEL.model.inertias[i].mass for i in range(1, MODEL.model.njoints))
    assert MODEL.gravity_torque(home_q())[0] == pytest.approx(total_mass * 9.81, rel=1e-12)


def test_mass_matrix_is_symmetric_positive_definite_and_matches_rnea():
    rng = np.random.default_rng(4)
    for q in _configs(5, seed=4):
        M = MODEL.mass_matrix(q)
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0
        a = rng.normal(size=9)
        zero = np.zeros(9)
        np.testing.assert_allclose(M @ a, MODEL.inverse_dynamics(q, zero, a) - MODEL.gravity_torque(q),
                                   atol=1e-10)


def test_forward_dynamics_inverts_inverse_dynamics():
    rng = np.random.default_rng(5)
    for q in _configs(5, seed=5):
        v, a = rng.normal(size=9), rng.normal(size=9)
        tau = MODEL.inverse_dynamics(q, v, a)
        np.testing.assert_allclose(MODEL.forward_dynamics(q, v, tau), a, atol=1e-9)


@pytest.mark.parametrize('q', [np.zeros(8), np.zeros((9, 1)), [np.nan] + [0.0] * 8, [np.inf] * 9])
def test_bad_joint_vectors_raise_invalid_input(q):
    with pytest.raises(InvalidInput):
        MODEL.frame_position(q, 'handle')
    with pytest.raises(InvalidInput):
        MODEL.gravity_torque(q)


def test_unknown_names_raise():
    with pytest.raises(UnknownFrame, match='no_such_frame'):
        MODEL.frame_jacobian(home_q(), 'no_such_frame')
    with pytest.raises(InvalidInput, match='joint10'):
        MODEL.joint_index('joint10')


def test_a_urdf_without_the_nine_joints_is_rejected():
    from rehab_robot.core.arm2_params import Arm2Params
    from rehab_robot.core.arm2_urdf import arm2_urdf
    with pytest.raises(InvalidInput, match='joint1'):
        ExoModel(arm2_urdf(Arm2Params()))


def test_frame_kinematics_equals_separate_pose_and_jacobian_calls():
    from rehab_robot.core.exo_model import ExoModel
    from rehab_robot.core.dh import ExoGeometry
    model = ExoModel.from_geometry(ExoGeometry())
    rng = np.random.default_rng(7)
    lo, hi = model.limits()
    for _ in range(20):
        q = rng.uniform(np.maximum(lo, -3), np.minimum(hi, 3))
        both = model.frame_kinematics(q, ['upper_arm_cuff', 'forearm_cuff'])
        for frame, (pose, J) in both.items():
            np.testing.assert_allclose(pose, model.frame_pose(q, frame), atol=1e-14)
            np.testing.assert_allclose(J, model.frame_jacobian(q, frame), atol=1e-14)
