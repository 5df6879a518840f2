"""The controller node as a real process (rehab_robot/nodes/controller.py), against a fake robot process.

The fake robot (fake_robot.py) stands still at a pose inside the joint limits and publishes what
sim_hardware, the force driver, the IK and the EMG node would: /robot_description, /joint_states +
/force/interaction_torque at 500 Hz, /robot/joint_targets (= the pose) and /emg/trigger (all off)
at 100 Hz. Standing still on target, the PID's torque is exactly the gravity compensation, so any
input that got through and moved a setpoint would show as a changed torque.
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from rehab_robot import convert, graph
from rehab_robot.config import urdf_path
from rehab_robot.core.control_defaults import MOVEMENT_GATES
from rehab_robot.core.dh import JOINT_NAMES

CONTROLLER = 'rehab_robot.nodes.controller'
FAKE_ROBOT = str(Path(__file__).with_name('fake_robot.py'))
POSE = np.array([1.10, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0])
OLD_NS = 1_000_000_000          # a stamp long before anything the fake robot sends
START_TIMEOUT = 30.0            # [s] process start-up on a loaded 2-core machine
ERROR = 2

pytestmark = pytest.mark.timeout(90)
#: Tests that are not about the watchdog give the inputs 0.2 s (not 0.05 s) before a stale-input stop:
#: on a loaded 2-core machine a Python publisher may well pause 50 ms, which would be a (correct) stop.
#: The watchdog limits loosened for these tests (they are about messages, not about a loaded 2-core
#: machine's scheduling: a CI run saw the fake robot's 100 Hz targets 118 ms apart, a stale_targets stop).
RELAXED = {'calibration_seconds': 0.2, 'joint_state_timeout': 0.2, 'interaction_timeout': 0.2,
           'targets_timeout': 0.5, 'triggers_timeout': 0.5}


class Probe:
    """The test side: /controller/status (with receive times), commands, injected messages.

    ``streams`` (500 Hz topics) are taken raw, the cheapest way, and kept only between ``record`` and
    ``take``; subscriptions are never destroyed mid-test (rclpy's executor can stop serving the node's
    other subscriptions after that), so only tests that need them ask for them.
    """

    def __init__(self, g, streams: tuple = ()):
        self.g = g
        self.statuses: list[tuple[convert.NodeStatus, float]] = []
        spec = graph.CONTROLLER_STATUS
        g.node.create_subscription(spec.msg_class(), spec.name,
                                   lambda m: self.statuses.append((convert.status_from_msg(m), time.monotonic())),
                                   spec.qos.to_rclpy())
        self._pubs = {}
        self._raw: dict[str, list] = {}
        self._collecting = False
        for topic in streams:
            got = self._raw[topic.name] = []
            g.node.create_subscription(topic.msg_class(), topic.name, lambda data, got=got: self._keep(got, data),
                                       topic.qos.to_rclpy(depth=1000), raw=True)

    def _keep(self, got: list, data: bytes) -> None:
        if self._collecting:
            got.append(data)

    def record(self) -> None:
        """Start keeping /joint_commands and /joint_states (the test side keeps spinning in its waits)."""
        for got in self._raw.values():
            got.clear()
        self._collecting = True

    def take(self) -> dict[str, list]:
        """Stop recording; the messages kept since ``record``, deserialised, by topic name."""
        from rclpy.serialization import deserialize_message
        self._collecting = False
        return {name: [deserialize_message(d, graph.topic(name).msg_class()) for d in got]
                for name, got in self._raw.items()}

    def commands_for(self, seconds: float) -> list:
        self.record()
        t0 = time.monotonic()
        self.g.wait_for(lambda: time.monotonic() - t0 > seconds, seconds + 5)
        return self.take()[graph.JOINT_COMMANDS.name]

    @property
    def status(self) -> convert.NodeStatus | None:
        return self.statuses[-1][0] if self.statuses else None

    def wait_status(self, condition, timeout: float, what: str) -> convert.NodeStatus:
        self.g.wait_for(lambda: self.status is not None and condition(self.status), timeout,
                        f'{what} (last status: {self.status})')
        return self.status

    def publish(self, spec, msg) -> None:
        if spec.name not in self._pubs:
            pub = self.g.node.create_publisher(spec.msg_class(), spec.name, spec.qos.to_rclpy())
            own = 1 if spec.name in self._raw else 0     # the test side's own subscription matches at once
            self.g.wait_for(lambda: pub.get_subscription_count() > own, 10, f'the controller on {spec.name}')
            self._pubs[spec.name] = pub
        self._pubs[spec.name].publish(msg)

    def link(self, counter: str, spec, msg) -> None:
        """Publish ``msg`` (a bad one) until the controller counts it: the first messages of a new
        publisher can be lost while the controller's side of the match is still being discovered."""
        before = self.counter(counter)
        self.publish(spec, msg)
        last = [time.monotonic()]

        def counted() -> bool:
            if time.monotonic() - last[0] > 0.3:
                self.publish(spec, msg)
                last[0] = time.monotonic()
            return self.counter(counter) > before
        self.g.wait_for(counted, 10, f'the controller receiving {spec.name}')

    def reject(self, counter: str, spec, msg) -> None:
        """Publish one bad message and wait until the controller has counted it. On a depth-1 topic
        (/robot/joint_targets) another publisher's message can overwrite it in the controller's queue
        before it is taken, so it is sent again if not counted within a second (a delivery takes ms)."""
        before = self.counter(counter)
        self.publish(spec, msg)
        sent = [time.monotonic()]

        def counted(s) -> bool:
            if int(s.values[f'rejected_{counter}']) > before:
                return True
            if time.monotonic() - sent[0] > 1.0:
                self.publish(spec, msg)
                sent[0] = time.monotonic()
            return False
        self.wait_status(counted, 10, f'{counter} rejection counted')

    def command(self, text: str) -> None:
        self.publish(graph.CONTROLLER_COMMAND, graph.CONTROLLER_COMMAND.msg_class()(data=text))

    def command_until(self, text: str, condition, timeout: float, what: str) -> convert.NodeStatus:
        """Send an idempotent command, again every 0.5 s, until the status meets ``condition``: the first
        message of a new publisher can be lost while the controller's side of the match is discovered."""
        last = [-math.inf]

        def done() -> bool:
            if self.status is not None and condition(self.status):
                return True
            if time.monotonic() - last[0] > 0.5:
                self.command(text)
                last[0] = time.monotonic()
            return False
        self.g.wait_for(done, timeout, f'{what} (last status: {self.status})')
        return self.status

    def counter(self, name: str) -> int:
        return int(self.status.values[f'rejected_{name}'])


