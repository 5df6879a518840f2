"""Tests of the passive-mode setpoint between IK targets (rehab_robot/core/target_trajectory.py)."""
import math

import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.target_trajectory import TargetTrajectory, TrajectoryConfig

T = 0.01


def quadratic(t):
    """A per-joint quadratic q(t) = a + b·t + c·t² with different coefficients per joint."""
    k = np.arange(1, 10)
    return 0.1 * k + 0.3 * k * t - 0.7 * k * t * t


def test_three_samples_of_a_quadratic_give_it_back_with_its_derivatives_between_them():
    traj = TargetTrajectory()
    for t in (0.0, T, 2 * T):
        traj.add(t, quadratic(t))
    k = np.arange(1, 10)
    for t in (2 * T, 2 * T + 0.002, 2 * T + 0.008):
        sp = traj.at(t)
        np.testing.assert_allclose(sp.position, quadratic(t), atol=1e-12)
        np.testing.assert_allclose(sp.velocity, 0.3 * k - 1.4 * k * t, atol=1e-10)
        np.testing.assert_allclose(sp.acceleration, -1.4 * k, atol=1e-8)


def test_uneven_spacing_is_handled_exactly():
    traj = TargetTrajectory()
    for t in (0.0, 0.004, 0.013):
        traj.add(t, quadratic(t))
    np.testing.assert_allclose(traj.at(0.02).position, quadratic(0.02), atol=1e-12)


def test_one_target_is_a_hold_and_two_give_a_constant_velocity():
    traj = TargetTrajectory()
    traj.add(0.0, np.zeros(9))
    sp = traj.at(0.005)
    assert not sp.velocity.any() and not sp.acceleration.any()
    np.testing.assert_array_equal(sp.position, np.zeros(9))
    traj.add(T, np.full(9, 0.01))
    sp = traj.at(T + 0.005)
    np.testing.assert_allclose(sp.velocity, 1.0)
    assert not sp.acceleration.any()
    np.testing.assert_allclose(sp.position, 0.015)


def test_extrapolation_stops_at_the_cap_with_no_motion_left():
    traj = TargetTrajectory(TrajectoryConfig(max_extrapolation=0.02))
    for t in (0.0, T, 2 * T):
        traj.add(t, np.full(9, t))            # 1 rad/s
    late = traj.at(2 * T + 0.5)
    np.testing.assert_allclose(late.position, 2 * T + 0.02)
    assert not late.velocity.any() and not late.acceleration.any()


def test_a_long_gap_starts_a_new_trajectory():
    traj = TargetTrajectory(TrajectoryConfig(max_gap=0.035))
    for t in (0.0, T, 2 * T):
        traj.add(t, np.full(9, t))
    traj.add(1.0, np.full(9, 5.0))            # after a pause: no velocity from the old samples
    sp = traj.at(1.005)
    assert not sp.velocity.any()
    np.testing.assert_allclose(sp.position, 5.0)


def test_the_same_stamp_again_is_ignored_and_an_older_one_refused():
    traj = TargetTrajectory()
    traj.add(0.0, np.zeros(9))
    traj.add(T, np.ones(9))
    traj.add(T, np.full(9, 7.0))              # the node hands the newest target every period
    np.testing.assert_allclose(traj.at(T).position, 1.0)
    with pytest.raises(InvalidInput, match='older'):
        traj.add(0.5 * T, np.ones(9))


@pytest.mark.parametrize('stamp, q', [(math.nan, np.zeros(9)), (0.0, np.full(9, math.nan)), (0.0, np.zeros(8))])
def test_bad_targets_are_refused_and_change_nothing(stamp, q):
    traj = TargetTrajectory()
    with pytest.raises(InvalidInput):
        traj.add(stamp, q)
    assert traj.newest_stamp is None
    with pytest.raises(InvalidInput, match='no target'):
        traj.at(0.0)


def test_config_rejects_nan():
    with pytest.raises(Exception, match='max_gap'):
        TrajectoryConfig(max_gap=math.nan)
