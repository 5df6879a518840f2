"""sim_hardware as a real process on a private DDS domain (rehab_robot.testing): contract rates, the
latched URDF, command validation, zero torque when commands stop, lockstep waiting and
reproducibility, exit 0 on SIGINT and SIGTERM. Conditions are waited for, never slept on.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from rehab_robot import convert, graph
from rehab_robot.config import config_path, geometry_for_patient, load_patient
from rehab_robot.core.dh import JOINT_NAMES
from rehab_robot.core.exo9_urdf import exo9_urdf
from rehab_robot.core.plant import circle_start_pose
from rehab_robot.nodes.sim_hardware import PARAMS
from rehab_robot.testing import TestGraph

MODULE = 'rehab_robot.nodes.sim_hardware'
TICK_NS = 2_000_000
START_TIMEOUT = 20.0     # [s] a cold start on a loaded 2-core machine (imports, IK, discovery)


def _stop(proc, sig) -> int | None:
    code = proc.stop(sig, timeout=2.0)
    assert code == 0, f'exit code {code!r} within 2 s of {signal.Signals(sig).name}\n{proc.output()}'
    return code


# --------------------------------------------------------------------------------- no ROS needed

def test_help_prints_the_parameters_and_exits_0_without_starting_ros():
    out = subprocess.run([sys.executable, '-m', MODULE, '--help'], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith('usage: sim_hardware')
    assert all(spec.name in out.stdout for spec in PARAMS)
    assert '[sim_hardware]' not in out.stdout + out.stderr   # no node was created, nothing logged


def test_params_file_holds_every_parameter_at_its_default():
    data = yaml.safe_load(config_path('sim_hardware.yaml').read_text())
    assert data == {'sim_hardware': {'ros__parameters': {s.name: s.default for s in PARAMS}}}


# --------------------------------------------------------------------------------------- realtime

@pytest.fixture(scope='module')
def realtime(tmp_path_factory):
    """One realtime node for the module (command_timeout 0.3 s); exit 0 on SIGINT checked at the end."""
    g = TestGraph(workdir=tmp_path_factory.mktemp('sim_rt'))
    try:
        proc = g.start(MODULE, params={'command_timeout': 0.3, 'seed': 1})
        g.wait_for_publisher(graph.JOINT_STATES.name, START_TIMEOUT)
        yield g, proc
        _stop(proc, signal.SIGINT)
    finally:
        g.close()


def _window(g: TestGraph, seconds: float) -> tuple[float, float]:
    t0 = time.monotonic()
    g.wait_for(lambda: time.monotonic() - t0 >= seconds, seconds + 5.0, 'the end of the counting window')
    return t0, time.monotonic()


def test_realtime_publishes_every_stream_at_about_its_contract_rate(realtime):
    g, _ = realtime
    topics = (graph.JOINT_STATES, graph.FORCE_RAW, graph.EMG_RAW, graph.SIM_HUMAN_POSE, graph.CLOCK)
    got = {t.name: g.collect(t.name, t.msg_class(), t.qos.to_rclpy(), raw=True) for t in topics}
    g.wait_for(lambda: len(got[graph.JOINT_STATES.name]) >= 50, 10.0, 'the first /joint_states')
    t0, t1 = _window(g, 1.5)
    for t in topics[:-1]:
        rate = sum(t0 <= at < t1 for _, at in got[t.name]) / (t1 - t0)
        assert 0.5 * t.rate_hz <= rate <= 1.3 * t.rate_hz, f'{t.name}: {rate:.0f} Hz, contract {t.rate_hz:g} Hz'
    assert got[graph.CLOCK.name] == [], 'realtime must not publish /clock'

    states = [deserialize_message(raw, JointState) for raw, _ in got[graph.JOINT_STATES.name]]
    stamps = np.array([convert.stamp_to_ns(m.header.stamp) for m in states])
    assert all(tuple(m.name) == JOINT_NAMES and len(m.position) == len(m.velocity) == len(m.effort) == 9
               for m in states)
    assert np.all(stamps % TICK_NS == stamps[0] % TICK_NS) and np.all(np.diff(stamps) > 0)
    emg = [convert.block_from_msg(deserialize_message(raw, graph.EMG_RAW.msg_class()))
           for raw, _ in got[graph.EMG_RAW.name][:20]]
    assert all(b.data.shape == (20, 8) and b.dt_ns == 500_000 for b in emg)
    gaps = np.diff([b.t0_ns for b in emg])
    assert np.median(gaps) == 10_000_000 and np.all(gaps >= 10_000_000)   # longer: a dropped backlog
    force = convert.block_from_msg(deserialize_message(got[graph.FORCE_RAW.name][-1][0], graph.FORCE_RAW.msg_class()))
    assert force.channels == graph.FORCE_SENSORS and force.data.shape == (1, 4)
    pose = convert.arm_pose_from_msg(deserialize_message(got[graph.SIM_HUMAN_POSE.name][-1][0],
                                                         graph.SIM_HUMAN_POSE.msg_class()))
    upper_arm, forearm = np.linalg.norm(pose.elbow - pose.shoulder), np.linalg.norm(pose.wrist - pose.elbow)
    profile = load_patient()
    assert upper_arm == pytest.approx(profile.upper_arm_length, abs=1e-6)
    assert forearm == pytest.approx(profile.forearm_length, abs=1e-6)


def test_robot_description_is_latched_for_a_late_subscriber(realtime):
    g, _ = realtime
    g.wait_for(lambda: g.node.count_publishers(graph.ROBOT_DESCRIPTION.name) > 0, 10.0, '/robot_description')
    got = g.collect(graph.ROBOT_DESCRIPTION.name, graph.ROBOT_DESCRIPTION.msg_class(),
                    graph.ROBOT_DESCRIPTION.qos.to_rclpy())
    g.wait_for(lambda: got, 10.0, 'the latched /robot_description')
    assert got[0][0].data == exo9_urdf(geometry_for_patient(load_patient()))


def test_realtime_applies_a_command_and_falls_to_zero_torque_when_commands_stop(realtime):
    g, _ = realtime
    timeout = 0.3
    states = g.collect(graph.JOINT_STATES.name, JointState, graph.JOINT_STATES.qos.to_rclpy())
    pub = g.node.create_publisher(JointState, graph.JOINT_COMMANDS.name, graph.JOINT_COMMANDS.qos.to_rclpy())
    g.wait_for_subscriber(pub)
    command = np.zeros(9)
    command[8] = 1.0   # [N·m] joint9, within its 5 N·m limit: applied as is
    sent = {'n': 0, 'at': 0.0}

    def send_and_check_applied() -> bool:
        if states and time.monotonic() - sent['at'] > 0.02:
            stamp = convert.stamp_to_ns(states[-1][0].header.stamp)
            pub.publish(convert.with_stamp_ns(convert.joint_command_msg(0.0, command), stamp))
            sent['n'], sent['at'] = sent['n'] + 1, time.monotonic()
        return bool(states) and np.array_equal(states[-1][0].effort, command)

    g.wait_for(send_and_check_applied, 10.0, 'the command to show as effort on /joint_states')
    t_stop = sent['at']
    first_zero = len(states)
    g.wait_for(lambda: any(not np.any(m.effort) for m, _ in states[first_zero:]), 5.0, 'zero effort')
    t_zero = next(at for m, at in states[first_zero:] if not np.any(m.effort))
    assert 0.5 * timeout <= t_zero - t_stop <= timeout + 1.0
    assert all(np.array_equal(m.effort, command) for m, at in states[first_zero:] if at < t_stop + 0.5 * timeout)


# --------------------------------------------------------------------------------------- lockstep

LOCKSTEP = {'clock_mode': 'lockstep', 'command_timeout': 0.1, 'calibration_seconds': 0.0}
N_TICKS = 60
#: ticks whose answer is withheld (policy 'silent'), malformed ('bad') or an extra push ('push')
SPECIAL = {10: 'nan', 16: 'eight_values', 22: 'unknown_name', 28: 'missing_name'}
PUSH = np.r_[0.0, np.full(8, 3.0)]   # [N·m] joint2..9, within their limits


def _pd(msg, q0) -> np.ndarray:
    """A deterministic answer that depends on the state: hold the start pose softly."""
    s = convert.joint_state_from_msg(msg, require=('position', 'velocity'))
    return 20.0 * (q0 - s.position) - 1.0 * s.velocity


def _bad_command(kind: str, stamp) -> JointState:
    names, effort = list(JOINT_NAMES), list(PUSH)
    if kind == 'nan':
        effort[4] = float('nan')
    elif kind == 'eight_values':
        effort = effort[:8]
    elif kind == 'unknown_name':
        names[8] = 'joint10'
    elif kind == 'missing_name':
        names, effort = names[:8], effort[:8]
    return JointState(header=convert.with_stamp_ns(JointState(), stamp).header, name=names, effort=effort)


class LockstepRun:
    """A lockstep node on topics prefixed /<name>, answered from the test side: each /joint_states with
    PD (SPECIAL ticks per ``policy``), for N_TICKS ticks; the patient shown ``target`` (elbow, wrist) on
    /human/arm_pose every 10 ms when given. Runs share one domain and go on at the same time."""

    USED = (graph.JOINT_STATES, graph.JOINT_COMMANDS, graph.HUMAN_ARM_POSE, graph.SIM_HUMAN_POSE)

    def __init__(self, g: TestGraph, name: str, *, seed: int, policy: str, stop_signal=signal.SIGINT,
                 target=None, params=None):
        self.g, self.policy, self.target, self.stop_signal = g, policy, target, stop_signal
        topic = {t.name: f'/{name}{t.name}' for t in self.USED}
        remaps = [arg for t in self.USED for arg in ('-r', f'{t.name}:={topic[t.name]}')]
        self.proc = g.start(MODULE, name=name, params={**LOCKSTEP, 'seed': seed, **(params or {})}, ros_args=remaps)
        node, q = g.node, {t.name: t.qos.to_rclpy() for t in self.USED}
        self.pub = node.create_publisher(JointState, topic[graph.JOINT_COMMANDS.name], q[graph.JOINT_COMMANDS.name])
        self.shown = node.create_publisher(graph.HUMAN_ARM_POSE.msg_class(), topic[graph.HUMAN_ARM_POSE.name],
                                           q[graph.HUMAN_ARM_POSE.name])
        self.truth: list = []
        self.subs = [node.create_subscription(graph.SIM_HUMAN_POSE.msg_class(), topic[graph.SIM_HUMAN_POSE.name],
                                              self.truth.append, q[graph.SIM_HUMAN_POSE.name]),
                     node.create_subscription(JointState, topic[graph.JOINT_STATES.name], self._answer,
                                              q[graph.JOINT_STATES.name])]
        self.rows: dict = {}
        self.q0 = None

    def _answer(self, msg) -> None:
        stamp = convert.stamp_to_ns(msg.header.stamp)
        k = stamp // TICK_NS
        if k > N_TICKS:
            return
        # the start sample is republished until answered: answer every copy, record the first
        self.rows.setdefault(k, (stamp, np.array(msg.position), np.array(msg.velocity), np.array(msg.effort)))
        self.q0 = np.array(msg.position) if self.q0 is None else self.q0
        if self.target is not None and stamp % 10_000_000 == 0:   # as circle_trajectory, on each 10 ms /clock
            self.shown.publish(convert.with_stamp_ns(convert.arm_pose_msg(0.0, np.zeros(3), *self.target), stamp))
        if k in SPECIAL and self.policy == 'silent':
            return
        if k in SPECIAL and self.policy == 'bad':
            self.pub.publish(_bad_command(SPECIAL[k], stamp))
            return
        effort = _pd(msg, self.q0) + (PUSH if k in SPECIAL and self.policy == 'push' else 0.0)
        self.pub.publish(convert.with_stamp_ns(convert.joint_command_msg(0.0, effort), stamp))

    @property
    def done(self) -> bool:
        return N_TICKS in self.rows

    def finish(self):
        """Stop the node (exit 0 checked); (stamps [ns], positions, velocities, efforts), true wrists, log."""
        _stop(self.proc, self.stop_signal)
        for sub in self.subs:
            self.g.node.destroy_subscription(sub)
        assert sorted(self.rows) == list(range(N_TICKS + 1)), 'every tick published once, in order'
        wrist = {convert.stamp_to_ns(m.header.stamp): convert.arm_pose_from_msg(m).wrist for m in self.truth}
        wrist = {t: w for t, w in wrist.items() if t <= N_TICKS * TICK_NS}   # past the run: zero-torque steps
        return ([np.array([self.rows[k][i] for k in sorted(self.rows)]) for i in range(4)],
                np.array([wrist[t] for t in sorted(wrist)]), self.proc.output())


def _shown_target() -> tuple[np.ndarray, np.ndarray]:
    """Elbow and wrist [m] of the circle's start pose, the wrist shown 8 cm higher."""
    _, elbow, wrist = circle_start_pose(load_patient())
    return elbow, wrist + np.array([0.0, 0.0, 0.08])