def start_graph(g, *, robot: dict | None = None, controller: dict | None = None, robot_exit: int = 0):
    robot_proc = g.start(FAKE_ROBOT, params=robot or {}, name='fake_robot', expect_exit=robot_exit)
    ctl = g.start(CONTROLLER, params={**RELAXED, **(controller or {})}, name='controller')
    return robot_proc, ctl


def js_msg(position, *, names=JOINT_NAMES, stamp_ns=OLD_NS, velocity=None):
    msg = graph.JOINT_STATES.msg_class()(name=list(names), position=[float(x) for x in position],
                                          velocity=[0.0] * len(position) if velocity is None else velocity)
    return convert.with_stamp_ns(msg, stamp_ns)


def effort_msg(effort, *, names=JOINT_NAMES, stamp_ns=OLD_NS):
    msg = graph.FORCE_INTERACTION_TORQUE.msg_class()(name=list(names), effort=[float(x) for x in effort])
    return convert.with_stamp_ns(msg, stamp_ns)


def trigger_msg(names, position, margin, stamp_ns=OLD_NS):
    msg = graph.EMG_TRIGGER.msg_class()(name=list(names), position=[float(x) for x in position],
                                         effort=[float(x) for x in margin])
    return convert.with_stamp_ns(msg, stamp_ns)


