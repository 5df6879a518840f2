"""The whole node graph end to end: real processes started by session.run_session on a locked domain.

Each session is short (6 s laps, 1 lap). Lockstep where the assertion needs determinism (path error,
reproducibility, injected garbage, recording and replay), real time where the point is real time
(killing the simulator). The three lockstep sessions of one seed are shared by several tests.
"""
from __future__ import annotations

import math
import os
import re
import signal
import time
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from rehab_robot import convert, graph
from rehab_robot.config import load_emg_muscles
from rehab_robot.core.control_defaults import MOVEMENT_GATES
from rehab_robot.core.dh import JOINT_NAMES
from rehab_robot.session import RECORDER, SessionConfig, format_summary, run_session
from rehab_robot.testing import DomainLock, TestGraph

pytestmark = pytest.mark.timeout(600)

PERIOD = 6.0
SEED = 3
#: The issue's 3 mm, on the wrist as the robot measures it (encoders + FK, what a lab sees).
MEASURED_RMS_MM = 3.0
#: The true wrist of the simulated arm sits 3-4 mm lower (the straps give under the arm's weight, which
#: the rest tare hides from the force sensors): 3.3 mm RMS. A regression bound, not the target (README).
PASSIVE_RMS_MM = 3.5


def session(tmp_path, name: str, *, during=None, **overrides):
    """Run one session on a locked domain; returns (result, monitor) with logs in tmp_path/name."""
    lock = DomainLock()
    seen = {}

    def hook(sup, monitor):
        seen['monitor'] = monitor
        if during is not None:
            during(sup, monitor)

    try:
        values = dict(mode='passive', laps=1, period=PERIOD, clock='lockstep', seed=SEED, quiet=True,
                      domain_id=lock.domain_id, log_dir=str(tmp_path / name))
        values.update(overrides)
        result = run_session(SessionConfig(**values), during=hook)
    finally:
        lock.release()
    return result, seen.get('monitor')


@pytest.fixture(scope='module')
def lockstep_dir(tmp_path_factory):
    return tmp_path_factory.mktemp('lockstep')


@pytest.fixture(scope='module')
def recorded(lockstep_dir):
    return session(lockstep_dir, 'recorded', record_dir=str(lockstep_dir / 'bags'))


@pytest.fixture(scope='module')
def plain(lockstep_dir):
    return session(lockstep_dir, 'plain')


def _wrist(monitor) -> dict[int, np.ndarray]:
    return dict(monitor.wrist)


# --- passive circle --------------------------------------------------------------------------------
def test_passive_circle_completes_its_lap_within_3_mm_as_measured_and_the_true_wrist_bound(plain):
    result, _ = plain
    assert result.completed, format_summary(result)
    assert result.laps == 1
    assert result.measured_rms_mm <= MEASURED_RMS_MM, format_summary(result)
    assert result.rms_mm <= PASSIVE_RMS_MM, format_summary(result)
    assert result.max_mm <= 2 * PASSIVE_RMS_MM
    assert result.protective_stops == []
    assert result.path_samples >= PERIOD * 100   # the whole lap at 100 Hz


def test_every_node_exits_0_within_2_s_of_sigint(plain):
    result, _ = plain
    assert set(result.exit_codes) >= {'sim_hardware', 'controller', 'circle_trajectory', 'human_robot_ik',
                                      'emg_preprocessor', 'force_sensor_driver'}
    assert all(code == 0 for code in result.exit_codes.values()), result.exit_codes
    assert all(s <= 2.0 for s in result.exit_seconds.values()), result.exit_seconds
    assert set(result.exit_seconds) == set(result.exit_codes)


def test_lockstep_session_is_reproducible_for_a_seed(plain, recorded):
    a, b = plain[0].as_dict(), recorded[0].as_dict()
    for key in ('completed', 'laps', 'wrist_path_error_mm', 'measured_wrist_path_error_mm', 'trigger_activations',
                'protective_stops',
                'path_samples'):
        assert a[key] == b[key], key
    common = sorted(set(_wrist(plain[1])) & set(_wrist(recorded[1])))
    assert len(common) > 1000
    assert all(np.array_equal(_wrist(plain[1])[t], _wrist(recorded[1])[t]) for t in common)


