"""BagWriter: rosbag2-compatible MCAP that rosbags and the mcap readers both open; crash-safe layout."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from rehab_robot import convert, graph
from rehab_robot.bag.metadata import read_metadata
from rehab_robot.bag.reader import bag_topics, read_messages
from rehab_robot.bag.writer import BagWriter, WriterOptions, mcap_path
from rehab_robot.core.errors import InvalidInput

RNG = np.random.default_rng(3)
CHANNELS = tuple(f'ch{i}' for i in range(8))


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def _write_session(bag_dir, n=50, **kwargs):
    """n joint states, n EMG blocks, one URDF; returns what was written per topic."""
    written = {'/joint_states': [], '/emg/raw': [], '/robot_description': []}
    with BagWriter(bag_dir, **kwargs) as w:
        for spec in (graph.JOINT_STATES, graph.EMG_RAW, graph.ROBOT_DESCRIPTION):
            w.add_topic(spec.name, spec.type_name, qos=spec.qos)
        w.write_message('/robot_description', 10**9, graph.ROBOT_DESCRIPTION.msg_class()(data='<robot/>'))
        written['/robot_description'].append('<robot/>')
        for i in range(n):
            q = RNG.normal(size=9)
            w.write_message('/joint_states', 10**9 + i * 2_000_000, convert.joint_state_msg(1 + i * 0.002, position=q))
            written['/joint_states'].append(q)
            block = RNG.normal(size=(20, 8))
            w.write_message('/emg/raw', 10**9 + i * 2_000_000 + 1, convert.block_msg(convert.SampleBlock(
                t0_ns=10**9 + i * 10_000_000, dt_ns=500_000, channels=CHANNELS, data=block)))
            written['/emg/raw'].append(block)
    return written


def test_round_trip_through_rosbags_returns_every_message_in_order(tmp_path):
    written = _write_session(tmp_path / 'bag')
    got = {topic: [] for topic in written}
    stamps = []
    for m in read_messages(tmp_path / 'bag'):
        got[m.topic].append(m.message)
        stamps.append(m.timestamp_ns)
    assert stamps == sorted(stamps)
    assert [m.data for m in got['/robot_description']] == written['/robot_description']
    for msg, q in zip(got['/joint_states'], written['/joint_states'], strict=True):
        np.testing.assert_array_equal(msg.position, q)
        assert list(msg.name) == list(convert.JOINT_NAMES)
    for msg, block in zip(got['/emg/raw'], written['/emg/raw'], strict=True):
        np.testing.assert_array_equal(np.asarray(msg.data).reshape(20, 8), block)
        assert msg.layout.dim[1].label == 'channels ' + ','.join(CHANNELS)


def test_mcap_reader_decodes_it_with_the_embedded_definitions(tmp_path):
    written = _write_session(tmp_path / 'bag', n=10)
    with open(mcap_path(tmp_path / 'bag'), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        assert {c.message_encoding for c in summary.channels.values()} == {'cdr'}
        positions = [np.asarray(decoded.position) for _, ch, _, decoded in reader.iter_decoded_messages(
            topics=['/joint_states'])]
    np.testing.assert_array_equal(np.array(positions), np.array(written['/joint_states']))


def test_schema_text_is_the_full_installed_definition(tmp_path):
    _write_session(tmp_path / 'bag', n=1)
    with open(mcap_path(tmp_path / 'bag'), 'rb') as f:
        schemas = {s.name: s.data.decode() for s in make_reader(f).get_summary().schemas.values()}
    text = schemas['sensor_msgs/msg/JointState']
    assert text.startswith('# This is a message that holds data')   # comments kept, as rosbag2 does
    assert 'MSG: std_msgs/Header' in text and 'MSG: builtin_interfaces/Time' in text


def test_type_hashes_match_rosbags_jazzy_typestore(tmp_path):
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    _write_session(tmp_path / 'bag', n=1)
    meta = read_metadata(tmp_path / 'bag')
    for t in meta['topics_with_message_count']:
        tm = t['topic_metadata']
        assert tm['type_description_hash'] == store.hash_rihs01(tm['type'])


def test_metadata_yaml_counts_and_span_match_the_file(tmp_path):
    _write_session(tmp_path / 'bag', n=30)
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    counts = {t['topic_metadata']['name']: t['message_count'] for t in meta['topics_with_message_count']}
    assert counts == {t.name: t.count for t in bag_topics(tmp_path / 'bag')}
    assert counts == {'/joint_states': 30, '/emg/raw': 30, '/robot_description': 1}
    assert meta['starting_time']['nanoseconds_since_epoch'] == 10**9
    assert meta['duration']['nanoseconds'] == 29 * 2_000_000 + 1
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles'][0]
           for t in meta['topics_with_message_count']}
    assert qos['/robot_description']['durability'] == 'transient_local'


def test_metadata_is_written_at_open_and_after_each_flush(tmp_path):
    clock = FakeClock()
    w = BagWriter(tmp_path / 'bag', options=WriterOptions(flush_period_s=0.5), clock=clock)
    assert read_metadata(tmp_path / 'bag')['message_count'] == 0
    w.add_topic('/task/target', graph.TASK_TARGET.type_name, qos=graph.TASK_TARGET.qos)
    w.write_message('/task/target', 5, convert.point_msg(0.0, [0, 0, 0]))
    assert read_metadata(tmp_path / 'bag')['message_count'] == 0    # not flushed yet
    clock.t = 0.6
    w.write_message('/task/target', 6, convert.point_msg(0.0, [0, 0, 0]))
    assert read_metadata(tmp_path / 'bag')['message_count'] == 2
    w.close()


def test_flushed_data_is_on_disk_before_close(tmp_path):
    """What the periodic flush wrote is readable by a streaming reader while the writer is still open."""
    from mcap.stream_reader import StreamReader
    from mcap.records import Message
    clock = FakeClock()
    w = BagWriter(tmp_path / 'bag', options=WriterOptions(flush_period_s=0.5), clock=clock)
    w.add_topic('/task/target', graph.TASK_TARGET.type_name, qos=graph.TASK_TARGET.qos)
    for i in range(10):
        w.write_message('/task/target', i, convert.point_msg(0.0, [i, 0, 0]))
    clock.t = 1.0
    assert w.flush_if_due()
    with open(w.path, 'rb') as f:
        n = 0
        try:
            for rec in StreamReader(f).records:
                n += isinstance(rec, Message)
        except Exception:  # noqa: BLE001 - the file has no end yet
            pass
    assert n == 10
    w.close()


def test_existing_bag_is_never_overwritten(tmp_path):
    _write_session(tmp_path / 'bag', n=1)
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / 'bag')


def test_unregistered_topic_and_duplicate_registration_are_refused(tmp_path):
    with BagWriter(tmp_path / 'bag') as w:
        w.add_topic('/joint_states', graph.JOINT_STATES.type_name)
        with pytest.raises(InvalidInput):
            w.add_topic('/joint_states', graph.JOINT_STATES.type_name)
        with pytest.raises(InvalidInput):
            w.write('/nope', 0, b'\x00\x01\x00\x00')


@pytest.mark.parametrize('kwargs', [dict(chunk_bytes=10), dict(flush_period_s=float('nan')),
                                    dict(compression='lz77')])
def test_bad_writer_options_are_refused(kwargs):
    with pytest.raises(InvalidInput):
        WriterOptions(**kwargs)


def test_uncompressed_bag_reads_the_same(tmp_path):
    written = _write_session(tmp_path / 'bag', n=5, options=WriterOptions(compression='none'))
    positions = [m.message.position for m in read_messages(tmp_path / 'bag', topics=['/joint_states'])]
    np.testing.assert_array_equal(np.array(positions), np.array(written['/joint_states']))


def test_every_contract_type_serializes_to_bytes_rclpy_reads_back(tmp_path):
    """serialize() handles every field kind of the contract's types (byte, nested arrays, strings)."""
    from rclpy.serialization import deserialize_message
    from rehab_robot.bag.writer import serialize
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    msgs = {
        graph.CONTROLLER_STATUS: convert.controller_status_msg(1.0, level=2, mode='passive', armed=False,
                                                               stop_reason='force'),
        graph.HUMAN_ARM_POSE: convert.arm_pose_msg(1.0, [1, 2, 3], [4, 5, 6], [7, 8, 9]),
        graph.EMG_TRIGGER: convert.trigger_msg(1.0, ('a', 'b'), np.array([True, False]), [1.5, 0.2]),
        graph.CLOCK: convert.clock_msg(3.25),
    }
    for spec, msg in msgs.items():
        data = serialize(spec.type_name, msg)
        assert deserialize_message(data, spec.msg_class()) == msg, spec.name
        store.deserialize_cdr(data, spec.type_name)      # exact size: rosbags accepts it
