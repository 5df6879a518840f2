"""`rehab-robot report`: synthetic session bags (real serialised contract messages) with known answers.

The synthetic session (10 s): rest until 1 s ('waiting'), then the wrist draws the 24 cm circle at
constant speed, 2 laps of 4 s (+ 0.05 s), 'done' at 9.1 s. /sim/human_pose and /task/target at 100 Hz,
/joint_states at 500 Hz from the IK of the same arm poses, /emg/trigger toggling at known times,
/controller/status at 10 Hz with one protective stop, envelopes, forces and torques.
"""
from __future__ import annotations

import json
import math
import struct
import zlib

import numpy as np
import pytest

from rehab_robot import convert, graph
from rehab_robot.bag.writer import BagWriter, WriterOptions, mcap_path
from rehab_robot.cli import main
from rehab_robot.config import geometry_for_patient, load_patient
from rehab_robot.core import human_arm
from rehab_robot.core.exo9_urdf import exo9_urdf
from rehab_robot.core.ik import IkSolver

EPOCH_NS = 1_700_000_000 * 10**9      # a wall-clock start, as a realtime recorder would log
PATIENT = load_patient()
ARM = human_arm.HumanArm.from_patient(PATIENT)
CENTRE = np.asarray(PATIENT.shoulder_position) + [0.0, 0.45, 0.0]   # CircleTask defaults
R = 0.12
START, PERIOD, MOTION_END, DONE, END = 1.0, 4.0, 9.05, 9.1, 10.0
MOVEMENTS = ('shoulder_flexion', 'elbow_flexion')
TRIGGERS = {'shoulder_flexion': [(0.7, 1.5), (5.0, 6.5)], 'elbow_flexion': [(4.0, 4.5)]}
STOP_AT, REARM_AT = 6.0, 6.5
STOP_REASON = 'joint speed: joint3 2.1 rad/s > 2.0'


def _phase(t):
    return 2 * math.pi / PERIOD * np.clip(t - START, 0.0, MOTION_END - START)


def _wrist(t, extra_radius=0.0, tremor=0.0):
    """Wrist on the circle (clockwise from the top, as CircleTask); radius R + extra_radius(t) [m]."""
    phi = _phase(t)
    r = R + (extra_radius(t) if callable(extra_radius) else extra_radius)
    w = CENTRE + np.column_stack([r * np.sin(phi), np.zeros_like(t), r * np.cos(phi)])
    if tremor:
        w[:, 1] += tremor * np.sin(2 * math.pi * 6.0 * t) * (t > START)   # 6 Hz tremor in depth
    return w


def _arm(W):
    E = np.array([human_arm.inverse(ARM, w).elbow for w in W])
    return np.broadcast_to(np.asarray(ARM.shoulder), W.shape), E, W


def _on(movement, t):
    return any(a <= t + 1e-9 < b for a, b in TRIGGERS[movement])


