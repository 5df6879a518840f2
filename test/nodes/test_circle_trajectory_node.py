"""circle_trajectory as a real process: rate, stamps, the circle's geometry and direction, phases, exit codes.

Wall-clock run: a short task (1 s laps) is recorded until /task/status says 'done'. Lockstep run: the
test is the clock (/clock in 10 ms steps, each step waited for), so the whole reach task runs faster
than real time and every published value is compared with the core's value for that tick.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time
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
# hold 0.5 s, then 5.25 s of task (on a busy machine discovery has taken 3 s: the test may hear the node late)
WALL = dict(period=1.0, laps=5, ramp_time=0.25, calibration_seconds=0.0)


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
    received: list[float] = []
    ros_graph.node.create_subscription(graph.TASK_TARGET.msg_class(), graph.TASK_TARGET.name,
                                       lambda m: received.append(time.monotonic()), graph.TASK_TARGET.qos.to_rclpy())
    proc, got = _start(ros_graph, **WALL)
    statuses = lambda: [m.data for m in got['status']]  # noqa: E731
    ros_graph.wait_for(lambda: 'done' in statuses() and len(got['target']) >= 250, 30.0,
                       "/task/status 'done' and at least 250 targets")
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
    assert np.sum(np.any(np.diff(W, axis=0) != 0.0, axis=1)) > 100        # over 1 s of them with the wrist moving
    _assert_on_the_clockwise_24_cm_circle(W)
    # the latched status may be heard late; what is heard is in order and ends with 'done'
    expected = ['waiting', *(f'running lap {k}/5' for k in range(1, 6)), 'done']
    heard = statuses()
    assert heard == expected[len(expected) - len(heard):]


def _controller_status(*, loop: str, armed: str = 'true'):
    return convert.status_msg(time.time(), name='controller', level=1, message='calibrating',
                              values={'mode': 'hold', 'armed': armed, 'loop': loop, 'stop_reason': ''})


def test_wait_for_robot_starts_the_task_only_once_the_controller_reports_its_loop_running(ros_graph):
    proc, got = _start(ros_graph, wait_for_robot=True, **WALL)
    status_pub = ros_graph.node.create_publisher(graph.CONTROLLER_STATUS.msg_class(), graph.CONTROLLER_STATUS.name,
                                                 graph.CONTROLLER_STATUS.qos.to_rclpy())
    ros_graph.wait_for(lambda: status_pub.get_subscription_count() > 0, 15.0, 'the node subscribing to the status')
    ros_graph.wait_for(lambda: bool(got['status']), 15.0, "the latched 'waiting'")
    bad = _controller_status(loop='running')
    bad.status.append(bad.status[0])                     # two statuses in one message: refused
    for msg in (_controller_status(loop='waiting'), _controller_status(loop='waiting', armed='false'), bad):
        status_pub.publish(msg)
    ros_graph.wait_for(lambda: 'controller/status dropped' in proc.output(), 10.0, 'the malformed status refused')
    assert not got['pose'] and [m.data for m in got['status']] == ['waiting']   # armed, loop waiting: no task yet
    started = time.time_ns()
    status_pub.publish(_controller_status(loop='running'))
    ros_graph.wait_for(lambda: len(got['pose']) >= 10, 10.0, 'the task ticking')
    first = convert.stamp_to_ns(got['pose'][0].header.stamp)
    assert first >= started - TICK_NS, 'the task was timed from before the loop ran'
    assert 'robot loop running' in proc.output()


def _assert_on_the_clockwise_24_cm_circle(W):
    centre = np.asarray(PATIENT.shoulder_position) + [0.0, 0.45, 0.0]
    np.testing.assert_allclose(W[:, 1], centre[1], atol=1e-12)           # frontal plane at the depth
    np.testing.assert_allclose(np.linalg.norm(W - centre, axis=1), 0.12, atol=1e-12)   # 24 cm diameter
    r = W - centre
    turn = np.cross(r[:-1], r[1:])[:, 1]
    assert np.all(turn >= -1e-15) and turn.sum() > 0.0                   # clockwise for the patient (+y)


def _run_lockstep(ros_graph, n_ticks: int, **params):
    """Start the node on sim time, be its clock for ``n_ticks`` 10 ms steps (each waited for); returns
    (process, messages, the first tick's number)."""
    proc, got = _start(ros_graph, use_sim_time=True, **params)
    clock_pub = ros_graph.node.create_publisher(graph.CLOCK.msg_class(), graph.CLOCK.name, graph.CLOCK.qos.to_rclpy())
    ros_graph.wait_for(lambda: clock_pub.get_subscription_count() > 0, 15.0, 'the node subscribing to /clock')
    ros_graph.wait_for(lambda: bool(got['status']), 15.0, "the latched 'waiting'")
    assert not got['pose']                                                # no clock, no time, nothing published
    tick, sent = [0], [-1.0]

    def step_until_published() -> bool:   # the node may miss the first /clock messages: offer one per 0.2 s
        if got['pose']:
            return True
        if time.monotonic() - sent[0] > 0.2:
            tick[0], sent[0] = tick[0] + 1, time.monotonic()
            clock_pub.publish(convert.clock_msg(tick[0] * TICK_NS / 1e9))
        return False
    ros_graph.wait_for(step_until_published, 15.0, 'the first pose')
    ros_graph.wait_for(lambda: convert.stamp_to_ns(got['pose'][-1].header.stamp) == tick[0] * TICK_NS, 5.0,
                       'the pose of the last clock offered')
    first = convert.stamp_to_ns(got['pose'][0].header.stamp) // TICK_NS
    assert first == tick[0], 'one pose for the first clock the node heard'
    for k in range(first + 1, first + n_ticks):
        clock_pub.publish(convert.clock_msg(k * TICK_NS / 1e9))
        ros_graph.wait_for(lambda: _stamps(got['pose'][-1:]) == [k * TICK_NS] == _stamps(got['target'][-1:]), 5.0,
                           f'the pose and target of tick {k}')
    ros_graph.wait_for(lambda: got['status'][-1].data == 'done', 5.0, "'done'")
    np.testing.assert_array_equal(_stamps(got['pose']), np.arange(first, first + n_ticks) * TICK_NS)
    np.testing.assert_array_equal(_stamps(got['target']), _stamps(got['pose']))   # one of each per clock step
    return proc, got, first


def _assert_the_cores_poses(poses, stream):
    for k, msg in enumerate(poses):                                       # exactly the core's pose for the tick
        pose, expected = convert.arm_pose_from_msg(msg), stream.sample(k)
        np.testing.assert_array_equal(pose.wrist, expected.wrist)
        np.testing.assert_allclose(pose.elbow, expected.elbow, atol=1e-15)


def test_lockstep_circle_holds_the_start_pose_then_starts_from_rest_and_reports_each_lap(ros_graph):
    hold_ticks, task_ticks = 100, 225                                      # 0.5 + 0.5 s, 2 laps of 1 s + 0.25 s ramp
    proc, got, _ = _run_lockstep(ros_graph, hold_ticks + task_ticks + 20, period=1.0, laps=2, ramp_time=0.25,
                                 calibration_seconds=0.5)
    assert proc.stop(signal.SIGINT) == 0
    W = _wrists(got['pose'])
    _assert_on_the_clockwise_24_cm_circle(W)
    top = np.asarray(PATIENT.shoulder_position) + [0.0, 0.45, 0.12]
    np.testing.assert_array_equal(W[:hold_ticks + 1], np.broadcast_to(top, (hold_ticks + 1, 3)))  # held, then t = 0
    assert np.any(W[hold_ticks + 1] != top)
    step = np.linalg.norm(np.diff(W, axis=0), axis=1)[hold_ticks:]
    cruise = np.pi * 0.24 / 1.0 * 0.01
    assert step[0] < 0.001 * cruise                                       # starts from rest: no speed step,
    assert np.all(np.diff(step[:25]) > 0.0)                               # speeds up over the ramp
    assert step.max() == pytest.approx(cruise, rel=1e-3)
    np.testing.assert_allclose(W[hold_ticks + task_ticks:], np.broadcast_to(top, W[hold_ticks + task_ticks:].shape),
                               atol=1e-12)                                # the end pose held when done
    assert [m.data for m in got['status']] == ['waiting', 'running lap 1/2', 'running lap 2/2', 'done']
    _assert_the_cores_poses(got['pose'], TaskStream(CircleTask(period=1.0, laps=2, ramp_time=0.25), ARM, hold=1.0,
                                                    tick_ns=TICK_NS, elbow=ElbowStrategy.FIXED_SWIVEL))


def test_lockstep_reach_task_goes_out_and_back_and_reports_done(ros_graph):
    proc, got, _ = _run_lockstep(ros_graph, 160, task='reach', period=1.0, laps=1, calibration_seconds=0.0)
    assert proc.stop(signal.SIGTERM) == 0
    _assert_the_cores_poses(got['pose'], TaskStream(ReachTask(period=1.0, laps=1), ARM, hold=0.5, tick_ns=TICK_NS))
    W = _wrists(got['pose'])
    a, b = np.add(PATIENT.shoulder_position, (0.0, 0.30, -0.15)), np.add(PATIENT.shoulder_position, (0.10, 0.45, 0.05))
    np.testing.assert_allclose(W[:51], np.broadcast_to(a, (51, 3)), atol=1e-12)   # 0.5 s hold at the start point
    np.testing.assert_allclose(W[100], b, atol=1e-12)                     # half a trial later: the far point
    np.testing.assert_allclose(W[150:], np.broadcast_to(a, W[150:].shape), atol=1e-12)   # back, and held
    assert [m.data for m in got['status']] == ['waiting', 'running lap 1/1', 'done']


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