def torques(cmds) -> np.ndarray:
    return np.array([list(m.effort) for m in cmds])


# --------------------------------------------------------------------------------------------- tests

def test_help_prints_usage_without_starting_ros():
    out = subprocess.run([sys.executable, '-m', CONTROLLER, '--help'], capture_output=True, text=True, timeout=60,
                         env=dict(os.environ, ROS_DOMAIN_ID='0'))
    assert out.returncode == 0, out.stderr
    assert 'joint_state_timeout' in out.stdout and 'usage: controller' in out.stdout
    assert 'controller up' not in out.stdout + out.stderr


def test_each_command_answers_one_joint_state_with_its_stamp_once_and_in_order(ros_graph):
    """Real time: the controller answers the newest /joint_states (depth 1), so on a loaded machine it may
    skip one that a newer one overtook (CI saw 1 of 299) — but it never invents a stamp, never answers one
    twice, never goes back in time, and answers nearly all. (Lockstep, where every state is answered, is
    the test of lockstep answers below.)"""
    start_graph(ros_graph)
    probe = Probe(ros_graph, streams=(graph.JOINT_STATES, graph.JOINT_COMMANDS))
    probe.wait_status(lambda s: s.level == 0 and s.values['mode'] == 'passive', START_TIMEOUT, 'passive mode')
    probe.record()
    ros_graph.wait_for(lambda: len(probe._raw[graph.JOINT_STATES.name]) >= 300, 20, '300 /joint_states')
    got = probe.take()
    states, commands = got[graph.JOINT_STATES.name], got[graph.JOINT_COMMANDS.name]
    answered = Counter(convert.stamp_to_ns(c.header.stamp) for c in commands)
    # From the first answer the test side saw to the last: the answers of the last few are still in flight.
    asked = [t for t in (convert.stamp_to_ns(s.header.stamp) for s in states) if min(answered) <= t <= max(answered)]
    assert len(asked) >= 250, (len(asked), len(states), len(commands))
    sent = {convert.stamp_to_ns(s.header.stamp) for s in states}
    invented = sorted(t for t in answered if t >= min(sent) and t not in sent)   # (earlier ones: before record())
    assert not invented, f'commands with stamps no /joint_states had: {invented[:5]}'
    assert max(answered.values()) == 1, 'a /joint_states was answered more than once'
    order = [convert.stamp_to_ns(c.header.stamp) for c in commands]
    assert order == sorted(order), 'an answer went back in time'
    unanswered = [t for t in asked if answered[t] == 0]
    # A floor against a controller that drops states wholesale; how many it skips is the benchmark's figure.
    assert len(unanswered) <= len(asked) // 10, f'{len(unanswered)} of {len(asked)} /joint_states got no command'
    assert all(list(c.name) == list(JOINT_NAMES) and len(c.effort) == 9 for c in commands)
    assert all(np.all(np.isfinite(c.effort)) for c in commands)