def write_session(path, *, extra_radius=0.0, tremor=0.0, mode='active', with_sim=True, chunk_bytes=256 * 1024,
                  start_ns=EPOCH_NS, joint_rate=100):
    """A synthetic session bag at ``path`` (see the module docstring); returns its directory.
    /joint_states at ``joint_rate`` [Hz] (the graph's 500 Hz only where it matters: writing is the slow part)."""
    t100 = np.round(np.arange(0, END + 1e-9, 0.01), 6)
    t500 = np.round(np.arange(0, END + 1e-9, 1.0 / joint_rate), 6)
    S, E, W = _arm(_wrist(t100, extra_radius, tremor))
    target = _wrist(t100)
    St, Et, Wt = _arm(target)
    geometry = geometry_for_patient(PATIENT)
    q = IkSolver.for_patient(geometry, PATIENT).solve_batch(*_arm(_wrist(t500, extra_radius, tremor))).q
    topics = [graph.JOINT_STATES, graph.TASK_TARGET, graph.TASK_STATUS, graph.EMG_TRIGGER, graph.EMG_ENVELOPE,
              graph.EMG_STATUS, graph.CONTROLLER_STATUS, graph.HUMAN_ARM_POSE, graph.ROBOT_DESCRIPTION,
              graph.FORCE_SENSOR_TOPICS[0], graph.FORCE_INTERACTION_TORQUE, graph.JOINT_COMMANDS]
    if with_sim:
        topics.append(graph.SIM_HUMAN_POSE)
    messages = []   # (t [s], topic, message)
    for i, t in enumerate(t500):
        messages.append((t, '/joint_states', convert.joint_state_msg(t, position=q[i])))
    for i, t in enumerate(t100):
        if with_sim:
            messages.append((t, '/sim/human_pose', convert.arm_pose_msg(t, S[i], E[i], W[i])))
        messages.append((t, '/human/arm_pose', convert.arm_pose_msg(t, St[i], Et[i], Wt[i])))
        messages.append((t, '/task/target', convert.point_msg(t, target[i])))
        on = np.array([_on(m, t) for m in MOVEMENTS])
        messages.append((t, '/emg/trigger', convert.trigger_msg(t, MOVEMENTS, on, np.where(on, 1.5, 0.3))))
        env = np.where(on, 40.0, 5.0)
        block = convert.SampleBlock(t0_ns=start_ns + round(t * 1e9), dt_ns=10_000_000,
                                    channels=('deltoid_anterior', 'biceps'), data=env[None, :])
        messages.append((t, '/emg/envelope', convert.block_msg(block)))
        f = 5.0 + 3.0 * math.sin(t)
        messages.append((t, '/force/upper_arm_flexion',
                         convert.wrench_msg(t, [f, 0.0, 1.0], [0.0, 0.0, 0.0], frame_id='upper_arm_cuff')))
        messages.append((t, '/force/interaction_torque', convert.joint_command_msg(t, np.full(9, 0.1 * f))))
        messages.append((t, '/joint_commands', convert.joint_command_msg(t, np.linspace(-2.0, 2.0, 9))))
        if i % 10 == 0:
            stopped = STOP_AT <= t < REARM_AT
            messages.append((t, '/controller/status', convert.controller_status_msg(
                t, level=2 if stopped else 0, mode='hold' if t < START else mode, armed=not stopped,
                stop_reason=STOP_REASON if stopped else '', message='protective stop' if stopped else 'ok')))
    for t, text in ((0.0, 'waiting'), (START, 'running lap 1/2'), (START + PERIOD, 'running lap 2/2'), (DONE, 'done')):
        messages.append((t, '/task/status', convert.task_status_msg(text)))
    messages.append((0.0, '/emg/status', convert.status_msg(0.0, name='emg_preprocessor', level=0, message='ok',
                                                            values={'thresholds_uV': 'deltoid_anterior=20,biceps=25'})))
    messages.append((0.0, '/robot_description', convert.robot_description_msg(exo9_urdf(geometry))))
    messages.sort(key=lambda m: m[0])
    with BagWriter(path, options=WriterOptions(chunk_bytes=chunk_bytes),
                   custom_data={'started_utc': _iso(start_ns)}) as w:
        for spec in topics:
            w.add_topic(spec.name, spec.type_name, qos=spec.qos)
        for t, topic, msg in messages:
            if hasattr(msg, 'header'):
                convert.with_stamp_ns(msg, start_ns + round(t * 1e9))
            w.write_message(topic, start_ns + round(t * 1e9), msg)
    return path


def _iso(ns):
    from datetime import datetime, timezone
    return datetime.fromtimestamp(ns / 1e9, timezone.utc).isoformat()


def _png_size(path):
    """(width, height) of a PNG, checking its signature and IHDR CRC."""
    data = path.read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n', f'{path} is not a PNG'
    length, kind = struct.unpack('>I4s', data[8:16])
    assert kind == b'IHDR' and zlib.crc32(data[12:16 + length]) == struct.unpack('>I', data[16 + length:20 + length])[0]
    return struct.unpack('>II', data[16:24])


@pytest.fixture(scope='module')
def perfect(tmp_path_factory):
    """A perfectly drawn session and its report."""
    bag = write_session(tmp_path_factory.mktemp('perfect') / 'session_active')
    assert main(['report', str(bag), '-q']) == 0
    return bag, json.loads((bag / 'report' / 'metrics.json').read_text())


