"""The sample sessions in bags/samples (recorded by `rehab-robot session`) read, report and replay."""
import json
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from rehab_robot import graph
from rehab_robot.cli import main
from rehab_robot.testing import TestGraph

SAMPLES = Path(__file__).resolve().parent.parent / 'bags' / 'samples'
BAGS = {'passive': SAMPLES / 'passive_circle', 'active': SAMPLES / 'active_circle'}
#: What a session must hold for the report and for replay to work.
NEEDED = ('/joint_states', '/emg/raw', '/emg/trigger', '/force/raw', '/force/interaction_torque', '/human/arm_pose',
          '/task/target', '/task/status', '/robot/joint_targets', '/joint_commands', '/controller/status',
          '/robot_description', '/sim/human_pose', *(t.name for t in graph.FORCE_SENSOR_TOPICS))


@pytest.mark.parametrize('mode', sorted(BAGS))
def test_sample_session_reads_back_with_rosbags_and_holds_every_stream(mode):
    with AnyReader([BAGS[mode]]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    missing = [t for t in NEEDED if not counts.get(t)]
    assert not missing, f'{mode} sample lacks {missing}'
    assert counts['/joint_states'] > 5000   # 13 s at 500 Hz, nothing dropped wholesale


def test_report_on_the_samples_scores_passive_tracking_better_than_active(tmp_path, capsys):
    assert main(['report', str(BAGS['passive']), str(BAGS['active']), '-o', str(tmp_path), '-q']) == 0
    passive = json.loads((tmp_path / 'passive_circle' / 'metrics.json').read_text())
    active = json.loads((tmp_path / 'active_circle' / 'metrics.json').read_text())
    assert passive['path_error']['rms_mm'] < 3.5            # the passive session's RMS as recorded: 3.3 mm
    assert active['path_error']['rms_mm'] > 3 * passive['path_error']['rms_mm']
    for name in ('trajectory.png', 'arm_angles.png', 'emg.png', 'forces.png'):
        assert (tmp_path / 'passive_circle' / name).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert (tmp_path / 'progress.csv').read_text().count('\n') >= 3


def test_replaying_the_passive_sample_reproduces_its_joint_trajectory(tmp_path):
    with AnyReader([BAGS['passive']]) as reader:
        conns = [c for c in reader.connections if c.topic == '/joint_states']
        recorded = [tuple(reader.deserialize(raw, c.msgtype).position) for c, _, raw in reader.messages(conns)]
    g = TestGraph(workdir=tmp_path)
    try:
        got = g.collect('/joint_states', graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.qos.to_rclpy(depth=10000))
        g.start('rehab_robot.nodes.bag_player', params={'bag': str(BAGS['passive']), 'topics': ['/joint_states'],
                                                        'rate': 4.0, 'wait_for_subscribers': True})
        g.wait_for(lambda: len(got) >= len(recorded), timeout=120.0, what='the replayed /joint_states')
        g.wait_for(lambda: not g.processes[0].running(), timeout=10.0, what='the player to finish')
        assert g.processes[0].popen.returncode == 0
    finally:
        g.close()
    assert [tuple(m.position) for m, _ in got] == recorded