# --- invalid input on every input topic ------------------------------------------------------------
def _bad_messages():
    """(topic, message) pairs: NaN or wrongly sized versions of what each input topic carries."""
    from geometry_msgs.msg import Pose, PoseArray
    from std_msgs.msg import String
    short = [0.1] * 3
    js = lambda **kw: convert.joint_state_msg(0.0, **kw)  # noqa: E731
    emg_channels = load_emg_muscles().channels

    def block(channels, dt_ns):
        msg = convert.block_msg(convert.SampleBlock(t0_ns=0, dt_ns=dt_ns, channels=tuple(channels),
                                                    data=np.zeros((2, len(channels)))))
        msg.data[1] = math.nan
        return msg

    def short_block(channels, dt_ns):
        msg = convert.block_msg(convert.SampleBlock(t0_ns=0, dt_ns=dt_ns, channels=tuple(channels),
                                                    data=np.zeros((2, len(channels)))))
        msg.data = list(msg.data)[:-1]
        return msg

    def joint_state(field):
        good = js(position=[0.0] * 9, velocity=[0.0] * 9, effort=[0.0] * 9)
        getattr(good, field)[2] = math.nan
        return good

    movements = tuple(sorted(MOVEMENT_GATES))
    pose = PoseArray(poses=[Pose(), Pose(), Pose()])
    pose.header.frame_id = graph.WORLD_FRAME
    pose.poses[2].position.x = math.nan
    two = PoseArray(poses=[Pose(), Pose()])
    two.header.frame_id = graph.WORLD_FRAME
    trig = convert.trigger_msg(0.0, movements, np.zeros(len(movements), dtype=bool), np.ones(len(movements)))
    trig.position[0] = math.nan
    short_trigger = convert.trigger_msg(0.0, movements, np.ones(len(movements), dtype=bool), np.ones(len(movements)))
    short_trigger.position = list(short_trigger.position)[:2]
    command = convert.joint_command_msg(0.0, np.zeros(9))
    command.effort[4] = math.nan
    return [
        ('/joint_commands', command),
        ('/joint_commands', js(names=JOINT_NAMES[:3], effort=short)),
        ('/joint_states', joint_state('position')), ('/joint_states', js(names=JOINT_NAMES[:3], position=short)),
        ('/robot/joint_targets', joint_state('position')), ('/robot/joint_targets', js(names=JOINT_NAMES[:3], position=short)),
        ('/human/arm_pose', pose), ('/human/arm_pose', two),
        ('/emg/raw', block(emg_channels, 500_000)), ('/emg/raw', short_block(emg_channels, 500_000)),
        ('/force/raw', block(graph.FORCE_SENSORS, 2_000_000)), ('/force/raw', short_block(graph.FORCE_SENSORS, 2_000_000)),
        ('/force/interaction_torque', joint_state('effort')),
        ('/force/interaction_torque', js(names=JOINT_NAMES[:3], effort=short)),
        ('/emg/trigger', trig), ('/emg/trigger', short_trigger),
        ('/controller/command', String(data='mode banana')), ('/controller/command', String(data='fly')),
    ]


@pytest.fixture(scope='module')
def injected(lockstep_dir):
    messages = _bad_messages()
    pubs, sent = {}, {'n': 0}

    def inject(sup, monitor):
        if not pubs:
            for topic, msg in messages:
                if topic not in pubs:
                    spec = graph.topic(topic)
                    pubs[topic] = monitor.node.create_publisher(type(msg), topic, spec.qos.to_rclpy())
        if monitor.last_graph_time < 8.0:        # during the lap's first seconds
            for topic, msg in messages:
                pubs[topic].publish(msg)
            sent['n'] += 1

    result, monitor = session(lockstep_dir, 'injected', during=inject)
    return result, monitor, sent['n']


