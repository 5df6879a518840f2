"""The topic contract: complete, consistent, and every type and QoS constructible."""
from __future__ import annotations

import pytest

from rehab_robot import graph

DESIGN_TOPICS = ('/joint_states', '/emg/raw', '/emg/envelope', '/emg/trigger', '/force/raw',
                 '/force/upper_arm_flexion', '/force/upper_arm_abduction', '/force/forearm_flexion',
                 '/force/forearm_rotation', '/human/arm_pose', '/task/target', '/robot/joint_targets',
                 '/joint_commands', '/robot_description', '/clock')


def test_every_design_topic_is_in_the_contract_once():
    names = [t.name for t in graph.TOPICS]
    assert len(names) == len(set(names))
    assert set(DESIGN_TOPICS) <= set(names)


@pytest.mark.parametrize('spec', graph.TOPICS, ids=lambda t: t.name)
def test_every_topic_type_imports_and_qos_builds(spec):
    cls = spec.msg_class()
    assert cls.__name__ == spec.type_name.split('/')[-1]
    profile = spec.qos.to_rclpy()
    assert profile.depth == spec.qos.depth


def test_types_fixed_by_design_are_kept():
    fixed = {'/joint_states': 'sensor_msgs/msg/JointState', '/emg/raw': 'std_msgs/msg/Float64MultiArray',
             '/human/arm_pose': 'geometry_msgs/msg/PoseArray', '/task/target': 'geometry_msgs/msg/PointStamped',
             '/robot/joint_targets': 'sensor_msgs/msg/JointState', '/robot_description': 'std_msgs/msg/String',
             '/clock': 'rosgraph_msgs/msg/Clock'}
    for sensor in graph.FORCE_SENSORS:
        fixed[f'/force/{sensor}'] = 'geometry_msgs/msg/WrenchStamped'
    assert {name: graph.topic(name).type_name for name in fixed} == fixed


def test_commands_are_volatile_so_a_restarted_node_never_gets_a_stale_one():
    for name in ('/joint_commands', '/robot/joint_targets', '/controller/command'):
        assert graph.topic(name).qos.durability is graph.Durability.VOLATILE


def test_robot_description_is_latched_reliable_depth_one():
    qos = graph.ROBOT_DESCRIPTION.qos
    assert (qos.reliability, qos.durability, qos.depth) == (
        graph.Reliability.RELIABLE, graph.Durability.TRANSIENT_LOCAL, 1)


def test_publishers_offer_reliable_so_any_reader_matches():
    assert all(t.qos.reliability is graph.Reliability.RELIABLE for t in graph.TOPICS)


def test_unknown_topic_and_sensor_are_refused_with_the_known_ones_named():
    with pytest.raises(KeyError, match='/joint_states'):
        graph.topic('/nope')
    with pytest.raises(ValueError, match='forearm_rotation'):
        graph.force_topic('wrist')


def test_markdown_table_has_one_row_per_topic():
    rows = graph.markdown_table().splitlines()[2:]
    assert len(rows) == len(graph.TOPICS)
    assert all(f'`{t.name}`' in row for t, row in zip(graph.TOPICS, rows))


def test_qos_depth_out_of_range_is_refused():
    with pytest.raises(ValueError):
        graph.QosSpec(reliability=graph.Reliability.RELIABLE, durability=graph.Durability.VOLATILE, depth=0)


def test_reliable_volatile_writers_keep_a_deep_history_and_readers_keep_their_depth():
    for spec in graph.TOPICS:
        qos = spec.qos
        writer = qos.publisher()
        if qos.keep is not None:
            assert writer.depth == qos.keep
        elif qos.reliability is graph.Reliability.RELIABLE and qos.durability is graph.Durability.VOLATILE:
            assert writer.depth == max(qos.depth, graph.WRITER_HISTORY), spec.name   # no blocking publish
            assert writer.durability.name == 'VOLATILE'                            # nothing old for late joiners
        else:
            assert writer.depth == qos.depth
        assert qos.reader(lockstep=False).depth == qos.depth
    assert graph.JOINT_STATES.qos.publisher().depth == graph.WRITER_HISTORY == 1000