CALIBRATION_TICKS = 30


@pytest.fixture(scope='module')
def lockstep_runs(tmp_path_factory):
    """Five lockstep runs with seed 3, at the same time on one private domain."""
    g = TestGraph(workdir=tmp_path_factory.mktemp('sim_ls'))
    runs = {'silent': dict(policy='silent'), 'silent_again': dict(policy='silent', stop_signal=signal.SIGTERM),
            'bad': dict(policy='bad'), 'push': dict(policy='push', stop_signal=signal.SIGTERM),
            'follow': dict(policy='silent', target=_shown_target(),
                           params={'calibration_seconds': CALIBRATION_TICKS * TICK_NS / 1e9})}
    try:
        started = {name: LockstepRun(g, name, seed=3, **kwargs) for name, kwargs in runs.items()}
        g.wait_for(lambda: all(r.done for r in started.values()), START_TIMEOUT + 20.0, f'{N_TICKS} ticks of each run')
        yield {name: run.finish() for name, run in started.items()}
    finally:
        g.close()


def test_same_seed_gives_bit_identical_lockstep_joint_states(lockstep_runs):
    (a, wa, _), (b, wb, _) = lockstep_runs['silent'], lockstep_runs['silent_again']
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    assert np.array_equal(wa, wb)
    assert np.all(np.diff(a[0]) == TICK_NS) and a[0][0] == 0   # stamps are sim time, one tick apart
    assert np.std(a[2][:, 1:]) > 0.0                          # velocity noise is there, and seeded