def test_perfect_circle_has_zero_path_error_and_is_round(perfect):
    _, m = perfect
    assert m['wrist_source'] == '/sim/human_pose'
    assert m['path_error']['rms_mm'] == pytest.approx(0.0, abs=1e-6)
    assert m['path_error']['laps'] == 2 and len(m['path_error']['per_lap_rms_mm']) == 2
    assert m['circularity']['mean'] == pytest.approx(1.0, abs=1e-3)
    assert m['analysis_window'] == {'start_s': START, 'end_s': DONE, 'source': 'task running phase (/task/status)'}
    assert m['read']['complete'] is True and m['missing'] == {}


def test_wrist_speed_is_the_circle_speed(perfect):
    _, m = perfect
    v = R * 2 * math.pi / PERIOD * 1e3
    assert m['wrist_speed']['mean_mm_s'] == pytest.approx(v, rel=0.02)
    assert m['wrist_speed']['peak_mm_s'] == pytest.approx(v, rel=0.01)
    assert m['smoothness']['sparc'] < 0 and m['smoothness']['log_dimensionless_jerk'] < 0


def test_triggers_time_triggered_and_onset_latency(perfect):
    _, m = perfect
    per = m['emg_triggers']['per_movement']
    assert per['shoulder_flexion'] == {'triggers': 2, 'time_triggered_s': pytest.approx(0.8 + 1.5, abs=1e-6)}
    assert per['elbow_flexion'] == {'triggers': 1, 'time_triggered_s': pytest.approx(0.5, abs=1e-6)}
    assert m['emg_triggers']['any']['triggers'] == 3
    lat = m['onset_latency']
    # the 0.7 s trigger finds the wrist at rest; it starts at 1.0 s (the speed crosses 20 mm/s within
    # one 10 ms sample); the two later ones find it already moving
    assert (lat['measured'], lat['already_moving'], lat['no_onset']) == (1, 2, 0)
    assert lat['latencies_ms'][0] == pytest.approx(300.0, abs=10.0)


def test_modes_and_the_protective_stop(perfect):
    _, m = perfect
    assert m['modes']['seconds'] == {'active': pytest.approx(END - START, abs=1e-6), 'hold': pytest.approx(START)}
    assert m['modes']['armed_s'] == pytest.approx(END - (REARM_AT - STOP_AT), abs=1e-6)
    assert m['protective_stops'] == {'count': 1, 'stops': [
        {'t_s': STOP_AT, 'reason': STOP_REASON, 'mode': 'active', 'duration_s': pytest.approx(REARM_AT - STOP_AT)}]}


def test_range_of_motion_matches_the_arm_angles_of_the_poses(perfect):
    from rehab_robot.core.arm_rom import arm_angle_series
    _, m = perfect
    t = np.arange(START, DONE + 1e-9, 0.01)
    want = arm_angle_series(*_arm(_wrist(t)))
    for name in ('plane', 'elevation', 'rotation', 'flexion'):
        assert m['range_of_motion'][name]['span_deg'] == pytest.approx(np.degrees(np.ptp(want[name])), abs=0.05)
        assert m['range_of_motion'][name]['min_deg'] == pytest.approx(np.degrees(want[name].min()), abs=0.05)
    assert m['range_of_motion']['elevation']['span_deg'] > 20.0   # the circle's 24 cm seen from the shoulder


def test_every_figure_is_a_sensible_png(perfect):
    bag, m = perfect
    for name in ('trajectory', 'arm_angles', 'emg', 'forces', 'trials'):
        assert m['figures'][f'{name}.png'] == 'written'
        width, height = _png_size(bag / 'report' / f'{name}.png')
        assert 400 <= width <= 2500 and 300 <= height <= 2500, (name, width, height)


def test_circle_one_centimetre_too_large_has_ten_millimetre_error(tmp_path):
    bag = write_session(tmp_path / 'large', extra_radius=0.01)
    assert main(['report', str(bag), '-o', str(tmp_path / 'out'), '-q']) == 0
    m = json.loads((tmp_path / 'out' / 'metrics.json').read_text())
    assert m['path_error']['rms_mm'] == pytest.approx(10.0, abs=1e-6)
    assert m['path_error']['max_mm'] == pytest.approx(10.0, abs=1e-6)
    assert [e['rms_mm'] for e in m['trials']['per_trial']] == pytest.approx([10.0, 10.0], abs=1e-3)