def test_invalid_messages_on_every_input_topic_move_nothing(injected, plain):
    result, monitor, rounds = injected
    assert rounds >= 10
    assert result.completed and result.protective_stops == [], format_summary(result)
    reference = _wrist(plain[1])
    common = sorted(set(_wrist(monitor)) & set(reference))
    assert len(common) > 1000
    deviations = [(float(np.abs(_wrist(monitor)[t] - reference[t]).max()), t) for t in common]
    deviation = max(d for d, _ in deviations)
    log = lambda name: (Path(monitor.cfg.log_dir) / f'{name}.log').read_text()  # noqa: E731
    if deviation > 1e-9:   # what the logs say about the lockstep (a lost message shows as a timeout)
        first = next(t for d, t in deviations if d > 1e-9)
        hints = [line for name in ('controller', 'sim_hardware', 'force_sensor_driver', 'human_robot_ik')
                 for line in log(name).splitlines() if re.search('timeout|stepping with|waited|dropped', line)]
        pytest.fail(f'the injected run deviates by {deviation * 1e3:.4f} mm, first at t = {first / 1e9:.3f} s; '
                    'log lines: ' + '\n'.join(hints[:30]))
    assert 'dropped an invalid message' in log('controller')
    assert 'dropped' in log('sim_hardware')


# --- recording and replay ----------------------------------------------------------------------------
def _bag_counts(bag: str) -> dict[str, int]:
    with AnyReader([Path(bag)]) as reader:
        return {c.topic: c.msgcount for c in reader.connections}


def test_recorded_session_reads_back_with_every_published_message(recorded):
    result, monitor = recorded
    assert result.completed, format_summary(result)
    counts = _bag_counts(result.bag)
    published: dict[str, int] = {}
    for node, topics in result.published.items():
        if node == RECORDER:
            continue
        for topic, n in topics.items():
            if topic in {t.name for t in graph.TOPICS}:
                published[topic] = published.get(topic, 0) + n
    assert {t for t, n in published.items() if n} <= set(counts), set(published) - set(counts)
    repeats = _held_repeats(Path(monitor.cfg.log_dir))
    sim_topics = set(result.published['sim_hardware']) - {'/robot_description'}
    latched = {t.name for t in graph.TOPICS if t.qos.durability is graph.Durability.TRANSIENT_LOCAL}
    problems = []
    for topic, n in sorted(published.items()):
        got = counts.get(topic, 0)
        if topic in sim_topics:
            # the simulator repeats its first messages while it waits for the first command; the
            # repetitions sent before the recorder had matched it are all that may be missing
            ok = n - repeats <= got <= n
        elif topic in latched:
            # statuses are published from a node's start, before discovery has matched it with the
            # recorder (which then gets only the newest, latched one): a few at the start may be missing
            ok = 0.9 * n <= got <= n
        else:
            ok = got == n
        if not ok:
            problems.append((topic, n, got))
    assert not problems, f'(topic, published, in the bag): {problems}; held repeats {repeats}'


def _held_repeats(log_dir: Path) -> int:
    """How often sim_hardware repeated its first messages while waiting (its closing log line)."""
    return int(re.search(r'repeated (\d+) times', (log_dir / 'sim_hardware.log').read_text()).group(1))


def test_replaying_the_bag_reproduces_its_joint_trajectory(recorded, tmp_path):
    result, _ = recorded
    with AnyReader([Path(result.bag)]) as reader:
        conns = [c for c in reader.connections if c.topic == '/joint_states']
        recorded_q = [tuple(reader.deserialize(raw, c.msgtype).position) for c, _, raw in reader.messages(conns)]
    g = TestGraph(workdir=tmp_path)
    try:
        got = g.collect('/joint_states', graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.qos.to_rclpy(depth=10000))
        g.start('rehab_robot.nodes.bag_player', params={'bag': result.bag, 'topics': ['/joint_states'], 'rate': 2.0,
                                                        'wait_for_subscribers': True})
        g.wait_for(lambda: len(got) >= len(recorded_q), timeout=120.0, what='the replayed /joint_states')
        g.wait_for(lambda: not g.processes[0].running(), timeout=10.0, what='the player to finish')
        assert g.processes[0].popen.returncode == 0
    finally:
        g.close()
    replayed = [tuple(m.position) for m, _ in got]
    assert replayed == recorded_q