def test_malformed_commands_are_dropped_and_leave_the_state_as_without_them(lockstep_runs):
    silent, (bad, _, log) = lockstep_runs['silent'][0], lockstep_runs['bad']
    for x, y in zip(silent, bad):
        assert np.array_equal(x, y)
    for k in SPECIAL:   # the tick after a missing answer reports zero applied torque
        assert not np.any(bad[3][k + 1])
    for why in ('must be finite', 'must have 9 elements', 'unknown names', 'missing names'):
        assert why in log, f'no warning saying {why!r}'
    # the comparison can fail: a valid command of the same size at those ticks changes the state
    push = lockstep_runs['push'][0]
    k = min(SPECIAL) + 2
    assert np.array_equal(push[1][:k - 1], silent[1][:k - 1])
    assert np.max(np.abs(push[2][k:] - silent[2][k:])) > 0.05   # [rad/s], noise is 0.002


def test_following_patient_rests_during_calibration_then_pulls_toward_the_shown_pose(lockstep_runs):
    (silent, wrist_silent, _), (follow, wrist_follow, _) = lockstep_runs['silent'], lockstep_runs['follow']
    last_rest = CALIBRATION_TICKS   # the target acts from the step after this tick's sample
    for x, y in zip(silent, follow):
        assert np.array_equal(x[:last_rest + 1], y[:last_rest + 1])
    assert not np.array_equal(silent[2][last_rest + 1:], follow[2][last_rest + 1:])
    goal = _shown_target()[1]
    gained = np.linalg.norm(wrist_silent[-1] - goal) - np.linalg.norm(wrist_follow[-1] - goal)
    assert gained > 0.01, f'the wrist got only {gained * 1e3:.2f} mm closer to the shown target'


