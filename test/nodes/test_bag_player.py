"""bag_player as a real process: same messages, same order, original timing; rate, topics, /clock, loop."""
from __future__ import annotations

import signal

import numpy as np
import pytest

from rehab_robot import convert, graph
from rehab_robot.bag.writer import BagWriter

PLAYER = 'rehab_robot.nodes.bag_player'
T0_NS = 1_700_000_000 * 10**9
N_JOINT, N_TARGET = 200, 50          # 1 s at 200 Hz and 50 Hz


@pytest.fixture
def bag(tmp_path):
    with BagWriter(tmp_path / 'bag') as w:
        w.add_topic('/joint_states', graph.JOINT_STATES.type_name, qos=graph.JOINT_STATES.qos)
        w.add_topic('/task/target', graph.TASK_TARGET.type_name, qos=graph.TASK_TARGET.qos)
        for i in range(N_JOINT):
            t_ns = T0_NS + i * 5_000_000
            w.write_message('/joint_states', t_ns, convert.joint_state_msg(t_ns / 1e9, position=np.full(9, float(i))))
            if i % 4 == 0:
                w.write_message('/task/target', t_ns + 1, convert.point_msg(t_ns / 1e9, [i / 4, 0.0, 0.0]))
    return tmp_path / 'bag'


def _collect(ros_graph, spec):
    return ros_graph.collect(spec.name, spec.msg_class(), spec.qos.to_rclpy(depth=1000))


def _wait_exit(ros_graph, player, timeout: float = 30.0) -> int:
    """Spin the test side (so arrival times are real) until the player ends; its exit code."""
    ros_graph.wait_for(lambda: not player.running(), timeout, 'the player to finish')
    return player.popen.wait()


def _timing_errors(received, period_s: float, rate: float) -> np.ndarray:
    """Arrival time minus due time [s], with the constant offset (start latency) removed."""
    arrival = np.array([t for _, t in received])
    due = np.arange(len(received)) * period_s / rate
    err = arrival - due
    return err - np.median(err)


def test_replays_every_message_in_order_with_original_timing(ros_graph, bag):
    joints, targets = _collect(ros_graph, graph.JOINT_STATES), _collect(ros_graph, graph.TASK_TARGET)
    player = ros_graph.start(PLAYER, params={'bag': str(bag), 'wait_for_subscribers': True})
    assert _wait_exit(ros_graph, player) == 0, player.output()     # it ends by itself when the bag is done
    ros_graph.wait_for(lambda: len(joints) == N_JOINT and len(targets) == N_TARGET, 5.0, 'every message')
    assert [m.position[0] for m, _ in joints] == [float(i) for i in range(N_JOINT)]
    assert [m.point.x for m, _ in targets] == [float(i) for i in range(N_TARGET)]
    assert [m.header.stamp.sec for m, _ in joints[:1]] == [T0_NS // 10**9]   # bytes replayed untouched
    # Arrival times at this test's subscriber include this process's own scheduling on a shared 2-core
    # machine (a full-suite run saw p95 75 ms once, p50 0.1 ms): the median is the player's timing, the
    # p95 bound only catches a player that drifts or bursts.
    err = np.abs(_timing_errors(joints, 0.005, 1.0))
    assert np.percentile(err, 50) < 0.005, f'p50 timing error {np.percentile(err, 50):.4f} s'
    assert np.percentile(err, 95) < 0.15, f'p95 timing error {np.percentile(err, 95):.4f} s'


def test_rate_factor_scales_the_timing(ros_graph, bag):
    joints = _collect(ros_graph, graph.JOINT_STATES)
    player = ros_graph.start(PLAYER, params={'bag': str(bag), 'rate': 2.5, 'topics': ['/joint_states'],
                                             'wait_for_subscribers': True})
    assert _wait_exit(ros_graph, player) == 0, player.output()
    ros_graph.wait_for(lambda: len(joints) == N_JOINT, 5.0, 'every joint state')
    duration = joints[-1][1] - joints[0][1]
    assert abs(duration - (N_JOINT - 1) * 0.005 / 2.5) < 0.05, f'{duration:.3f} s'
    err = np.abs(_timing_errors(joints, 0.005, 2.5))
    assert np.percentile(err, 50) < 0.005 and np.percentile(err, 95) < 0.15


def test_topic_filter_plays_only_the_named_topics(ros_graph, bag):
    targets = _collect(ros_graph, graph.TASK_TARGET)
    player = ros_graph.start(PLAYER, params={'bag': str(bag), 'topics': ['/task/target'],
                                             'wait_for_subscribers': True})
    ros_graph.wait_for(lambda: len(targets) > 0, 20.0, 'a target')
    assert ros_graph.node.count_publishers('/joint_states') == 0
    assert _wait_exit(ros_graph, player) == 0


def test_clock_is_published_from_bag_time(ros_graph, bag):
    clock = ros_graph.collect('/clock', graph.CLOCK.msg_class(), graph.CLOCK.qos.to_rclpy(depth=1000))
    targets = _collect(ros_graph, graph.TASK_TARGET)
    player = ros_graph.start(PLAYER, params={'bag': str(bag), 'topics': ['/task/target'], 'clock': True,
                                             'clock_rate': 100.0, 'wait_for_subscribers': True})
    assert _wait_exit(ros_graph, player) == 0, player.output()
    ros_graph.wait_for(lambda: len(targets) == N_TARGET, 5.0, 'every target')
    times = np.array([convert.clock_seconds(m) for m, _ in clock])
    assert np.all(np.diff(times) > 0)
    assert T0_NS / 1e9 <= times[0] and times[-1] <= T0_NS / 1e9 + 1.0
    assert abs(len(times) - 98) <= 2          # 100 Hz over the 0.98 s between the first and last target


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_loop_starts_over_and_a_signal_stops_it_with_exit_0(ros_graph, bag, sig):
    targets = _collect(ros_graph, graph.TASK_TARGET)
    player = ros_graph.start(PLAYER, params={'bag': str(bag), 'topics': ['/task/target'], 'loop': True,
                                             'rate': 4.0, 'wait_for_subscribers': True})
    ros_graph.wait_for(lambda: len(targets) > N_TARGET + 5, 20.0, 'the second pass')
    assert [m.point.x for m, _ in targets[N_TARGET:N_TARGET + 5]] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert player.stop(sig, timeout=2.0) == 0, player.output()


def test_missing_bag_stops_the_player_with_exit_2(ros_graph, tmp_path):
    player = ros_graph.start(PLAYER, params={'bag': str(tmp_path / 'nothing')}, expect_exit=2)
    assert player.popen.wait(20) == 2
    assert 'parameter bag' in player.output()
