"""Tests of rehab_robot.core.reach_task: minimum-jerk trials out and back between two wrist points."""
import math

import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.reach_task import ReachTask, lap_of, wrist_target

SHOULDER = (-0.3, 0.3, 1.1)


def test_reach_goes_out_and_back_in_a_straight_line_at_rest_at_both_ends():
    task = ReachTask(period=2.0, laps=2)
    t = np.arange(401) * 0.01
    W, V = wrist_target(task, SHOULDER, t)
    a, b = np.add(SHOULDER, task.start_offset), np.add(SHOULDER, task.end_offset)
    for k, point in ((0, a), (100, b), (200, a), (300, b), (400, a)):
        np.testing.assert_allclose(W[k], point, atol=1e-12)
        np.testing.assert_allclose(V[k], 0.0, atol=1e-12)
    assert np.abs(np.cross(W - a, (b - a) / np.linalg.norm(b - a))).max() <= 1e-12


def test_each_leg_follows_the_minimum_jerk_profile_and_its_velocity_is_the_derivative():
    task = ReachTask(period=2.0, laps=1)
    a, b = np.add(SHOULDER, task.start_offset), np.add(SHOULDER, task.end_offset)
    s = np.linspace(0.0, 1.0, 51)
    W, _ = wrist_target(task, SHOULDER, s * 1.0)
    sigma = 10 * s**3 - 15 * s**4 + 6 * s**5          # eq. 3.21
    np.testing.assert_allclose(W, a + np.outer(sigma, b - a), atol=1e-12)
    t, dt = np.linspace(0.05, 1.95, 39), 1e-6
    (p0, v), (p1, _) = wrist_target(task, SHOULDER, t), wrist_target(task, SHOULDER, t + dt)
    np.testing.assert_allclose((p1 - p0) / dt, v, atol=1e-5)


def test_laps_are_numbered_from_one_and_the_last_includes_the_end():
    task = ReachTask(period=2.0, laps=3)
    assert [lap_of(task, t) for t in (0.0, 1.99, 2.0, 5.9, 6.0)] == [1, 1, 2, 3, 3]
    assert task.duration == 6.0


def test_times_outside_the_task_raise():
    with pytest.raises(InvalidInput, match='t'):
        wrist_target(ReachTask(), SHOULDER, [ReachTask().duration + 0.01])


@pytest.mark.parametrize('kwargs', [dict(period=0.1), dict(laps=0), dict(laps=1.5),
                                    dict(end_offset=(0.0, 0.30, -0.15)), dict(start_offset=(0.0, math.nan, 0.0))])
def test_invalid_reach_tasks_raise(kwargs):
    with pytest.raises(InvalidInput):
        ReachTask(**kwargs)
