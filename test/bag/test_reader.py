"""read_messages / bag_topics: a bag read without any running graph."""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message

from rehab_robot import convert, graph
from rehab_robot.bag.reader import bag_span_ns, bag_topics, read_messages
from rehab_robot.bag.writer import BagWriter


@pytest.fixture
def bag(tmp_path):
    with BagWriter(tmp_path / 'bag') as w:
        w.add_topic('/joint_states', graph.JOINT_STATES.type_name, qos=graph.JOINT_STATES.qos)
        w.add_topic('/task/target', graph.TASK_TARGET.type_name, qos=graph.TASK_TARGET.qos)
        for i in range(20):
            w.write_message('/joint_states', 100 + 10 * i, convert.joint_state_msg(i, position=np.full(9, float(i))))
            if i % 2 == 0:
                w.write_message('/task/target', 105 + 10 * i, convert.point_msg(i, [i, 0.0, 0.0]))
    return tmp_path / 'bag'


def test_topics_carry_types_and_counts(bag):
    assert {(t.name, t.msgtype, t.count) for t in bag_topics(bag)} == {
        ('/joint_states', 'sensor_msgs/msg/JointState', 20), ('/task/target', 'geometry_msgs/msg/PointStamped', 10)}
    assert bag_span_ns(bag) == (100, 290)   # last: joint_states #19 at 100 + 190


def test_topic_filter_returns_only_that_topic_in_order(bag):
    got = list(read_messages(bag, topics=['/task/target']))
    assert [m.message.point.x for m in got] == [float(i) for i in range(0, 20, 2)]
    assert {m.topic for m in got} == {'/task/target'}


def test_messages_of_all_topics_interleave_by_time(bag):
    stamps = [m.timestamp_ns for m in read_messages(bag)]
    assert stamps == sorted(stamps) and len(stamps) == 30


def test_raw_bytes_deserialize_with_rclpy(bag):
    first = next(read_messages(bag, topics=['/joint_states'], raw=True))
    msg = deserialize_message(first.message, graph.JOINT_STATES.msg_class())
    assert convert.joint_state_from_msg(msg).position.tolist() == [0.0] * 9


def test_unknown_topic_is_refused_by_name(bag):
    with pytest.raises(KeyError, match='/nope'):
        list(read_messages(bag, topics=['/nope']))
