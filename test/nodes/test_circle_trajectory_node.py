"""circle_trajectory as a real process: rate, stamps, the circle's geometry and direction, phases, exit codes.

Wall-clock run: a short task (1 s laps) is recorded until /task/status says 'done'. Lockstep run: the
test is the clock (/clock in 10 ms steps, each step waited for), so the whole reach task runs faster
than real time and every published value is compared with the core's value for that tick.
"""
from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rehab_robot import config, convert, graph
from rehab_robot.core.circle_task import CircleTask, ElbowStrategy
from rehab_robot.core.human_arm import HumanArm
from rehab_robot.core.reach_task import ReachTask
from rehab_robot.core.task_schedule import TaskStream
from rehab_robot.testing import DomainLock

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'circle_trajectory.yaml'
MODULE = 'rehab_robot.nodes.circle_trajectory'
PATIENT = config.load_patient()
ARM = HumanArm.from_patient(PATIENT)
TICK_NS = 10_000_000
SHORT = dict(period=1.0, laps=2, ramp_time=0.25, calibration_seconds=0.5)     # hold 1 s, then 2.25 s of task


def _start(ros_graph, **params):
    overrides = [arg for k, v in params.items() for arg in ('-p', f'{k}:={_text(v)}')]   # after the file: they win
    node = ros_graph.node
    got = {name: [] for name in ('pose', 'target', 'status')}
    for key, spec, depth in (('pose', graph.HUMAN_ARM_POSE, 1000), ('target', graph.TASK_TARGET, 1000),
                             ('status', graph.TASK_STATUS, 10)):
        node.create_subscription(spec.msg_class(), spec.name, got[key].append, spec.qos.to_rclpy(depth=depth))
    return ros_graph.start(MODULE, ros_args=['--params-file', str(CONFIG), *overrides]), got


def _text(v) -> str:
    return ('true' if v else 'false') if isinstance(v, bool) else str(v)


def _stamps(msgs) -> np.ndarray:
    return np.array([convert.stamp_to_ns(m.header.stamp) for m in msgs], dtype=np.int64)


def _wrists(poses) -> np.ndarray:
    return np.array([convert.arm_pose_from_msg(m).wrist for m in poses])


def test_wall_clock_run_publishes_the_clockwise_24_cm_circle_at_100_hz_until_done(ros_graph):
    import time
    received: list[float] = []
    ros_graph.node.create_subscription(graph.TASK_TARGET.msg_class(), graph.TASK_TARGET.name,
                                       lambda m: received.append(time.monotonic()), graph.TASK_TARGET.qos.to_rclpy())
    proc, got = _start(ros_graph, **SHORT)
    statuses = lambda: [m.data for m in got['status']]  # noqa: E731
    ros_graph.wait_for(lambda: 'done' in statuses() and len(got['target']) > 0
                       and _stamps(got['target'])[-1] >= _stamps(got['target'])[0] + 3_400 * 10**6, 30.0,
                       "/task/status 'done' and 0.1 s more")
    assert proc.stop(signal.SIGINT) == 0

    n = min(len(got['pose']), len(got['target']))
    poses, targets = got['pose'][:n], got['target'][:n]
    stamps = _stamps(targets)
    np.testing.assert_array_equal(_stamps(poses), stamps)               # pose and target of the same tick
    assert np.all(stamps % TICK_NS == 0)                                  # nominal times: multiples of 10 ms
    steps = np.diff(stamps)
    assert steps.min() >= TICK_NS and np.mean(steps == TICK_NS) >= 0.95   # every tick, in order
    rate = (len(received) - 1) / (received[-1] - received[0])
    assert 80.0 <= rate <= 120.0, f'{rate:.1f} Hz'

    W = np.array([convert.point_from_msg(m)[1] for m in targets])
    np.testing.assert_array_equal(_wrists(poses), W)                     # the pose's wrist is the target
    centre = np.asarray(PATIENT.shoulder_position) + [0.0, 0.45, 0.0]
    np.testing.assert_allclose(W[:, 1], centre[1], atol=1e-12)           # frontal plane at the depth
    np.testing.assert_allclose(np.linalg.norm(W - centre, axis=1), 0.12, atol=1e-12)   # 24 cm diameter
    r = W - centre
    turn = np.cross(r[:-1], r[1:])[:, 1]
    assert np.all(turn >= -1e-15) and turn.sum() > 0.0                   # clockwise for the patient (+y)

    top = centre + [0.0, 0.0, 0.12]
    moving = np.flatnonzero(np.any(W != top, axis=1))
    start = moving[0]                      # task time 0.01 s: the tick after the hold (exact timing: lockstep test)
    assert 0 < start <= 101 and np.all(W[:start] == top)                 # the start pose held while waiting
    step = np.linalg.norm(np.diff(W, axis=0), axis=1) / (steps / TICK_NS)     # per 10 ms (a tick may be late)
    cruise = np.pi * 0.24 / SHORT['period'] * 0.01
    assert np.all(step[start - 1:start + 2] < 0.01 * cruise)             # starts from rest: no speed step
    assert step.max() == pytest.approx(cruise, rel=0.01)
    assert statuses() == ['waiting', 'running lap 1/2', 'running lap 2/2', 'done']

    stream = TaskStream(CircleTask(period=1.0, laps=2, ramp_time=0.25), ARM, hold=1.0, tick_ns=TICK_NS,
                        elbow=ElbowStrategy.FIXED_SWIVEL)
    ticks = (stamps - stamps[start]) // TICK_NS + 101
    for k, msg in zip(ticks[start:], poses[start:]):                      # exactly the core's pose for the tick
        pose, expected = convert.arm_pose_from_msg(msg), stream.sample(int(k))
        np.testing.assert_allclose(pose.elbow, expected.elbow, atol=1e-15)
        np.testing.assert_array_equal(pose.wrist, expected.wrist)


