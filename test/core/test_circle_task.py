"""Tests of rehab_robot.core.circle_task: geometry, direction, smooth start/stop, the arm poses."""
import math

import numpy as np
import pytest

from rehab_robot.core.circle_task import CircleTask, ElbowStrategy, arm_poses, phase, wrist_target
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.human_arm import HumanArm, elbow_circle, swivel_of

SHOULDER = (-0.3, 0.3, 1.1)
ARM = HumanArm(upper_arm_length=0.30, forearm_length=0.26, shoulder=SHOULDER)


def test_circle_is_24_cm_in_a_frontal_plane_in_front_of_the_shoulder_at_its_height():
    task = CircleTask()
    p, _ = wrist_target(task, SHOULDER, task.times(200.0))
    centre = np.array(SHOULDER) + [0.0, 0.45, 0.0]
    np.testing.assert_allclose(p[:, 1], centre[1], atol=1e-15)                 # frontal (x-z) plane
    np.testing.assert_allclose(np.linalg.norm(p - centre, axis=1), 0.12, atol=1e-12)
    assert p[:, 2].max() == pytest.approx(1.22) and p[:, 2].min() == pytest.approx(0.98, abs=1e-6)
    np.testing.assert_allclose(p[0], centre + [0, 0, 0.12], atol=1e-15)        # starts at 12 o'clock


def test_direction_is_clockwise_as_the_patient_sees_it():
    task = CircleTask()
    t = np.linspace(0.5, task.duration - 0.5, 400)
    p, v = wrist_target(task, SHOULDER, t)
    r = p - task.centre_for(SHOULDER)
    # the patient looks along +y: clockwise for them is an angular velocity along +y
    assert np.all(np.cross(r, v)[:, 1] > 0.0)
    # on their view (screen x = world x to the right, screen y = world z up) the signed area is negative
    x, y = p[:, 0], p[:, 2]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) < 0.0
    # after a quarter lap from the top, the wrist is at the patient's right (3 o'clock)
    quarter = np.argmin(np.abs(phase(task, t)[0] - math.pi / 2))
    assert r[quarter, 0] == pytest.approx(0.12, abs=1e-3)


def test_counter_clockwise_is_the_mirror_image_with_a_consistent_velocity():
    cw, ccw = CircleTask(), CircleTask(clockwise=False)
    t = np.linspace(0.5, cw.duration - 0.5, 400)
    (p, v), (q, w) = wrist_target(cw, SHOULDER, t), wrist_target(ccw, SHOULDER, t)
    c = cw.centre_for(SHOULDER)
    np.testing.assert_allclose(q - c, (p - c) * [-1.0, 1.0, 1.0], atol=1e-15)
    assert np.all(np.cross(q - c, w)[:, 1] < 0.0)          # angular velocity along −y
    dt = 1e-6                                               # the velocity is the derivative of the path
    ahead, _ = wrist_target(ccw, SHOULDER, t + dt)
    np.testing.assert_allclose((ahead - q) / dt, w, atol=1e-6)


def test_start_and_stop_are_smooth_with_zero_velocity_and_no_step():
    task = CircleTask(laps=2, ramp_time=3.0)
    t = np.linspace(0.0, task.duration, 20001)
    phi, rate, acc = phase(task, t)
    assert rate[0] == 0.0 and rate[-1] == 0.0 and acc[0] == 0.0 and acc[-1] == 0.0
    assert phi[0] == 0.0 and phi[-1] == pytest.approx(2 * 2 * math.pi)
    dt = t[1] - t[0]
    # continuous: consecutive samples differ by no more than the largest slope allows (no step)
    assert np.abs(np.diff(rate)).max() <= np.abs(acc).max() * dt * 1.01
    np.testing.assert_allclose(np.gradient(phi, t)[1:-1], rate[1:-1], atol=1e-5)
    np.testing.assert_allclose(np.gradient(rate, t)[1:-1], acc[1:-1], atol=1e-3)
    assert np.allclose(rate[(t > 3.0) & (t < task.duration - 3.0)], 2 * math.pi / task.period)
    _, v = wrist_target(task, SHOULDER, [0.0, task.duration])
    np.testing.assert_allclose(v, 0.0, atol=1e-15)


def test_duration_and_sample_times():
    task = CircleTask(period=6.0, laps=3, ramp_time=2.0)
    assert task.duration == 20.0
    t = task.times(50.0)
    assert t[0] == 0.0 and t[-1] == 20.0 and len(t) == 1001


def test_arm_poses_reach_the_targets_with_the_arm_lengths():
    task = CircleTask()
    t = task.times(50.0)
    S, E, W = arm_poses(task, ARM, t)
    np.testing.assert_allclose(W, wrist_target(task, SHOULDER, t)[0], atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(E - S, axis=1), 0.30, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(W - E, axis=1), 0.26, atol=1e-12)


def test_minimum_movement_moves_the_elbow_less_than_a_fixed_swivel():
    t = CircleTask().times(100.0)
    path = {}
    for strategy in ElbowStrategy:
        _, E, W = arm_poses(CircleTask(elbow=strategy), ARM, t)
        path[strategy] = np.linalg.norm(np.diff(E, axis=0), axis=1).sum()
        if strategy is ElbowStrategy.FIXED_SWIVEL:
            assert all(abs(swivel_of(elbow_circle(ARM, w), e)) < 1e-9 for w, e in zip(W[::50], E[::50]))
    assert path[ElbowStrategy.MINIMUM_MOVEMENT] < path[ElbowStrategy.FIXED_SWIVEL]


def test_explicit_centre_overrides_depth():
    task = CircleTask(centre=(0.0, 0.8, 1.0), depth=0.3)
    np.testing.assert_allclose(task.centre_for(SHOULDER), [0.0, 0.8, 1.0])


@pytest.mark.parametrize('changes', [dict(diameter=0.0), dict(period=float('nan')), dict(laps=0.0),
                                     dict(ramp_time=9.0, laps=1.0, period=8.0), dict(centre=(0.0, 1.0)),
                                     dict(start_angle=float('inf'))])
def test_invalid_tasks_raise(changes):
    with pytest.raises(InvalidInput):
        CircleTask(**changes)


def test_times_outside_the_task_raise():
    task = CircleTask()
    with pytest.raises(InvalidInput):
        phase(task, [task.duration + 0.1])
    with pytest.raises(InvalidInput):
        task.times(0.0)
