"""bag.tf / `rehab-robot tf`: a synthetic session bag gains /tf and /tf_static that compose to the FK poses."""
from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from rehab_robot import convert, graph
from rehab_robot.bag.metadata import read_metadata
from rehab_robot.bag.msgdefs import message_definition
from rehab_robot.bag.tf import TF_STATIC_TOPIC, TF_TOPIC, TF_TYPE, RateGate, add_tf, default_out_dir
from rehab_robot.bag.writer import BagWriter, mcap_path
from rehab_robot.commands import tf as tf_command
from rehab_robot.core.dh import JOINT_NAMES, ExoGeometry
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.exo9_urdf import exo9_urdf
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.tf_tree import Transform, world_poses

URDF = exo9_urdf(ExoGeometry())
LINKS = re.findall(r'<link name="([^"]+)"', URDF)
START_NS = 1_700_000_000 * 10**9     # the recorder's wall-clock log time of the first message
STAMP0_NS = 5 * 10**9               # header stamps in another clock (sim time), to tell them apart
N_STATES, STATE_PERIOD_NS = 400, 2_000_000      # 0.8 s of /joint_states at 500 Hz
BAD_INDEX = 50                                  # this one has a NaN position (and opens a 20 ms slot)


LOWER, UPPER = ExoModel(URDF).limits()


def _q(i: int) -> np.ndarray:
    """Sample i's joint positions: every joint swings through most of its range once in the bag."""
    lo, hi = LOWER, UPPER
    s = 0.5 + 0.4 * np.sin(2 * math.pi * (i / N_STATES + np.arange(len(lo)) / len(lo)))
    return lo + s * (hi - lo)


def _write_session(path: Path, *, description: bool = True, joint_states: bool = True) -> Path:
    with BagWriter(path, custom_data={'recorder': 'test'}) as w:
        specs = [graph.TASK_TARGET]
        specs += [graph.ROBOT_DESCRIPTION] if description else []
        specs += [graph.JOINT_STATES] if joint_states else []
        for spec in specs:
            w.add_topic(spec.name, spec.type_name, qos=spec.qos)
        if description:
            w.write_message(graph.ROBOT_DESCRIPTION.name, START_NS, convert.robot_description_msg(URDF))
        for i in range(N_STATES):
            log_ns = START_NS + 1_000_000 + i * STATE_PERIOD_NS
            stamp_ns = STAMP0_NS + i * STATE_PERIOD_NS
            if joint_states:
                q = _q(i)
                if i == BAD_INDEX:
                    q[2] = math.nan
                msg = convert.joint_state_msg(0.0, position=np.zeros(9))
                msg.position = q.tolist()   # bypass convert's finiteness check: a bad message on the wire
                w.write_message(graph.JOINT_STATES.name, log_ns, convert.with_stamp_ns(msg, stamp_ns))
            if i % 5 == 0:
                w.write_message(graph.TASK_TARGET.name, log_ns,
                                convert.with_stamp_ns(convert.point_msg(0.0, [0.1, 0.5, 1.2]), stamp_ns))
    return path


@pytest.fixture(scope='module')
def session(tmp_path_factory):
    return _write_session(tmp_path_factory.mktemp('tf') / 'session')


@pytest.fixture(scope='module')
def converted(session):
    return session, add_tf(session)