def test_real_time_start_sends_no_command_before_the_interaction_torque_and_half_a_second_of_regular_states(
        ros_graph):
    """The robot keeps its brakes on (no command at all) until the controller is armed and the state
    stream has been regular for START_STEADY_S; the test side is the robot here (100 Hz states)."""
    ros_graph.start(CONTROLLER, params=RELAXED, name='controller')
    probe = Probe(ros_graph, streams=(graph.JOINT_COMMANDS,))
    probe.publish(graph.ROBOT_DESCRIPTION, convert.robot_description_msg(urdf_path().read_text()))

    def stream(*, tau: bool, until) -> None:
        last = [-math.inf]

        def step() -> bool:
            if time.monotonic() - last[0] >= 0.01:
                ns = time.time_ns()
                probe.publish(graph.JOINT_STATES, js_msg(POSE, stamp_ns=ns))
                if tau:
                    probe.publish(graph.FORCE_INTERACTION_TORQUE, effort_msg(np.zeros(9), stamp_ns=ns))
                last[0] = time.monotonic()
            return until()
        ros_graph.wait_for(step, 15.0, 'the streaming phase to end')

    probe.record()
    t0 = time.monotonic()
    stream(tau=False, until=lambda: time.monotonic() - t0 >= 1.0)
    assert probe.take()[graph.JOINT_COMMANDS.name] == [], 'a command before the interaction torque was in'
    probe.wait_status(lambda s: s.values['loop'] == 'waiting' and 'interaction_torque' in s.message, 5.0,
                      'not armed, waiting for the interaction torque')
    gap = time.monotonic()
    ros_graph.wait_for(lambda: time.monotonic() - gap >= 0.3, 5.0)   # a gap over joint_state_timeout (0.2 s)
    probe.record()
    resumed = time.time_ns()
    stream(tau=True, until=lambda: bool(probe._raw[graph.JOINT_COMMANDS.name]))
    first = convert.stamp_to_ns(probe.take()[graph.JOINT_COMMANDS.name][0].header.stamp)
    # 0.5 s of regular states after the gap (0.1 s of slack for the first state's delivery delay)
    assert first - resumed >= 0.4e9, f'first command {(first - resumed) / 1e9:.3f} s after the states resumed'
    probe.wait_status(lambda s: s.values['loop'] == 'running', 5.0, 'loop running')


def test_invalid_messages_on_every_input_are_rejected_and_never_change_the_torque(ros_graph):
    # τ5 = −1 N·m: if a (bad) shoulder_flexion trigger got through, active mode would move joint 5's target.
    robot, ctl = start_graph(ros_graph, robot={'tau': [0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0]})
    probe = Probe(ros_graph, streams=(graph.JOINT_COMMANDS,))
    probe.wait_status(lambda s: s.level == 0 and s.values['mode'] == 'passive', START_TIMEOUT, 'passive mode')
    reference = torques(probe.commands_for(0.1))
    assert len(reference) > 0 and np.ptp(reference, axis=0).max() == 0.0, 'standing on target: torque is constant'
    tau_ref = reference[-1]

    shifted = POSE + 0.3 * (np.arange(9) == 4)            # would move joint 5 if accepted
    unknown = JOINT_NAMES[:8] + ('joint10',)
    nan = POSE.copy()
    nan[3] = np.nan
    bad = [   # (counter, topic, message); stamps are old, so only content checks can name the problem
        *[('joint_states', graph.JOINT_STATES, m) for m in (
            js_msg(nan), js_msg(POSE[:8]), js_msg(shifted, names=unknown), js_msg(shifted, names=JOINT_NAMES[:8]),
            js_msg(shifted))],                                        # last: valid, but its stamp is not new
        *[('interaction', graph.FORCE_INTERACTION_TORQUE, m) for m in (
            effort_msg([np.nan] * 9), effort_msg([1e3] * 8), effort_msg([1e3] * 9, names=unknown))],
        *[('targets', graph.ROBOT_JOINT_TARGETS, m) for m in (
            js_msg(nan), js_msg(shifted[:8]), js_msg(shifted, names=unknown),
            js_msg(POSE + 2.0 * (np.arange(9) == 4)), js_msg(shifted))],
        *[('command', graph.CONTROLLER_COMMAND, graph.CONTROLLER_COMMAND.msg_class()(data=text))
          for text in ('fly', 'mode turbo', 'rearm now')],
    ]
    moves = sorted(MOVEMENT_GATES)
    on = [1.0 if m == 'shoulder_flexion' else 0.0 for m in moves]
    links = {counter: (topic, msg) for counter, topic, msg in bad}
    links['triggers'] = (graph.EMG_TRIGGER, trigger_msg(moves, on[:7], [2.0] * 8))
    for counter, (topic, msg) in links.items():
        probe.link(counter, topic, msg)
    baseline = {n: probe.counter(n) for n in links}

    probe.record()
    for counter, topic, msg in bad:
        probe.reject(counter, topic, msg)

    # Active mode: bad triggers (each would open shoulder_flexion) must not move joint 5's target.
    probe.command('mode active')
    probe.wait_status(lambda s: s.values['mode'] == 'active', 10, 'active mode')
    for msg in (trigger_msg(moves, on, [np.nan] + [1.0] * 7), trigger_msg(moves + ['wave'], on + [1.0], [2.0] * 9),
                trigger_msg(moves, [0.5 if x else 0.0 for x in on], [2.0] * 8),
                trigger_msg(moves, on[:7], [2.0] * 8), trigger_msg(moves, on, [2.0] * 8)):
        probe.reject('triggers', graph.EMG_TRIGGER, msg)
    t0 = time.monotonic()
    ros_graph.wait_for(lambda: time.monotonic() - t0 > 0.2, 5)
    commands = torques(probe.take()[graph.JOINT_COMMANDS.name])

    status = probe.status
    assert [s.level for s, _ in probe.statuses].count(ERROR) == 0, 'a bad input caused a protective stop'
    counts = {n: probe.counter(n) - baseline[n] for n in links}
    assert counts == {'joint_states': 5, 'interaction': 3, 'targets': 5, 'command': 3, 'triggers': 5}, status
    assert len(commands) > 500
    drift = np.abs(commands - tau_ref).max()
    assert drift == 0.0, f'the torque changed by {drift} N·m while bad inputs came in'
    log = ctl.output()
    for why in ('finite', 'must have 9 elements', 'unknown names', 'missing names', 'not after the previous',
                'outside the joint limits', 'trigger states must be 0 or 1', "unknown movement 'wave'",
                "mode must be 'passive' or 'active'"):
        assert why in log, f'no warning naming {why!r}'


