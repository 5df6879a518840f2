"""session_recorder as a real process: lossless at contract rates, clean stop on signals, ≤ 1 s lost on SIGKILL."""
from __future__ import annotations

import signal
import time

import numpy as np
import pytest

from rehab_robot import convert, graph
from rehab_robot.bag.reader import bag_topics, read_messages
from rehab_robot.bag.recover import recover

RECORDER = 'rehab_robot.nodes.session_recorder'
EMG = tuple(f'emg{i}' for i in range(8))


def _publisher(ros_graph, spec):
    return ros_graph.node.create_publisher(spec.msg_class(), spec.name, spec.qos.to_rclpy())


def _start_recorder(ros_graph, bag, topics, **params):
    """The recorder process and a test-side publisher per topic, returned once both sides have matched:
    the recorder reports every publisher (a volatile reader drops what a writer sent before the reader
    matched it) and every publisher sees the recorder (a writer that has not matched the reader yet sends
    it nothing: a CI run lost all 50 messages of the signal test that way)."""
    rec = ros_graph.start(RECORDER, params={'bag_path': str(bag), 'topics': topics, **params})
    status = ros_graph.collect(graph.RECORDER_STATUS.name, graph.RECORDER_STATUS.msg_class(),
                               graph.RECORDER_STATUS.qos.to_rclpy())
    pubs = {t: _publisher(ros_graph, graph.topic(t)) for t in topics}

    def all_matched():
        heard = bool(status) and all(n >= 1 for _, n in convert.recorder_status_from_msg(status[-1][0]).topics.values())
        return heard and all(p.get_subscription_count() >= 1 for p in pubs.values())
    ros_graph.wait_for(lambda: all_matched() or not rec.running(), 20.0, 'the recorder to match every publisher')
    assert rec.running(), rec.output()
    return rec, pubs


def _joint_state(i: int):
    return convert.joint_state_msg(time.time(), position=np.full(9, float(i)))


def test_records_every_message_at_contract_rates(ros_graph, tmp_path):
    """2 s of /joint_states, /force/raw, /joint_commands at 500 Hz and /emg/raw blocks at 100 Hz: no loss."""
    topics = ['/joint_states', '/force/raw', '/joint_commands', '/emg/raw', '/robot_description']
    rec, pubs = _start_recorder(ros_graph, tmp_path / 'bag', topics)
    pubs['/robot_description'].publish(graph.ROBOT_DESCRIPTION.msg_class()(data='<robot name="exo9"/>'))
    sent = dict.fromkeys(topics, 0)
    sent['/robot_description'] = 1
    t0 = time.monotonic()
    for tick in range(1000):                              # 2 ms ticks
        deadline = t0 + tick * 0.002
        while time.monotonic() < deadline:
            time.sleep(0.0005)
        now = time.time()
        pubs['/joint_states'].publish(_joint_state(tick))
        pubs['/force/raw'].publish(convert.block_msg(convert.SampleBlock(
            t0_ns=time.time_ns(), dt_ns=2_000_000, channels=graph.FORCE_SENSORS, data=np.full((1, 4), tick * 1e-3))))
        pubs['/joint_commands'].publish(convert.joint_command_msg(now, np.zeros(9)))
        sent['/joint_states'] += 1
        sent['/force/raw'] += 1
        sent['/joint_commands'] += 1
        if tick % 5 == 0:
            pubs['/emg/raw'].publish(convert.block_msg(convert.SampleBlock(
                t0_ns=time.time_ns(), dt_ns=500_000, channels=EMG, data=np.full((20, 8), float(tick)))))
            sent['/emg/raw'] += 1
    assert rec.stop(signal.SIGINT) == 0, rec.output()
    assert {t.name: t.count for t in bag_topics(tmp_path / 'bag') if t.count} == sent
    order = [m.message.position[0] for m in read_messages(tmp_path / 'bag', topics=['/joint_states'])]
    assert order == [float(i) for i in range(1000)]


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_exits_0_within_2_s_with_the_bag_closed_and_complete(ros_graph, tmp_path, sig):
    rec, pubs = _start_recorder(ros_graph, tmp_path / 'bag', ['/joint_states'], flush_period=10.0)
    for i in range(50):
        pubs['/joint_states'].publish(_joint_state(i))
    assert rec.stop(sig, timeout=2.0) == 0, rec.output()
    # Nothing flushed before the stop (flush_period 10 s): the close wrote it all, with the summary.
    assert [t.count for t in bag_topics(tmp_path / 'bag') if t.name == '/joint_states'] == [50], rec.output()
    assert recover(tmp_path / 'bag').was_complete


def test_sigkill_loses_at_most_one_second(ros_graph, tmp_path):
    rec, pubs = _start_recorder(ros_graph, tmp_path / 'bag', ['/joint_states'], flush_period=0.5)
    sent_at = []
    t0 = time.monotonic()
    i = 0
    while time.monotonic() - t0 < 2.0:                    # 500 Hz for 2 s, then SIGKILL mid-stream
        pubs['/joint_states'].publish(_joint_state(i))
        sent_at.append(time.time())
        i += 1
        time.sleep(0.002)
    rec.popen.send_signal(signal.SIGKILL)
    killed_at = time.time()
    rec.expect_exit = -signal.SIGKILL
    rec.popen.wait(5)
    recover(tmp_path / 'bag')
    got = [int(m.message.position[0]) for m in read_messages(tmp_path / 'bag', topics=['/joint_states'])]
    assert got == list(range(len(got))), 'the recovered bag must be a gap-free prefix'
    lost_s = killed_at - sent_at[len(got) - 1]
    assert lost_s <= 1.0, f'lost the last {lost_s:.3f} s'


def test_unknown_topic_parameter_stops_the_recorder_with_exit_2(ros_graph, tmp_path):
    rec = ros_graph.start(RECORDER, params={'bag_path': str(tmp_path / 'bag'), 'topics': ['/nope']}, expect_exit=2)
    assert rec.popen.wait(20) == 2
    assert 'parameter topics' in rec.output() and '/nope' in rec.output()