def _anyreader_messages(bag: Path, topic: str):
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [(t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages(connections=conns)]


def _stamp_ns(header) -> int:
    return header.stamp.sec * 10**9 + header.stamp.nanosec


def _as_transforms(msg) -> list[Transform]:
    return [Transform(parent=t.header.frame_id, child=t.child_frame_id,
                      translation=(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z),
                      rotation=(t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                                t.transform.rotation.w)) for t in msg.transforms]


def test_default_output_is_a_new_bag_beside_the_original(converted):
    session, result = converted
    assert result.out_dir == default_out_dir(session) == session.with_name('session_tf')
    assert mcap_path(result.out_dir).is_file()
    assert sorted(p.name for p in session.iterdir()) == ['metadata.yaml', 'session_0.mcap']


def test_tf_count_matches_the_rate(converted):
    session, result = converted
    tf = _anyreader_messages(result.out_dir, TF_TOPIC)
    span_s = (N_STATES - 1) * STATE_PERIOD_NS / 1e9
    assert len(tf) == result.tf_messages == math.floor(span_s * 50.0) + 1   # one per 20 ms slot
    slots = [_stamp_ns(m.transforms[0].header) // 20_000_000 for _, m in tf]
    assert slots == list(range(slots[0], slots[0] + len(tf)))


def test_tf_is_stamped_with_the_joint_state_stamp_and_logged_at_its_log_time(converted):
    _, result = converted
    for log_ns, msg in _anyreader_messages(result.out_dir, TF_TOPIC):
        i = (_stamp_ns(msg.transforms[0].header) - STAMP0_NS) // STATE_PERIOD_NS
        assert log_ns == START_NS + 1_000_000 + i * STATE_PERIOD_NS
        assert {_stamp_ns(t.header) for t in msg.transforms} == {STAMP0_NS + i * STATE_PERIOD_NS}


def test_transforms_compose_to_the_forward_kinematics_poses(converted):
    _, result = converted
    model = ExoModel(URDF)
    (_, static_msg), = _anyreader_messages(result.out_dir, TF_STATIC_TOPIC)
    static = _as_transforms(static_msg)
    for _, msg in _anyreader_messages(result.out_dir, TF_TOPIC)[::4]:
        i = (_stamp_ns(msg.transforms[0].header) - STAMP0_NS) // STATE_PERIOD_NS
        poses = world_poses([*static, *_as_transforms(msg)], graph.WORLD_FRAME)
        expected = model.frame_poses(_q(i), LINKS)
        for link in LINKS:
            np.testing.assert_allclose(poses[link], expected[link], rtol=0, atol=1e-12, err_msg=link)


def test_a_bad_joint_state_is_skipped_counted_and_its_slot_filled_by_the_next(converted):
    _, result = converted
    assert result.rejected == 1 and 'joint3' in result.first_rejection
    stamps = {_stamp_ns(m.transforms[0].header) for _, m in _anyreader_messages(result.out_dir, TF_TOPIC)}
    bad = STAMP0_NS + BAD_INDEX * STATE_PERIOD_NS
    assert bad not in stamps and bad + STATE_PERIOD_NS in stamps


def test_tf_static_is_one_message_at_the_start_with_every_fixed_joint(converted):
    _, result = converted
    (log_ns, msg), = _anyreader_messages(result.out_dir, TF_STATIC_TOPIC)
    fixed = re.findall(r'<joint name="[^"]+" type="fixed">\s*<parent link="([^"]+)"/>\s*<child link="([^"]+)"/>', URDF)
    assert log_ns == START_NS
    assert sorted((t.header.frame_id, t.child_frame_id) for t in msg.transforms) == sorted(fixed)


def test_every_original_message_is_copied_byte_for_byte(converted):
    session, result = converted
    def raw(bag):
        with open(mcap_path(bag), 'rb') as f:
            return [(c.topic, m.log_time, m.data) for _, c, m in make_reader(f).iter_messages(log_time_order=True)
                    if c.topic not in (TF_TOPIC, TF_STATIC_TOPIC)]
    assert raw(result.out_dir) == raw(session)
    assert result.copied == {graph.TASK_TARGET.name: N_STATES // 5, graph.ROBOT_DESCRIPTION.name: 1,
                             graph.JOINT_STATES.name: N_STATES}


def test_mcap_reader_decodes_tf_with_the_embedded_definition(converted):
    _, result = converted
    with open(mcap_path(result.out_dir), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        schemas = {s.name: s for s in reader.get_summary().schemas.values()}
        decoded = [(c.topic, m) for _, c, _, m in reader.iter_decoded_messages(topics=[TF_STATIC_TOPIC, TF_TOPIC])]
    assert schemas[TF_TYPE].encoding == 'ros2msg'
    assert schemas[TF_TYPE].data.decode() == message_definition(TF_TYPE).text
    assert schemas[TF_TYPE].data.decode().startswith('geometry_msgs/TransformStamped[] transforms\n' + '=' * 80)
    assert {t for t, _ in decoded} == {TF_STATIC_TOPIC, TF_TOPIC}
    assert all(len(m.transforms) == len(JOINT_NAMES) for t, m in decoded if t == TF_TOPIC)


def test_metadata_offers_tf_static_latched_and_counts_the_new_topics(converted):
    _, result = converted
    meta = read_metadata(result.out_dir)
    topics = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    static = topics[TF_STATIC_TOPIC]['topic_metadata']
    assert static['offered_qos_profiles'][0]['durability'] == 'transient_local'
    assert static['offered_qos_profiles'][0]['depth'] == 1
    assert static['type'] == TF_TYPE
    assert static['type_description_hash'] == get_typestore(Stores.ROS2_JAZZY).hash_rihs01(TF_TYPE)
    assert topics[TF_TOPIC]['message_count'] == result.tf_messages
    assert topics[graph.ROBOT_DESCRIPTION.name]['topic_metadata']['offered_qos_profiles'][0]['durability'] == \
        'transient_local'
    assert meta['message_count'] == sum(result.copied.values()) + result.tf_messages + 1
    assert meta['relative_file_paths'] == ['session_tf_0.mcap']
    assert meta['custom_data']['recorder'] == 'test'


def test_rate_decimates_to_the_requested_rate(session, tmp_path):
    result = add_tf(session, tmp_path / 'ten', rate_hz=10.0)
    assert result.tf_messages == 8     # 0.8 s in 100 ms slots
    full = add_tf(session, tmp_path / 'all', rate_hz=1000.0)
    assert full.tf_messages == N_STATES - 1     # every sample but the bad one


def _args(bag, **kw):
    return argparse.Namespace(bag=str(bag), rate=kw.get('rate', 50.0), out=kw.get('out'))


@pytest.mark.parametrize('missing, says', [
    (dict(description=False), 'no /robot_description'),
    (dict(joint_states=False), 'no /joint_states'),
    (dict(description=False, joint_states=False), 'no /robot_description and no /joint_states'),
])
def test_command_exits_2_naming_the_missing_topic(tmp_path, capsys, missing, says):
    bag = _write_session(tmp_path / 'partial', **missing)
    assert tf_command.run(_args(bag)) == 2
    assert says in capsys.readouterr().err
    assert not default_out_dir(bag).exists()


def test_command_refuses_to_overwrite_and_to_read_a_non_bag(converted, tmp_path, capsys):
    session, result = converted
    assert tf_command.run(_args(session, out=str(result.out_dir))) == 2
    assert 'exists already' in capsys.readouterr().err
    assert tf_command.run(_args(tmp_path)) == 2
    assert 'not a bag' in capsys.readouterr().err


def test_command_refuses_a_bag_that_has_tf_already(converted, tmp_path, capsys):
    _, result = converted
    assert tf_command.run(_args(result.out_dir, out=str(tmp_path / 'again'))) == 2
    assert re.search(f'has ({TF_TOPIC}|{TF_STATIC_TOPIC}) already', capsys.readouterr().err)
    assert not (tmp_path / 'again').exists()


def test_command_writes_the_bag_and_prints_what_it_wrote(session, tmp_path, capsys):
    out = tmp_path / 'cli'
    assert tf_command.run(_args(session, out=str(out))) == 0
    text = capsys.readouterr().out
    assert f'{TF_TOPIC}: 40 messages from {N_STATES}' in text and 'skipped 1 bad' in text
    assert mcap_path(out).is_file()


def test_rate_option_rejects_zero_negative_and_nan():
    parser = argparse.ArgumentParser()
    tf_command.add_arguments(parser)
    assert parser.parse_args(['b']).rate == 50.0
    for bad in ('0', '-5', 'nan', 'fast', '1e9'):
        with pytest.raises(SystemExit):
            parser.parse_args(['b', '--rate', bad])


def test_rate_gate_passes_the_first_stamp_of_each_slot():
    gate = RateGate(50.0)
    passed = []
    for stamp in range(0, 100_000_000, 2_000_000):
        if gate.due(stamp):
            gate.take(stamp)
            passed.append(stamp)
    assert passed == list(range(0, 100_000_000, 20_000_000))
    with pytest.raises(InvalidInput):
        RateGate(0.0)
    with pytest.raises(InvalidInput):
        RateGate(math.nan)


def test_header_stamp_is_read_from_the_bytes_as_rosbags_decodes_it():
    from rehab_robot.convert import header_stamp_ns   # what the /tf derivation picks samples by
    from rehab_robot.bag.writer import serialize
    store = get_typestore(Stores.ROS2_JAZZY)
    for ns in (0, 1, 1_700_000_000_123_456_789, 2_147_483_647_000_000_000):
        msg = convert.with_stamp_ns(convert.joint_state_msg(0.0, position=np.zeros(9)), ns)
        raw = serialize(graph.JOINT_STATES.type_name, msg)
        assert header_stamp_ns(raw) == ns == _stamp_ns(store.deserialize_cdr(raw, graph.JOINT_STATES.type_name).header)
        big = store.serialize_cdr(store.deserialize_cdr(raw, graph.JOINT_STATES.type_name),
                                  graph.JOINT_STATES.type_name, little_endian=False)
        assert header_stamp_ns(bytes(big)) == ns


def test_a_robot_description_that_is_no_urdf_exits_2_saying_so(tmp_path, capsys):
    bag = tmp_path / 'bad_urdf'
    with BagWriter(bag) as w:
        for spec in (graph.ROBOT_DESCRIPTION, graph.JOINT_STATES):
            w.add_topic(spec.name, spec.type_name, qos=spec.qos)
        w.write_message(graph.ROBOT_DESCRIPTION.name, START_NS, convert.robot_description_msg('<robot><joint'))
        w.write_message(graph.JOINT_STATES.name, START_NS, convert.joint_state_msg(1.0, position=np.zeros(9)))
    assert tf_command.run(_args(bag)) == 2
    assert 'no usable URDF' in capsys.readouterr().err
    assert not default_out_dir(bag).exists()
