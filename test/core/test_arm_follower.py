"""Active mode's redundancy resolution (core/arm_follower.py): the IK of the arm pose a target describes."""
import math

import numpy as np
import pytest

from rehab_robot.config import geometry_for_patient
from rehab_robot.core import human_arm
from rehab_robot.core.arm_follower import ArmFollower, IncrementalFollower
from rehab_robot.core.circle_task import CircleTask, arm_poses
from rehab_robot.core.dh import dh_frames
from rehab_robot.core.patient_profile import PatientProfile

PATIENT = PatientProfile()


@pytest.fixture(scope='module')
def follower():
    return ArmFollower.for_patient(geometry_for_patient(PATIENT), PATIENT)


@pytest.fixture(scope='module')
def circle(follower):
    """IK targets along the circle task (as the IK node makes them), every 50 ms of one lap."""
    arm = human_arm.HumanArm.from_patient(PATIENT)
    task = CircleTask()
    t = np.arange(0.0, task.period, 0.05)
    S, E, W = arm_poses(task, arm, t)
    q, previous = [], None
    for s, e, w in zip(S, E, W):
        previous = follower.solver.solve(s, e, w, previous)
        q.append(previous)
    return np.array(q), E, W


def _pivots(follower, q):
    f = dh_frames(follower.solver.geometry, q)
    return tuple(f[k][:3, 3] for k in ('4', '6', '7'))


def test_arm_pose_of_an_ik_solution_is_the_pose_it_was_solved_for(follower, circle):
    q, E, W = circle
    for qi, e, w in zip(q[::10], E[::10], W[::10]):
        s, elbow, wrist = follower.arm_pose(qi)
        np.testing.assert_allclose(s, PATIENT.shoulder_position, atol=0)
        np.testing.assert_allclose(elbow, e, atol=1e-12)
        np.testing.assert_allclose(wrist, w, atol=1e-12)


def test_resolving_a_consistent_target_returns_it(follower, circle):
    q = circle[0]
    for qi in q[::7]:
        np.testing.assert_allclose(follower.resolve(qi, qi), qi, atol=1e-12)


def test_moving_the_gated_joints_moves_the_carriage_where_the_ik_puts_the_new_pose(follower, circle):
    q = circle[0][0]
    moved = q.copy()
    moved[3] += 0.05      # heading (horizontal abduction/adduction)
    moved[4] -= 0.05      # elevation
    moved[6] -= 0.05      # elbow
    resolved = follower.resolve(moved, q)
    # the gated joints' arm directions are kept: elevation and elbow exactly, heading as the sum
    assert resolved[4] == pytest.approx(moved[4], abs=1e-12)
    assert resolved[6] == pytest.approx(moved[6], abs=1e-12)
    assert resolved[1:4].sum() == pytest.approx(moved[1:4].sum(), abs=1e-12)
    # … and the carriage moved: the robot shoulder pivot is where eqs. 1-3 want it for the new pose
    assert np.abs(resolved[:3] - q[:3]).max() > 1e-3
    s, e, w = follower.arm_pose(moved)
    o4, o6, _ = _pivots(follower, resolved)
    u = (e - s) / np.linalg.norm(e - s)
    f = (w - e) / np.linalg.norm(w - e)
    n = np.cross(f, -u)
    n /= np.linalg.norm(n)
    g = follower.solver.geometry
    np.testing.assert_allclose(o6, e + g.l_hr * n, atol=1e-9)
    np.testing.assert_allclose(o4, o6 - g.d6 * u, atol=1e-9)


def test_incremental_following_never_pulls_a_misaligned_robot_into_alignment(follower, circle):
    q = circle[0][0].copy()
    q[0] += 0.02           # the carriage 2 cm off where the IK would put it for this arm
    q[1] -= 0.05
    inc = IncrementalFollower(follower)
    np.testing.assert_array_equal(inc.step(q, q), q)      # nothing asked: nothing moves
    moved = q.copy()
    moved[4] -= 0.02
    out = inc.step(moved, q)
    assert out[4] == pytest.approx(moved[4], abs=1e-12)
    # the offset stays: the carriage moved by the IK's increment, not to the IK's answer
    ik_base = follower.resolve(q)
    ik_moved = follower.resolve(moved, ik_base)
    np.testing.assert_allclose(out, q + ik_moved - ik_base, atol=1e-12)


def test_a_pose_the_ik_refuses_is_not_followed(follower, circle):
    q = circle[0][0]
    inc = IncrementalFollower(follower)
    inc.step(q, q)
    straight = q.copy()
    straight[6] = -0.01    # elbow almost straight: no elbow axis (ElbowExtended)
    np.testing.assert_array_equal(inc.step(straight, q), q)


def test_shoulder_must_be_finite(follower):
    with pytest.raises(ValueError, match='shoulder'):
        ArmFollower(solver=follower.solver, shoulder=(0.0, math.nan, 1.0))