def test_without_ground_truth_the_wrist_comes_from_robot_fk(tmp_path):
    bag = write_session(tmp_path / 'fk', with_sim=False, extra_radius=0.01, joint_rate=500)
    assert main(['report', str(bag), '-q']) == 0
    m = json.loads((bag / 'report' / 'metrics.json').read_text())
    assert m['wrist_source'] == 'robot FK of /joint_states'
    assert m['path_error']['rms_mm'] == pytest.approx(10.0, abs=1e-3)
    assert m['range_of_motion']['source'] == 'robot FK of /joint_states'


def test_several_sessions_give_a_progress_table_in_start_time_order(tmp_path, capsys):
    # given out of order: the later (better, active, improving) session first
    later = write_session(tmp_path / 'b_active', mode='active', start_ns=EPOCH_NS + 86_400 * 10**9,
                          extra_radius=lambda t: np.where(t < START + PERIOD, 0.004, 0.002))
    earlier = write_session(tmp_path / 'a_passive', mode='passive', tremor=0.004)
    out = tmp_path / 'report'
    assert main(['report', str(later), str(earlier), '-o', str(out), '-q']) == 0
    rows = (out / 'progress.csv').read_text().splitlines()
    assert rows[0].startswith('session,started_utc') and len(rows) == 3
    assert rows[1].startswith('a_passive,') and rows[2].startswith('b_active,')
    first, second = (json.loads((out / n / 'metrics.json').read_text()) for n in ('a_passive', 'b_active'))
    # a 4 mm depth tremor: RMS path error 4/√2 mm, and less smooth by both measures
    assert first['path_error']['rms_mm'] == pytest.approx(4.0 / math.sqrt(2.0), rel=0.01)
    assert second['smoothness']['sparc'] > first['smoothness']['sparc']
    assert second['smoothness']['log_dimensionless_jerk'] > first['smoothness']['log_dimensionless_jerk'] + 1.0
    assert second['trials']['progression']['reduction_percent'] == pytest.approx(50.0, abs=0.1)
    md = (out / 'progress.md').read_text()
    assert '| a_passive |' in md and '| passive |' in md and '| active |' in md
    for name in ('progress.png', 'trajectories.png'):
        width, _ = _png_size(out / name)
        assert width >= 600
    assert 'progress: ' in capsys.readouterr().out


def test_truncated_bag_gives_a_partial_report_that_says_so(tmp_path, capsys):
    bag = write_session(tmp_path / 'cut', chunk_bytes=16 * 1024)
    mcap = mcap_path(bag)
    data = mcap.read_bytes()
    mcap.write_bytes(data[:int(len(data) * 0.6)])
    (bag / 'metadata.yaml').unlink()
    assert main(['report', str(bag), '-q']) == 0
    m = json.loads((bag / 'report' / 'metrics.json').read_text())
    assert m['read']['truncated'] is True and 'TRUNCATED' in m['read']['note']
    assert 1.0 < m['duration_s'] < END
    assert m['path_error'] is not None and m['path_error']['rms_mm'] == pytest.approx(0.0, abs=1e-6)
    assert 'PARTIAL' in capsys.readouterr().out
    assert mcap.read_bytes() == data[:int(len(data) * 0.6)]            # the recording is left untouched


def test_missing_topics_null_their_metrics_with_a_reason_and_reading_shows_progress(tmp_path, capsys):
    bag = tmp_path / 'only_target'
    with BagWriter(bag) as w:
        w.add_topic('/task/target', graph.TASK_TARGET.type_name, qos=graph.TASK_TARGET.qos)
        for i in range(50):
            w.write_message('/task/target', EPOCH_NS + i * 10**7, convert.point_msg(1.7e9 + i * 0.01, [0.0, 0.5, 1.0]))
    assert main(['report', str(bag)]) == 0
    err = capsys.readouterr().err
    assert '[report] only_target [' in err and '100.0 %' in err
    m = json.loads((bag / 'report' / 'metrics.json').read_text())
    for key in ('path_error', 'smoothness', 'range_of_motion', 'emg_triggers', 'modes', 'protective_stops'):
        assert m[key] is None and m['missing'][key], key
    assert '/sim/human_pose' in m['missing']['path_error']
    assert '/emg/trigger' in m['missing']['emg_triggers']
    assert m['figures']['trajectory.png'].startswith('skipped')