def test_lockstep_reach_task_follows_the_clock_exactly_and_reports_done(ros_graph):
    proc, got = _start(ros_graph, use_sim_time=True, task='reach', period=1.0, laps=1, calibration_seconds=0.0)
    clock_pub = ros_graph.node.create_publisher(graph.CLOCK.msg_class(), graph.CLOCK.name, graph.CLOCK.qos.to_rclpy())
    ros_graph.wait_for(lambda: clock_pub.get_subscription_count() > 0, 15.0, 'the node subscribing to /clock')
    ros_graph.wait_for(lambda: bool(got['status']), 15.0, "the latched 'waiting'")
    assert not got['pose']                                                # no clock, no time, nothing published
    tick = [0]

    def step_until_published() -> bool:
        if got['pose']:
            return True
        tick[0] += 1
        clock_pub.publish(convert.clock_msg(tick[0] * TICK_NS / 1e9))
        return False
    ros_graph.wait_for(step_until_published, 15.0, 'the first pose')
    first = convert.stamp_to_ns(got['pose'][0].header.stamp) // TICK_NS
    ticks = int((0.5 + 1.0) * 100) + 10                                   # hold, one trial, then 'done'
    for k in range(first + 1, first + ticks):
        clock_pub.publish(convert.clock_msg(k * TICK_NS / 1e9))
        ros_graph.wait_for(lambda: convert.stamp_to_ns(got['pose'][-1].header.stamp) == k * TICK_NS, 5.0,
                           f'the pose of tick {k}')
    ros_graph.wait_for(lambda: got['status'][-1].data == 'done', 5.0, "'done'")
    assert proc.stop(signal.SIGTERM) == 0

    stamps = _stamps(got['pose'])
    np.testing.assert_array_equal(stamps, np.arange(first, first + ticks) * TICK_NS)   # one pose per clock step
    stream = TaskStream(ReachTask(period=1.0, laps=1), ARM, hold=0.5, tick_ns=TICK_NS)
    for k, msg in enumerate(got['pose']):
        pose, expected = convert.arm_pose_from_msg(msg), stream.sample(k)
        np.testing.assert_array_equal(pose.wrist, expected.wrist)
        np.testing.assert_allclose(pose.elbow, expected.elbow, atol=1e-15)
    W = _wrists(got['pose'])
    a, b = np.add(PATIENT.shoulder_position, (0.0, 0.30, -0.15)), np.add(PATIENT.shoulder_position, (0.10, 0.45, 0.05))
    np.testing.assert_allclose(W[0], a, atol=1e-12)
    np.testing.assert_allclose(W[100], b, atol=1e-12)                     # 0.5 s hold + half a trial
    np.testing.assert_allclose(W[-1], a, atol=1e-12)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_exits_0_within_2_s_of_a_signal_while_publishing(ros_graph, sig):
    proc, got = _start(ros_graph)
    ros_graph.wait_for(lambda: len(got['pose']) >= 5, 15.0, 'a few poses')
    assert proc.stop(sig, timeout=2.0) == 0


def test_help_prints_usage_and_exits_0_without_ros():
    out = subprocess.run([sys.executable, '-m', MODULE, '--help'], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith('usage: circle_trajectory') and 'calibration_seconds' in out.stdout


@pytest.mark.parametrize('override, named', [('rate:=300.0', 'rate'), ('laps:=0', 'laps'),
                                             ('depth:=0.9', 'task path'), ('task:=spiral', 'task'),
                                             ('ramp_time:=20.0', 'ramp_time')])
def test_invalid_parameters_stop_the_node_with_exit_2_naming_them(override, named):
    from rehab_robot.launch import ros_environment
    lock = DomainLock()
    try:
        out = subprocess.run([sys.executable, '-m', MODULE, '--ros-args', '--params-file', str(CONFIG),
                              '-p', override], capture_output=True, text=True, timeout=30,
                             env=ros_environment(lock.domain_id))
    finally:
        lock.release()
    assert out.returncode == 2, out.stdout + out.stderr
    assert named in out.stdout + out.stderr


def test_config_file_holds_exactly_the_declared_defaults():
    import yaml
    from rehab_robot.nodes.circle_trajectory import PARAMS
    values = yaml.safe_load(CONFIG.read_text())['circle_trajectory']['ros__parameters']
    assert values == {p.name: p.default for p in PARAMS}