# --- real time: the simulator killed mid-session -----------------------------------------------------
#: Real time: the simulator is killed once the lap runs (≥ 2.5 s into the loop) and this long [s of graph
#: time] after its first state, with the controller armed.
KILL_AT = 3.0


def test_killing_sim_hardware_stops_the_controller_within_100_ms_and_ends_the_session_safely(tmp_path):
    """On this 2-core machine a real-time session latches a stale-input stop (a > 50 ms scheduling gap)
    in about one run of four (README). Such a stop is not what is tested here: the test re-arms the
    controller as an operator would ('rearm' on /controller/command), and kills the simulator only while
    the controller is armed and out of any stop, so what it measures is always a running loop's reaction."""
    killed, rearm = {}, {}

    def kill(sup, monitor):
        if killed:
            return
        if monitor.controller_level == 2:        # an unrelated stop before the kill: the operator re-arms
            if 'pub' not in rearm:
                spec = graph.CONTROLLER_COMMAND
                rearm['pub'] = monitor.node.create_publisher(spec.msg_class(), spec.name, spec.qos.to_rclpy())
            if time.monotonic() - rearm.get('sent', -math.inf) > 0.5:
                rearm['pub'].publish(graph.CONTROLLER_COMMAND.msg_class()(data='rearm'))
                rearm['sent'] = time.monotonic()
            return
        if monitor.last_graph_time > KILL_AT and monitor.controller_level is not None:
            sim = next(n for n in sup.nodes if n.name == 'sim_hardware')
            killed['at'], killed['stops_before'] = time.monotonic(), len(monitor.stops)
            os.kill(sim.process.pid, signal.SIGKILL)

    result, _ = session(tmp_path, 'kill', clock='realtime', during=kill)
    assert killed, f'no armed running graph to kill the simulator in: {format_summary(result)}'
    assert result.died == {'sim_hardware': -signal.SIGKILL}
    assert not result.completed
    summary = format_summary(result)
    assert f'sim_hardware (exit code {-signal.SIGKILL})' in summary
    after = [t for t in result.stop_received if t >= killed['at']]
    assert after, summary
    assert after[0] - killed['at'] <= 0.1, f'protective stop {1e3 * (after[0] - killed["at"]):.0f} ms after the kill'
    assert len(result.protective_stops) == killed['stops_before'] + 1, summary
    assert result.protective_stops[-1] in ('stale_joint_state', 'robot_lost')
    assert all(code == 0 for name, code in result.exit_codes.items() if name != 'sim_hardware'), result.exit_codes


# --- active mode ---------------------------------------------------------------------------------------
def test_relaxed_patient_without_trigger_is_held_still_in_active_mode(tmp_path):
    result, monitor = session(tmp_path, 'hold', mode='active', intent='relaxed')
    assert result.completed and result.protective_stops == [], format_summary(result)
    assert result.trigger_activations == 0, format_summary(result)   # resting muscles: the gate stays shut
    lo, hi = monitor.window()
    wrist = np.array([w for t, w in monitor.wrist if lo <= t <= hi])
    drift = float(np.linalg.norm(wrist - wrist[0], axis=1).max())
    assert drift <= 1e-3, f'wrist drifted {drift * 1e3:.2f} mm'


def test_strong_following_patient_completes_the_lap_in_active_mode(tmp_path):
    result, _ = session(tmp_path, 'active', mode='active', intent='following', strength=1.0)
    assert result.completed and result.laps == 1, format_summary(result)
