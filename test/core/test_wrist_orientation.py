"""Tests of rehab_robot.core.wrist_orientation: the hand rotation ↔ (wrist flexion, pronation)."""
import math

import numpy as np
import pytest

from rehab_robot import config
from rehab_robot.core.circle_task import CircleTask, arm_poses
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.human_arm import HumanArm
from rehab_robot.core.ik import IkSolver
from rehab_robot.core.wrist_orientation import (NEUTRAL, WristAngles, WristDeviation, forearm_basis,
                                                matrix_quaternion, quaternion_matrix, wrist_angles,
                                                wrist_quaternion)

PATIENT = config.load_patient()
GEOMETRY = config.geometry_for_patient(PATIENT)
S, E, W = (a[0] for a in arm_poses(CircleTask(), HumanArm.from_patient(PATIENT), [3.0]))
TOL = math.radians(1.0)


def _axis_angle(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.append(axis * math.sin(angle / 2), math.cos(angle / 2))


def test_identity_orientation_is_the_neutral_wrist_exactly():
    assert wrist_angles(S, E, W, (0.0, 0.0, 0.0, 1.0), TOL) == NEUTRAL


def test_angles_survive_a_round_trip_through_the_quaternion():
    rng = np.random.default_rng(7)
    for a, c in rng.uniform(-1.4, 1.4, (50, 2)):
        got = wrist_angles(S, E, W, wrist_quaternion(S, E, W, WristAngles(wrist_flexion=a, pronation=c)), TOL)
        assert got.wrist_flexion == pytest.approx(a, abs=1e-12) and got.pronation == pytest.approx(c, abs=1e-12)


def test_flexion_is_about_the_elbow_normal_and_pronation_about_minus_the_forearm():
    L = forearm_basis(S, E, W)
    n, f = L[:, 2], -L[:, 0]
    flex = wrist_angles(S, E, W, _axis_angle(n, 0.3), TOL)
    pron = wrist_angles(S, E, W, _axis_angle(-f, 0.4), TOL)
    assert (flex.wrist_flexion, flex.pronation) == pytest.approx((0.3, 0.0), abs=1e-12)
    assert (pron.wrist_flexion, pron.pronation) == pytest.approx((0.0, 0.4), abs=1e-12)


def test_robot_hand_turns_by_exactly_the_commanded_rotation_under_fk():
    solver, model = IkSolver.for_patient(GEOMETRY, PATIENT), ExoModel.from_geometry(GEOMETRY)
    R0 = model.frame_pose(np.array(solver.solve(S, E, W)), 'dh9')[:3, :3]
    rng = np.random.default_rng(3)
    for a, c in rng.uniform(-1.0, 1.0, (10, 2)):
        quat = wrist_quaternion(S, E, W, WristAngles(wrist_flexion=a, pronation=c))
        angles = wrist_angles(S, E, W, quat, TOL)
        q = solver.solve(S, E, W, wrist_flexion=angles.wrist_flexion, pronation=angles.pronation)
        R = model.frame_pose(np.array(q), 'dh9')[:3, :3]
        np.testing.assert_allclose(R @ R0.T, quaternion_matrix(quat), atol=1e-12)


def test_deviation_beyond_the_tolerance_is_refused_with_its_size():
    deviation_axis = forearm_basis(S, E, W)[:, 1]
    with pytest.raises(WristDeviation) as err:
        wrist_angles(S, E, W, _axis_angle(deviation_axis, 0.2), TOL)
    assert err.value.deviation == pytest.approx(0.2, abs=1e-12) and err.value.tolerance == TOL
    small = wrist_angles(S, E, W, _axis_angle(deviation_axis, 0.5 * TOL), TOL)
    assert small.wrist_flexion == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize('quat', [(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 2.0), (math.nan, 0.0, 0.0, 1.0),
                                  (0.0, 0.0, 1.0)])
def test_malformed_quaternions_raise_invalid_input(quat):
    with pytest.raises(InvalidInput, match='quaternion'):
        wrist_angles(S, E, W, quat, TOL)


def test_straight_elbow_has_no_forearm_frame():
    with pytest.raises(InvalidInput, match='undefined'):
        forearm_basis((0, 0, 0), (0, 0, -0.3), (0, 0, -0.56))


def test_matrix_quaternion_inverts_quaternion_matrix_including_half_turns():
    rng = np.random.default_rng(11)
    quats = [_axis_angle(rng.normal(size=3), rng.uniform(0, math.pi)) for _ in range(30)]
    quats += [_axis_angle(axis, math.pi) for axis in np.eye(3)]   # trace −1: the other branch
    for q in quats:
        back = matrix_quaternion(quaternion_matrix(q))
        assert min(np.abs(back - q).max(), np.abs(back + q).max()) <= 1e-12
