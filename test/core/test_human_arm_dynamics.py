"""The patient's arm as a 4-DOF rigid-body chain (core/human_arm_dynamics.py)."""
import math

import numpy as np
import pytest

from rehab_robot.core import human_arm
from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.human_arm_dynamics import (FOREARM_COM, UPPER_ARM_COM, HumanArmDynamics,
                                                 HumanJointPassive, hanging_pose, pose_to_angles)
from rehab_robot.core.patient_profile import PatientProfile

PROFILE = PatientProfile(upper_arm_length=0.31, forearm_length=0.25, upper_arm_mass=2.1, forearm_mass=1.4)


def _random_poses(n, seed=3):
    rng = np.random.default_rng(seed)
    return rng.uniform([-0.5, -0.3, -1.0, 0.2], [2.5, 1.3, 1.0, 2.3], size=(n, 4))


def test_joint_points_match_human_arm_with_the_profile_segment_lengths():
    arm = HumanArmDynamics(PROFILE)
    ref = human_arm.HumanArm.from_patient(PROFILE)
    for q in _random_poses(20):
        S, E, W = arm.joint_points(q)
        assert np.linalg.norm(E - S) == pytest.approx(PROFILE.upper_arm_length, abs=1e-12)
        assert np.linalg.norm(W - E) == pytest.approx(PROFILE.forearm_length, abs=1e-12)
        pose = human_arm.ArmPose(shoulder=tuple(S), elbow=tuple(E), wrist=tuple(W))
        again = human_arm.forward(ref, human_arm.angles_of(pose))   # human_arm's own convention
        np.testing.assert_allclose(again.elbow, E, atol=1e-9)
        np.testing.assert_allclose(again.wrist, W, atol=1e-9)
    np.testing.assert_allclose(arm.joint_points(np.zeros(4))[0], PROFILE.shoulder_position)


def test_joint_directions_follow_the_documented_convention():
    arm = HumanArmDynamics(PROFILE)
    S, E, W = arm.joint_points(np.array([math.pi / 2, 0.0, 0.0, 0.0]))
    np.testing.assert_allclose((E - S) / np.linalg.norm(E - S), [0, 1, 0], atol=1e-12)   # flexion: forward
    S, E, W = arm.joint_points(np.array([0.0, math.pi / 2, 0.0, 0.0]))
    np.testing.assert_allclose((E - S) / np.linalg.norm(E - S), [1, 0, 0], atol=1e-12)   # abduction: right
    S, E, W = arm.joint_points(np.array([0.0, 0.0, 0.0, math.pi / 2]))
    np.testing.assert_allclose((W - E) / np.linalg.norm(W - E), [0, 1, 0], atol=1e-12)   # elbow: forearm forward
    S, E, W = arm.joint_points(np.array([0.0, 0.0, 0.5, math.pi / 2]))
    assert (W - E)[0] < 0.0                                                               # internal: toward the body


def test_pose_to_angles_inverts_the_forward_kinematics():
    arm = HumanArmDynamics(PROFILE)
    for q in _random_poses(20, seed=4):
        np.testing.assert_allclose(pose_to_angles(*arm.joint_points(q)), q, atol=1e-9)


def test_pose_to_angles_refuses_coincident_points():
    with pytest.raises(InvalidInput):
        pose_to_angles([0, 0, 1], [0, 0, 1], [0, 0.2, 1])


def test_gravity_torque_of_the_horizontal_arm_is_mass_times_lever():
    arm = HumanArmDynamics(PROFILE)
    lu, lf, mu, mf, g = 0.31, 0.25, 2.1, 1.4, 9.81
    tau = arm.gravity_torque(np.array([math.pi / 2, 0.0, 0.0, 0.0]))   # straight arm pointing forward
    expected_shoulder = g * (mu * UPPER_ARM_COM * lu + mf * (lu + FOREARM_COM * lf))
    assert tau[0] == pytest.approx(expected_shoulder, rel=1e-9)
    assert tau[3] == pytest.approx(g * mf * FOREARM_COM * lf, rel=1e-9)   # the forearm is horizontal too
    tau = arm.gravity_torque(np.array([0.0, 0.0, 0.0, math.pi / 2]))   # hanging upper arm, forearm forward
    assert tau[3] == pytest.approx(g * mf * FOREARM_COM * lf, rel=1e-9)


def test_relaxed_arm_falls_to_hang_below_the_shoulder():
    arm = HumanArmDynamics(PROFILE)
    q, v = np.array([1.2, 0.3, 0.2, 1.0]), np.zeros(4)
    for _ in range(6000):   # 6 s at 1 kHz, semi-implicit Euler like the plant
        a = arm.acceleration(q, v, arm.passive_torque(q, v))
        v += 1e-3 * a
        q += 1e-3 * v
    S, E, W = arm.joint_points(q)
    assert E[2] < S[2] - 0.95 * PROFILE.upper_arm_length     # upper arm nearly vertical, down
    assert W[2] < E[2]
    assert np.abs(v).max() < 0.05
    assert np.abs(q - hanging_pose()).max() < 0.3            # near the neutral pose (gravity vs springs)


def test_passive_stops_push_back_beyond_the_range_of_motion():
    arm = HumanArmDynamics(PROFILE)
    inside = np.array([0.5, 0.2, 0.0, 1.0])
    beyond = inside.copy()
    beyond[3] = 2.6                                           # elbow past 2.5 rad
    delta = arm.passive_torque(beyond, np.zeros(4)) - arm.passive_torque(inside, np.zeros(4))
    assert delta[3] < -0.05 * 60.0                            # stop stiffness 60 N·m/rad × 0.1 rad, pushing back
    np.testing.assert_array_equal(delta[:3], 0.0)


def test_passive_joint_values_out_of_range_are_refused():
    with pytest.raises(ConfigurationError, match='neutral'):
        HumanJointPassive(neutral=3.0, stiffness=1.0, damping=0.1, lower=0.0, upper=2.0)
    with pytest.raises(ConfigurationError, match='damping'):
        HumanJointPassive(neutral=1.0, stiffness=1.0, damping=float('nan'), lower=0.0, upper=2.0)