def test_lockstep_holds_without_commands_and_advances_with_a_responder(ros_graph):
    g = ros_graph
    g.start(MODULE, params={**LOCKSTEP, 'command_timeout': 0.2})
    clock = g.collect(graph.CLOCK.name, graph.CLOCK.msg_class(), graph.CLOCK.qos.to_rclpy())
    states = g.collect(graph.JOINT_STATES.name, JointState, graph.JOINT_STATES.qos.to_rclpy())
    g.wait_for(lambda: len(states) >= 3 and clock, START_TIMEOUT, 'the start sample, repeated')
    _window(g, 1.0)   # five command timeouts
    assert {convert.stamp_to_ns(m.header.stamp) for m, _ in states} == {0}
    assert {convert.stamp_to_ns(m.clock) for m, _ in clock} == {0}

    pub = g.node.create_publisher(JointState, graph.JOINT_COMMANDS.name, graph.JOINT_COMMANDS.qos.to_rclpy())

    def answer(msg):
        stamp = convert.stamp_to_ns(msg.header.stamp)
        pub.publish(convert.with_stamp_ns(convert.joint_command_msg(0.0, np.zeros(9)), stamp))

    g.node.create_subscription(JointState, graph.JOINT_STATES.name, answer, graph.JOINT_STATES.qos.to_rclpy())
    g.wait_for(lambda: convert.stamp_to_ns(clock[-1][0].clock) >= 200_000_000, 20.0, '/clock at 0.2 s')
    ticks = sorted({convert.stamp_to_ns(m.header.stamp) for m, _ in states})
    assert ticks == list(range(0, ticks[-1] + 1, TICK_NS))         # every tick, none skipped
    clocks = [convert.stamp_to_ns(m.clock) for m, _ in clock]
    assert set(np.diff(sorted(set(clocks)))) == {10_000_000}         # /clock at 100 Hz of sim time


def test_exit_code_is_0_within_2_s_on_sigterm_in_realtime_and_sigint_while_lockstep_waits(ros_graph):
    g = ros_graph
    realtime = g.start(MODULE, name='sim_rt')
    waiting = g.start(MODULE, name='sim_ls', params=LOCKSTEP)
    g.wait_for(lambda: g.node.count_publishers(graph.JOINT_STATES.name) == 2, START_TIMEOUT, 'both nodes up')
    g.wait_for(lambda: g.node.count_publishers(graph.CLOCK.name) == 1, START_TIMEOUT, 'the lockstep node')
    _stop(realtime, signal.SIGTERM)
    _stop(waiting, signal.SIGINT)
