"""Tests of rehab_robot.core.task_schedule: hold / run / hold phases, status text, tick determinism."""
import math

import numpy as np
import pytest

from rehab_robot import config
from rehab_robot.core.circle_task import CircleTask, ElbowStrategy, arm_poses
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.human_arm import HumanArm
from rehab_robot.core.ik import IkSolver
from rehab_robot.core.reach_task import ReachTask
from rehab_robot.core.task_schedule import TaskPhase, TaskStatus, TaskStream, parse_status

PATIENT = config.load_patient()
ARM = HumanArm.from_patient(PATIENT)
TICK = 10_000_000   # 10 ms
CIRCLE = CircleTask(period=2.0, laps=2, ramp_time=0.5)


def _run(stream, ticks):
    return [stream.sample(k) for k in ticks]


def test_start_pose_is_held_with_zero_velocity_while_waiting():
    stream = TaskStream(CIRCLE, ARM, hold=1.0, tick_ns=TICK)
    samples = _run(stream, range(0, 100))
    first = TaskStream(CIRCLE, ARM, hold=0.0, tick_ns=TICK).sample(0)
    for s in samples:
        assert s.status == TaskStatus(phase=TaskPhase.WAITING, lap=0, laps=2)
        np.testing.assert_array_equal(s.wrist, first.wrist)
        np.testing.assert_array_equal(s.elbow, first.elbow)
        np.testing.assert_array_equal(s.wrist_velocity, np.zeros(3))
    assert stream.sample(100).status.phase is TaskPhase.RUNNING


def test_running_poses_are_the_circle_tasks_poses_shifted_by_the_hold():
    hold = 0.7
    stream = TaskStream(CIRCLE, ARM, hold=hold, tick_ns=TICK, elbow=ElbowStrategy.MINIMUM_MOVEMENT)
    ticks = range(70, 70 + round(CIRCLE.duration * 100) + 1)
    samples = _run(stream, ticks)
    S, E, W = arm_poses(CIRCLE, ARM, [k * 0.01 - hold for k in ticks])
    np.testing.assert_allclose([s.wrist for s in samples], W, atol=1e-12)
    np.testing.assert_allclose([s.elbow for s in samples], E, atol=1e-9)
    np.testing.assert_allclose([s.shoulder for s in samples], S, atol=0.0)


def test_laps_are_counted_and_the_end_pose_is_held_when_done():
    stream = TaskStream(CIRCLE, ARM, hold=0.0, tick_ns=TICK)
    samples = _run(stream, range(0, round(CIRCLE.duration * 100) + 50))
    laps_seen = [s.status.lap for s in samples if s.status.phase is TaskPhase.RUNNING]
    assert laps_seen[0] == 1 and laps_seen[-1] == 2 and sorted(laps_seen) == laps_seen
    done = [s for s in samples if s.status.phase is TaskPhase.DONE]
    assert done and done[0].time == pytest.approx(CIRCLE.duration, abs=0.011)
    for s in done:
        np.testing.assert_allclose(s.wrist, samples[0].wrist, atol=1e-12)   # a whole number of laps: back at the top
        np.testing.assert_array_equal(s.wrist_velocity, np.zeros(3))


def test_skipped_ticks_give_the_same_samples_as_every_tick():
    every = TaskStream(CIRCLE, ARM, hold=0.2, tick_ns=TICK, elbow=ElbowStrategy.MINIMUM_MOVEMENT)
    skipping = TaskStream(CIRCLE, ARM, hold=0.2, tick_ns=TICK, elbow=ElbowStrategy.MINIMUM_MOVEMENT)
    all_samples = {s.tick: s for s in _run(every, range(0, 300))}
    rng = np.random.default_rng(5)
    ticks = np.unique(rng.integers(0, 300, 40)).tolist()
    for k in ticks:
        s = skipping.sample(k)
        np.testing.assert_array_equal(s.elbow, all_samples[k].elbow)
        np.testing.assert_array_equal(s.wrist, all_samples[k].wrist)


def test_asking_for_an_earlier_tick_raises_and_the_same_tick_repeats():
    stream = TaskStream(CIRCLE, ARM, hold=0.0, tick_ns=TICK)
    s = stream.sample(10)
    assert stream.sample(10) is s
    with pytest.raises(InvalidInput, match='tick'):
        stream.sample(9)


@pytest.mark.parametrize('task', [CircleTask(), ReachTask()], ids=['circle', 'reach'])
@pytest.mark.parametrize('elbow', list(ElbowStrategy))
def test_default_tasks_are_inside_the_robots_reach_for_the_default_patient(task, elbow):
    solver = IkSolver.for_patient(config.geometry_for_patient(PATIENT), PATIENT)
    stream = TaskStream(task, ARM, hold=0.0, tick_ns=TICK, elbow=elbow)
    previous = None
    for k in range(0, round(task.duration * 100) + 1, 2):
        s = stream.sample(k)
        previous = solver.solve(s.shoulder, s.elbow, s.wrist, previous)


@pytest.mark.parametrize('status', [TaskStatus(phase=TaskPhase.WAITING, lap=0, laps=0),
                                    TaskStatus(phase=TaskPhase.RUNNING, lap=3, laps=5),
                                    TaskStatus(phase=TaskPhase.DONE, lap=0, laps=0)])
def test_status_text_parses_back(status):
    assert parse_status(status.text()) == status


@pytest.mark.parametrize('text', ['', 'running', 'running lap 0/3', 'running lap 4/3', 'Done'])
def test_malformed_status_text_raises(text):
    with pytest.raises(InvalidInput, match='task status'):
        parse_status(text)


@pytest.mark.parametrize('kwargs', [dict(hold=-1.0), dict(hold=math.nan), dict(tick_ns=10), dict(swivel=math.inf)])
def test_invalid_stream_settings_raise(kwargs):
    with pytest.raises(InvalidInput):
        TaskStream(CIRCLE, ARM, **{'hold': 0.0, 'tick_ns': TICK, **kwargs})