def test_killing_the_joint_state_publisher_stops_within_100_ms_and_rearm_waits_for_its_return(ros_graph):
    robot, ctl = start_graph(ros_graph, robot_exit=-signal.SIGKILL, controller={'joint_state_timeout': 0.05})
    probe = Probe(ros_graph)
    probe.wait_status(lambda s: s.level == 0 and s.values['mode'] == 'passive', START_TIMEOUT, 'passive mode')
    probe.command('hold')   # nothing needed but /joint_states and the interaction torque from here on
    probe.wait_status(lambda s: s.level == 0 and s.values['mode'] == 'hold', 10, 'hold')
    for _ in range(3):      # a 50 ms pause of the (loaded) fake robot is a real stop: re-arm and go on
        if probe.status.level == 0:
            break
        probe.command('rearm')
        probe.wait_status(lambda s: s.level == 0, 10, 'a re-arm after a stop before the kill')

    before = len(probe.statuses)
    assert probe.status.level == 0, probe.status
    t_kill = time.monotonic()
    os.kill(robot.popen.pid, signal.SIGKILL)
    probe.wait_status(lambda s: s.level == ERROR, 5, 'the protective stop')
    t_stop = next(t for s, t in probe.statuses[before:] if s.level == ERROR)
    latency = t_stop - t_kill
    robot.popen.wait(5)
    status = probe.status
    assert status.values['stop_reason'] in ('stale_joint_state', 'robot_lost'), status
    assert status.values['armed'] == 'false'
    print(f'protective stop {latency * 1e3:.1f} ms after SIGKILL')
    assert latency <= 0.100, f'protective stop {latency * 1e3:.1f} ms after SIGKILL (limit 100 ms)'

    probe.command('rearm')
    status = probe.wait_status(lambda s: 're-arm refused' in s.message, 5, 'the re-arm refusal')
    assert status.level == ERROR and 'stale_joint_state' in status.message
    probe.command('mode passive')
    probe.wait_status(lambda s: 'mode passive refused' in s.message, 5, 'the mode refusal while stopped')

    ros_graph.start(FAKE_ROBOT, name='fake_robot_again')
    answered = int(probe.status.values['answered'])
    probe.wait_status(lambda s: int(s.values['answered']) > answered + 10, START_TIMEOUT,
                      'the controller answering the restarted robot (safe hold)')
    probe.command('rearm')
    status = probe.wait_status(lambda s: s.level != ERROR, 5, 'the re-arm')
    assert status.values['armed'] == 'true' and status.values['mode'] == 'hold', status
    assert 'PROTECTIVE STOP' in ctl.output() and 're-armed' in ctl.output()

    # A joint state beyond a joint limit (joint5 upper 1.5 rad) stops the robot, naming the joint.
    beyond = POSE + 1.6 * (np.arange(9) == 4)

    def stopped() -> bool:   # sent until it arrives (a new publisher's first messages may be lost)
        probe.publish(graph.JOINT_STATES, js_msg(beyond, stamp_ns=ros_graph.node.get_clock().now().nanoseconds))
        t0 = time.monotonic()
        ros_graph.wait_for(lambda: probe.status.level == ERROR or time.monotonic() - t0 > 0.2, 1)
        return probe.status.level == ERROR
    ros_graph.wait_for(stopped, 10, 'the joint-limit stop')
    status = probe.status
    assert status.values['stop_reason'] == 'joint_position' and 'joint5' in status.message, status


