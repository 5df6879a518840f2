"""Messages <-> core types, built in memory (no graph): round trips and typed rejection of bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rehab_robot import convert
from rehab_robot.core.dh import JOINT_NAMES
from rehab_robot.core.errors import InvalidInput

RNG = np.random.default_rng(7)


@given(st.integers(min_value=0, max_value=(2**31 - 1) * 10**9))
@settings(max_examples=200, deadline=None)
def test_stamp_ns_round_trip_is_exact(ns):
    assert convert.stamp_to_ns(convert.ns_to_stamp(ns)) == ns


def test_seconds_round_trip_within_a_nanosecond():
    for t in (0.0, 1.5, 1715000000.123456):
        assert abs(convert.stamp_to_seconds(convert.seconds_to_stamp(t)) - t) <= 1e-9 * max(1.0, t) + 1e-9


@pytest.mark.parametrize('bad', [math.nan, math.inf, -1.0])
def test_non_finite_or_negative_time_is_refused(bad):
    with pytest.raises(InvalidInput):
        convert.seconds_to_stamp(bad)


def test_clock_carries_its_time():
    assert convert.clock_seconds(convert.clock_msg(12.25)) == 12.25


def test_joint_state_round_trip_keeps_every_field():
    q, dq, tau = RNG.normal(size=(3, 9))
    sample = convert.joint_state_from_msg(convert.joint_state_msg(3.5, position=q, velocity=dq, effort=tau),
                                          require=('position', 'velocity', 'effort'))
    assert sample.stamp == 3.5 and sample.names == JOINT_NAMES
    np.testing.assert_array_equal(sample.position, q)
    np.testing.assert_array_equal(sample.velocity, dq)
    np.testing.assert_array_equal(sample.effort, tau)


def test_joint_state_in_another_order_is_reordered_to_the_canonical_one():
    q = np.arange(9.0)
    order = RNG.permutation(9)
    msg = convert.joint_state_msg(0.0, names=tuple(JOINT_NAMES[i] for i in order), position=q[order])
    np.testing.assert_array_equal(convert.joint_state_from_msg(msg).position, q)


@pytest.mark.parametrize('names, why', [
    (JOINT_NAMES[:8] + ('elbow',), 'unknown'),
    (JOINT_NAMES[:8] + ('joint1',), 'duplicate'),
])
def test_wrong_joint_names_are_refused(names, why):
    msg = convert.joint_state_msg(0.0, position=np.zeros(9))
    msg.name = list(names)
    with pytest.raises(InvalidInput, match=why):
        convert.joint_state_from_msg(msg)


def test_duplicate_names_are_refused_when_building():
    with pytest.raises(InvalidInput, match='duplicate'):
        convert.joint_state_msg(0.0, names=('joint1', 'joint1'), position=np.zeros(2))


def test_missing_joint_is_refused_and_named():
    msg = convert.joint_state_msg(0.0, names=JOINT_NAMES[:8], position=np.zeros(8))
    with pytest.raises(InvalidInput, match='missing') as info:
        convert.joint_state_from_msg(msg)
    assert info.value.value == ['joint9']


def test_non_finite_joint_value_in_a_message_is_refused():
    msg = convert.joint_state_msg(0.0, position=np.zeros(9))
    msg.position[4] = math.nan
    with pytest.raises(InvalidInput, match='finite'):
        convert.joint_state_from_msg(msg)


def test_joint_array_of_wrong_length_is_refused_both_ways():
    with pytest.raises(InvalidInput, match='9 elements'):
        convert.joint_state_msg(0.0, position=np.zeros(8))
    msg = convert.joint_state_msg(0.0, position=np.zeros(9))
    msg.velocity = [0.0] * 3
    with pytest.raises(InvalidInput, match='velocity'):
        convert.joint_state_from_msg(msg)


def test_joint_command_needs_efforts():
    with pytest.raises(InvalidInput, match='effort'):
        convert.joint_command_from_msg(convert.joint_state_msg(0.0, position=np.zeros(9)))
    tau = RNG.normal(size=9)
    np.testing.assert_array_equal(convert.joint_command_from_msg(convert.joint_command_msg(1.0, tau)).effort, tau)


def test_sample_block_round_trip_keeps_time_channels_and_data():
    data = RNG.normal(size=(20, 8)) * 50.0
    names = tuple(f'ch{i}' for i in range(8))
    block = convert.SampleBlock(t0_ns=1_715_000_000_123_456_789, dt_ns=500_000, channels=names, data=data)
    msg = convert.block_msg(block)
    assert [d.label.split()[0] for d in msg.layout.dim] == ['samples', 'channels']
    back = convert.block_from_msg(msg)
    assert (back.t0_ns, back.dt_ns, back.channels) == (block.t0_ns, block.dt_ns, names)
    np.testing.assert_array_equal(back.data, data)
    assert np.all(np.diff(back.times_ns) == 500_000) and back.times_ns[0] == block.t0_ns


def test_sample_block_columns_reorder_to_requested_channels():
    block = convert.SampleBlock(t0_ns=0, dt_ns=1, channels=('a', 'b', 'c'), data=np.array([[1.0, 2.0, 3.0]]))
    back = convert.block_from_msg(convert.block_msg(block), channels=('c', 'a', 'b'))
    np.testing.assert_array_equal(back.data, [[3.0, 1.0, 2.0]])


def test_sample_block_with_unexpected_channels_is_refused():
    block = convert.SampleBlock(t0_ns=0, dt_ns=1, channels=('a', 'b'), data=np.zeros((1, 2)))
    with pytest.raises(InvalidInput, match='missing'):
        convert.block_from_msg(convert.block_msg(block), channels=('a', 'b', 'c'))


@pytest.mark.parametrize('mutate, field', [
    (lambda m: m.layout.dim.pop(), 'layout.dim'),
    (lambda m: setattr(m.layout.dim[0], 'label', 'samples'), 'dim[0].label'),
    (lambda m: setattr(m.layout.dim[1], 'label', 'chans a,b'), 'dim[1].label'),
    (lambda m: setattr(m.layout.dim[0], 'stride', 3), 'layout'),
    (lambda m: setattr(m, 'data', [0.0] * 3), 'data'),
    (lambda m: m.data.__setitem__(1, math.inf), 'data'),
])
def test_malformed_block_layout_is_refused(mutate, field):
    msg = convert.block_msg(convert.SampleBlock(t0_ns=0, dt_ns=1, channels=('a', 'b'), data=np.zeros((2, 2))))
    mutate(msg)
    with pytest.raises(InvalidInput) as info:
        convert.block_from_msg(msg)
    assert field in info.value.what


@pytest.mark.parametrize('kwargs', [
    dict(channels=('a', 'a')), dict(channels=('a,b', 'c')), dict(dt_ns=0), dict(data=np.zeros((0, 2))),
    dict(data=np.zeros((2, 3))),
])
def test_invalid_sample_block_is_refused(kwargs):
    args = dict(t0_ns=0, dt_ns=1, channels=('a', 'b'), data=np.zeros((2, 2))) | kwargs
    with pytest.raises(InvalidInput):
        convert.SampleBlock(**args)


def test_arm_pose_round_trip_keeps_shoulder_elbow_wrist_order():
    s, e, w = RNG.normal(size=(3, 3))
    pose = convert.arm_pose_from_msg(convert.arm_pose_msg(2.0, s, e, w))
    for got, want in ((pose.shoulder, s), (pose.elbow, e), (pose.wrist, w)):
        np.testing.assert_array_equal(got, want)


def test_arm_pose_with_wrong_count_or_frame_is_refused():
    msg = convert.arm_pose_msg(0.0, np.zeros(3), np.zeros(3), np.zeros(3))
    msg.poses.pop()
    with pytest.raises(InvalidInput, match='3 poses'):
        convert.arm_pose_from_msg(msg)
    with pytest.raises(InvalidInput, match='frame_id'):
        convert.arm_pose_from_msg(convert.arm_pose_msg(0.0, np.zeros(3), np.zeros(3), np.zeros(3), frame_id='map'))


def test_point_and_wrench_round_trip_and_refuse_nan():
    xyz = RNG.normal(size=3)
    stamp, back = convert.point_from_msg(convert.point_msg(1.0, xyz))
    np.testing.assert_array_equal(back, xyz)
    f, t = RNG.normal(size=(2, 3))
    _, f2, t2 = convert.wrench_from_msg(convert.wrench_msg(1.0, f, t, frame_id='s'), frame_id='s')
    np.testing.assert_array_equal(f2, f)
    np.testing.assert_array_equal(t2, t)
    with pytest.raises(InvalidInput):
        convert.point_msg(0.0, [0.0, math.nan, 0.0])
    msg = convert.wrench_msg(1.0, f, t, frame_id='s')
    msg.wrench.torque.z = math.nan
    with pytest.raises(InvalidInput, match='torque'):
        convert.wrench_from_msg(msg)


def test_trigger_round_trip_and_non_binary_state_is_refused():
    moves = ('shoulder_flexion', 'elbow_flexion')
    state = convert.trigger_from_msg(convert.trigger_msg(1.0, moves, np.array([True, False]), [1.4, 0.3]))
    assert state.movements == moves and state.triggered.tolist() == [True, False]
    np.testing.assert_array_equal(state.margin, [1.4, 0.3])
    msg = convert.trigger_msg(1.0, moves, np.array([True, False]), [1.4, 0.3])
    msg.position[0] = 0.5
    with pytest.raises(InvalidInput, match='0 or 1'):
        convert.trigger_from_msg(msg)


@pytest.mark.parametrize('text, parsed', [('rearm', ('rearm', None)), ('hold', ('hold', None)),
                                          ('stop', ('stop', None)), ('mode active', ('mode', 'active'))])
def test_controller_commands_parse(text, parsed):
    assert convert.parse_controller_command(convert.controller_command_msg(text).data) == parsed


@pytest.mark.parametrize('text', ['', 'arm', 'mode', 'mode a b', 'rearm now'])
def test_unknown_controller_command_is_refused(text):
    with pytest.raises(InvalidInput):
        convert.parse_controller_command(text)


def test_controller_status_carries_mode_armed_and_reason():
    msg = convert.controller_status_msg(1.0, level=2, mode='passive', armed=False, stop_reason='force overload')
    values = {kv.key: kv.value for kv in msg.status[0].values}
    assert values == {'mode': 'passive', 'armed': 'false', 'stop_reason': 'force overload'}
    assert msg.status[0].level == b'\x02'
    with pytest.raises(InvalidInput):
        convert.controller_status_msg(1.0, level=7, mode='x', armed=True)


def test_node_status_round_trip_keeps_level_message_and_ordered_values():
    values = {'calibration': 'done', 'biceps': 'flat', 'blocked': 'elbow_flexion'}
    msg = convert.status_msg(2.5, name='emg_preprocessor', level=2, message='electrode fault', values=values)
    got = convert.status_from_msg(msg)
    assert (got.stamp, got.name, got.level, got.message) == (2.5, 'emg_preprocessor', 2, 'electrode fault')
    assert list(got.values.items()) == list(values.items())


@pytest.mark.parametrize('level, values', [(4, {}), (-1, {}), (0, {'a': 1.0})])
def test_node_status_refuses_unknown_level_and_non_text_values(level, values):
    with pytest.raises(InvalidInput):
        convert.status_msg(0.0, name='n', level=level, message='', values=values)


def test_with_stamp_ns_sets_the_exact_nanosecond_stamp():
    ns = 1_760_000_000_123_456_789   # a Unix-time stamp float seconds cannot hold exactly
    msg = convert.with_stamp_ns(convert.joint_state_msg(0.0, position=np.zeros(9)), ns)
    assert convert.stamp_to_ns(msg.header.stamp) == ns


def test_robot_description_carries_the_urdf_and_refuses_other_text():
    urdf = '<?xml version="1.0"?><robot name="exo9"></robot>'
    assert convert.robot_description_msg(urdf).data == urdf
    with pytest.raises(InvalidInput):
        convert.robot_description_msg('not a urdf')


def test_wrist_orientation_is_read_from_the_third_pose_and_must_be_finite():
    msg = convert.arm_pose_msg(1.0, (0, 0, 1), (0, 0.3, 1), (0.2, 0.3, 1))
    np.testing.assert_array_equal(convert.wrist_orientation_from_msg(msg), [0.0, 0.0, 0.0, 1.0])
    msg.poses[2].orientation.x, msg.poses[2].orientation.w = 0.6, 0.8
    np.testing.assert_array_equal(convert.wrist_orientation_from_msg(msg), [0.6, 0.0, 0.0, 0.8])
    msg.poses[2].orientation.y = math.nan
    with pytest.raises(InvalidInput, match='wrist.orientation'):
        convert.wrist_orientation_from_msg(msg)
    msg.poses = msg.poses[:2]
    with pytest.raises(InvalidInput, match='3 poses'):
        convert.wrist_orientation_from_msg(msg)


def test_task_status_round_trip_and_refusal_of_other_text():
    from rehab_robot.core.task_schedule import TaskPhase
    status = convert.task_status_from_msg(convert.task_status_msg('running lap 2/3'))
    assert (status.phase, status.lap, status.laps) == (TaskPhase.RUNNING, 2, 3)
    assert convert.task_status_from_msg(convert.task_status_msg('done')).phase is TaskPhase.DONE
    with pytest.raises(InvalidInput, match='task status'):
        convert.task_status_msg('finished')


def test_recorder_status_round_trip():
    status = convert.RecorderStatus(bag='bags/s1', topics={'/joint_states': (1200, 1), '/emg/raw': (0, 0)})
    assert convert.recorder_status_from_msg(convert.recorder_status_msg(3.0, status)) == status
    msg = convert.recorder_status_msg(3.0, status)
    msg.status[0].values[0].value = 'lots'
    with pytest.raises(InvalidInput):
        convert.recorder_status_from_msg(msg)


def test_refilled_wrench_and_effort_messages_read_back_the_new_values_and_refuse_nan():
    wrench = convert.wrench_msg(0.0, (1.0, 2.0, 3.0), (0.5, 0.0, 0.0), frame_id='forearm_flexion_sensor')
    convert.refill_wrench_msg(wrench, 2_000_000, (4.0, 0.0, -1.0))
    stamp, force, torque = convert.wrench_from_msg(wrench, frame_id='forearm_flexion_sensor')
    assert stamp == 0.002 and force.tolist() == [4.0, 0.0, -1.0] and torque.tolist() == [0.5, 0.0, 0.0]
    joints = convert.joint_state_msg(0.0, effort=np.zeros(len(JOINT_NAMES)))
    convert.refill_effort_msg(joints, 4_000_000, np.arange(len(JOINT_NAMES), dtype=float))
    got = convert.joint_command_from_msg(joints)
    assert got.stamp == 0.004 and got.effort.tolist() == list(range(len(JOINT_NAMES)))
    with pytest.raises(InvalidInput):
        convert.refill_wrench_msg(wrench, 0, (math.nan, 0.0, 0.0))
    with pytest.raises(InvalidInput):
        convert.refill_effort_msg(joints, 0, np.zeros(3))


def test_refilled_joint_state_and_block_messages_read_back_the_new_values_and_refuse_bad_ones():
    n = len(JOINT_NAMES)
    joints = convert.joint_state_msg(0.0, position=np.zeros(n), velocity=np.zeros(n), effort=np.zeros(n))
    convert.refill_joint_state_msg(joints, 6_000_000, position=np.arange(n) * 1.0, velocity=-np.ones(n),
                                   effort=np.full(n, 2.0))
    got = convert.joint_state_from_msg(joints, require=('position', 'velocity', 'effort'))
    assert got.stamp == 0.006 and got.position.tolist() == list(range(n))
    assert got.velocity.tolist() == [-1.0] * n and got.effort.tolist() == [2.0] * n
    with pytest.raises(InvalidInput, match='velocity'):
        convert.refill_joint_state_msg(joints, 0, position=np.zeros(n), velocity=np.full(n, math.inf),
                                       effort=np.zeros(n))
    block = convert.block_msg(convert.SampleBlock(t0_ns=10, dt_ns=2_000_000, channels=('a', 'b'),
                                                  data=np.zeros((1, 2))))
    convert.refill_block_msg(block, 2_000_010, np.array([[3.0, 4.0]]))
    back = convert.block_from_msg(block)
    assert (back.t0_ns, back.dt_ns, back.data.tolist()) == (2_000_010, 2_000_000, [[3.0, 4.0]])
    for bad in (np.zeros((2, 2)), np.array([[math.nan, 0.0]])):
        with pytest.raises(InvalidInput, match='data'):
            convert.refill_block_msg(block, 0, bad)
    assert convert.block_from_msg(block).data.tolist() == [[3.0, 4.0]]   # a refused refill changes nothing