def test_a_path_that_is_not_a_bag_exits_2_naming_the_problem(tmp_path, capsys):
    (tmp_path / 'notes.txt').write_text('hello')
    assert main(['report', str(tmp_path / 'notes.txt')]) == 2
    assert 'is not a bag' in capsys.readouterr().err
    assert main(['report', str(tmp_path)]) == 2
    assert 'holds no .mcap file' in capsys.readouterr().err
    assert main(['report', str(tmp_path / 'nowhere')]) == 2
    assert 'no such file' in capsys.readouterr().err
    (tmp_path / 'junk.mcap').write_bytes(b'not an mcap file at all')
    assert main(['report', str(tmp_path / 'junk.mcap')]) == 2
    assert 'not a readable MCAP bag' in capsys.readouterr().err


def test_a_bag_without_contract_topics_is_not_a_session(tmp_path, capsys):
    bag = tmp_path / 'other'
    with BagWriter(bag) as w:
        w.add_topic('/chatter', 'std_msgs/msg/String', qos=graph.EVENT_QOS)
        w.write_message('/chatter', EPOCH_NS, convert.task_status_msg('waiting'))
    assert main(['report', str(bag)]) == 2
    err = capsys.readouterr().err
    assert 'is not a rehab_robot session' in err and '/chatter' in err


def test_reach_trials_give_the_fel_style_progression_and_no_circle_metrics(tmp_path):
    from rehab_robot.core.reach_task import ReachTask, wrist_target
    task, hold = ReachTask(period=2.0, laps=3), 0.5
    t = np.round(np.arange(0.0, hold + task.duration + 0.5 + 1e-9, 0.01), 6)
    tt = np.clip(t - hold, 0.0, task.duration)
    target, _ = wrist_target(task, ARM.shoulder, tt)
    trial = np.clip(np.floor(tt / task.period).astype(int) + 1, 1, task.laps)
    S, E, W = _arm(target + np.outer(0.012 / trial, [0.0, 0.0, 1.0]))     # 12, 6, 4 mm above the target
    bag = tmp_path / 'reach'
    with BagWriter(bag) as w:
        for spec in (graph.SIM_HUMAN_POSE, graph.TASK_TARGET, graph.TASK_STATUS):
            w.add_topic(spec.name, spec.type_name, qos=spec.qos)
        status = [(0.0, 'waiting')] + [(hold + k * task.period, f'running trial {k + 1}/3') for k in range(3)]
        for ts, text in status + [(hold + task.duration, 'done')]:
            w.write_message('/task/status', EPOCH_NS + round(ts * 1e9), _string(text))   # 'trial': not core's form
        for i, ti in enumerate(t):
            ns = EPOCH_NS + round(ti * 1e9)
            w.write_message('/sim/human_pose', ns, convert.with_stamp_ns(convert.arm_pose_msg(ti, S[i], E[i], W[i]), ns))
            w.write_message('/task/target', ns, convert.with_stamp_ns(convert.point_msg(ti, target[i]), ns))
    assert main(['report', str(bag), '-q']) == 0
    m = json.loads((bag / 'report' / 'metrics.json').read_text())
    assert [e['rms_mm'] for e in m['trials']['per_trial']] == pytest.approx([12.0, 6.0, 4.0], abs=1e-6)
    assert m['trials']['progression']['reduction_percent'] == pytest.approx(100.0 * (1 - 4.0 / 12.0), abs=0.01)
    assert m['path_error'] is None and 'not the circle' in m['missing']['path_error']
    assert m['smoothness'] is not None and m['range_of_motion']['elevation']['span_deg'] > 10.0
    assert _png_size(bag / 'report' / 'trials.png')[0] >= 400


def _string(text):
    from std_msgs.msg import String
    return String(data=text)