def test_mode_command_and_parameter_switch_mode_and_stop_latches_until_rearm(ros_graph):
    start_graph(ros_graph)
    probe = Probe(ros_graph)
    probe.wait_status(lambda s: s.level == 0 and s.values['mode'] == 'passive', START_TIMEOUT, 'passive mode')
    for text, mode in (('mode active', 'active'), ('hold', 'hold'), ('mode passive', 'passive')):
        probe.command_until(text, lambda s: s.values['mode'] == mode, 10, f'{mode} after {text!r}')
    # The `mode` parameter switches like the command; bad values and read-only parameters are refused.
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    client = AsyncParameterClient(ros_graph.node, 'controller')
    ros_graph.wait_for(client.services_are_ready, 20, 'the controller parameter services')

    def set_(name, value):
        future = client.set_parameters([Parameter(name, value=value)])
        ros_graph.wait_for(future.done, 10, f'set {name}')
        return future.result().results[0]
    assert set_('mode', 'active').successful
    probe.wait_status(lambda s: s.values['mode'] == 'active', 10, "active after mode:='active'")
    for name, value, why in (('mode', 'fast', 'one of'), ('lockstep_timeout', math.nan, 'lockstep_timeout'),
                             ('lockstep_timeout', 9.0, 'lockstep_timeout'), ('gain_scale', 1.5, '')):
        result = set_(name, value)
        assert not result.successful and why in result.reason, (name, value, result.reason)

    probe.command('stop')
    status = probe.wait_status(lambda s: s.level == ERROR, 5, 'the operator stop')
    result = set_('mode', 'passive')
    assert not result.successful and 'protective stop' in result.reason, result.reason
    assert status.values['stop_reason'] == 'operator'
    probe.command('rearm')
    status = probe.wait_status(lambda s: s.level != ERROR, 5, 'the re-arm after an operator stop')
    assert status.values['mode'] == 'hold'


def test_lockstep_answers_only_once_the_interaction_torque_of_that_instant_is_in_and_repeats_a_lost_answer(ros_graph):
    ctl = ros_graph.start(CONTROLLER, name='controller', params={'use_sim_time': True, 'joint_state_timeout': 1.0,
                                              'interaction_timeout': 1.0, 'lockstep_timeout': 1.0,
                                              'calibration_seconds': 0.0})
    probe = Probe(ros_graph)
    probe.wait_status(lambda s: True, START_TIMEOUT, 'the controller')
    commands = []
    ros_graph.node.create_subscription(graph.JOINT_COMMANDS.msg_class(), graph.JOINT_COMMANDS.name, commands.append,
                                       graph.JOINT_COMMANDS.qos.to_rclpy(depth=100))
    probe.publish(graph.ROBOT_DESCRIPTION, convert.robot_description_msg(urdf_path().read_text()))
    probe.wait_status(lambda s: '/robot_description' not in s.message, 10, 'the model')
    ms = 1_000_000
    stamps = lambda: [convert.stamp_to_ns(c.header.stamp) for c in commands]  # noqa: E731
    sent = [0]

    def interaction_in() -> bool:   # the first one arms; re-sent (stamps < 2 ms) until it is in
        probe.publish(graph.FORCE_INTERACTION_TORQUE, effort_msg(np.zeros(9), stamp_ns=sent[0]))
        sent[0] += 1
        t0 = time.monotonic()
        ros_graph.wait_for(lambda: time.monotonic() - t0 > 0.1, 1)
        return '/force/interaction_torque' not in probe.status.message
    ros_graph.wait_for(interaction_in, 10, 'the first interaction torque')
    probe.publish(graph.JOINT_STATES, js_msg(POSE, stamp_ns=2 * ms))
    t0 = time.monotonic()
    ros_graph.wait_for(lambda: time.monotonic() - t0 > 0.3, 2)
    assert 2 * ms not in stamps(), 'answered before the interaction torque of t = 2 ms was in'
    probe.publish(graph.FORCE_INTERACTION_TORQUE, effort_msg(np.zeros(9), stamp_ns=2 * ms))
    ros_graph.wait_for(lambda: 2 * ms in stamps(), 5, 'the answer to t = 2 ms')
    probe.publish(graph.FORCE_INTERACTION_TORQUE, effort_msg(np.zeros(9), stamp_ns=4 * ms))
    probe.publish(graph.JOINT_STATES, js_msg(POSE, stamp_ns=4 * ms))
    ros_graph.wait_for(lambda: 4 * ms in stamps(), 5, 'the answer to t = 4 ms')
    probe.publish(graph.JOINT_STATES, js_msg(POSE, stamp_ns=4 * ms))    # re-sent: the robot missed our answer
    ros_graph.wait_for(lambda: stamps().count(4 * ms) == 2, 5, 'the same answer to the re-sent t = 4 ms')
    probe.publish(graph.JOINT_STATES, js_msg(POSE, stamp_ns=6 * ms))    # its torque never comes
    ros_graph.wait_for(lambda: 6 * ms in stamps(), 5, 'the answer to t = 6 ms after lockstep_timeout')
    assert stamps() == [2 * ms, 4 * ms, 4 * ms, 6 * ms]
    assert commands[1].effort == commands[2].effort
    assert probe.counter('joint_states') == 0
    probe.wait_status(lambda s: s.values['lockstep_timeouts'] == '1', 5, 'the lockstep timeout counted')
    assert 'without interaction' in ctl.output()
    assert ctl.stop(signal.SIGTERM, timeout=2.0) == 0, ctl.output()


def test_a_repeated_input_counts_as_heard_now_with_its_stamp_and_value_kept():
    """A simulator holding at t = 0 re-sends its first messages until it is answered; the repeats say the
    input's node is alive, so the input's age (the watchdog's, the first command's freshness check)
    counts from the latest repeat — never a new stamp or value."""
    from rehab_robot.nodes.controller import Sample, Stream
    stream = Stream()
    stream.add(Sample(5, 'tau at 5', received=1.0))
    stream.heard_again(2.5)
    assert stream.latest == Sample(5, 'tau at 5', received=2.5)
    assert stream.at_or_before(5) is stream.latest
