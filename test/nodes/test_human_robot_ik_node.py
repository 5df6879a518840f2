"""human_robot_ik as a real process: /human/arm_pose in, /robot/joint_targets out, checked by Pinocchio FK.

Every pose is answered (or not) before the next is sent: a rejected pose is followed by a good
"probe" pose, and since one reliable writer delivers in order to a single-threaded node, the probe's
answer arriving with no answer for the rejected stamp before it shows nothing was published for it.
"""
from __future__ import annotations

import math
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rehab_robot import config, convert, graph
from rehab_robot.core.circle_task import CircleTask
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.human_arm import HumanArm
from rehab_robot.core.task_schedule import TaskStream
from rehab_robot.core.wrist_orientation import WristAngles, wrist_quaternion
from rehab_robot.testing import DomainLock

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'human_robot_ik.yaml'
MODULE = 'rehab_robot.nodes.human_robot_ik'
PATIENT = config.load_patient()
GEOMETRY = config.geometry_for_patient(PATIENT)
T0_NS = 1_715_000_000 * 10**9          # wall-clock-sized stamps: float seconds could not carry them exactly
TICK_NS = 10_000_000


class IkLink:
    """The test side of the node: a pose publisher, a target subscription, request/answer."""

    def __init__(self, ros_graph, **params):
        self.graph = ros_graph
        overrides = [arg for k, v in params.items() for arg in ('-p', f'{k}:={v}')]   # after the file: they win
        self.proc = ros_graph.start(MODULE, ros_args=['--params-file', str(CONFIG), *overrides])
        node = ros_graph.node
        self.pub = node.create_publisher(graph.HUMAN_ARM_POSE.msg_class(), graph.HUMAN_ARM_POSE.name,
                                         graph.HUMAN_ARM_POSE.qos.to_rclpy())
        self.targets: list = []
        node.create_subscription(graph.ROBOT_JOINT_TARGETS.msg_class(), graph.ROBOT_JOINT_TARGETS.name,
                                 self.targets.append, graph.ROBOT_JOINT_TARGETS.qos.to_rclpy(depth=100))
        self.tick = 0
        self._handshake()

    def next_stamp(self) -> int:
        self.tick += 1
        return T0_NS + self.tick * TICK_NS

    def send(self, msg) -> None:
        self.pub.publish(msg)

    def ask(self, S, E, W, quaternion=None, timeout: float = 5.0):
        """Publish one good pose and wait for its target; returns (stamp [ns], q)."""
        ns = self.next_stamp()
        msg = pose_msg(ns, S, E, W, quaternion)
        before = len(self.targets)
        self.send(msg)
        self.graph.wait_for(lambda: len(self.targets) > before, timeout, f'the joint target for stamp {ns}')
        reply = self.targets[-1]
        assert len(self.targets) == before + 1, 'one pose, one target'
        return convert.stamp_to_ns(reply.header.stamp), convert.joint_state_from_msg(reply).position

    def _handshake(self) -> None:
        """Send the start pose until the node answers (discovery done both ways), then forget it."""
        S, E, W = START
        self.graph.wait_for(lambda: self.pub.get_subscription_count() > 0, 15.0, 'the node subscribing')

        def answered() -> bool:
            if not self.targets:
                self.send(pose_msg(self.next_stamp(), S, E, W))
            return bool(self.targets)
        self.graph.wait_for(answered, 15.0, 'a first joint target')
        ns = self.next_stamp()                 # answers to the retries may still be on their way: a marker
        self.send(pose_msg(ns, S, E, W))
        self.graph.wait_for(lambda: convert.stamp_to_ns(self.targets[-1].header.stamp) == ns, 5.0, 'the marker')
        self.targets.clear()


def pose_msg(ns: int, S, E, W, quaternion=None, frame_id: str = 'world'):
    msg = convert.with_stamp_ns(convert.arm_pose_msg(0.0, S, E, W, frame_id=frame_id), ns)
    if quaternion is not None:
        o = msg.poses[2].orientation
        o.x, o.y, o.z, o.w = (float(v) for v in quaternion)
    return msg


def _circle_poses(n_ticks: int):
    task = CircleTask(period=2.0, laps=1, ramp_time=0.5)
    stream = TaskStream(task, HumanArm.from_patient(PATIENT), hold=0.0, tick_ns=TICK_NS)
    return [stream.sample(k) for k in range(0, n_ticks)]


START = (lambda s: (s.shoulder, s.elbow, s.wrist))(_circle_poses(1)[0])


def _expected_pivots(S, E, W):
    """Eqs. 1-3: O6 = E + l_hr·n̂, O4 = O6 − d6·û, O7 = O6 + a7·f̂."""
    n = np.cross(W - E, S - E)
    n /= np.linalg.norm(n)
    u, f = (E - S) / np.linalg.norm(E - S), (W - E) / np.linalg.norm(W - E)
    O6 = E + GEOMETRY.l_hr * n
    return O6 - GEOMETRY.d6 * u, O6, O6 + GEOMETRY.a7 * f


def test_circle_poses_become_targets_whose_fk_puts_o4_o6_o7_where_eqs_2_3_say(ros_graph):
    link = IkLink(ros_graph)
    model = ExoModel.from_geometry(GEOMETRY)
    samples = _circle_poses(250)                 # the whole 2 s lap at 100 Hz, smooth start and stop
    worst, previous = 0.0, None
    for i, s in enumerate(samples):
        angles = WristAngles(wrist_flexion=0.4 * math.sin(0.05 * i), pronation=0.3 * math.cos(0.05 * i))
        quat = wrist_quaternion(s.shoulder, s.elbow, s.wrist, angles) if i % 2 else None
        ns, q = link.ask(s.shoulder, s.elbow, s.wrist, quat)
        assert ns == T0_NS + link.tick * TICK_NS           # the pose's stamp, to the nanosecond
        frames = model.frame_poses(q, ('shoulder_pivot', 'elbow_pivot', 'wrist_pivot', 'dh9'))
        for frame, expected in zip(('shoulder_pivot', 'elbow_pivot', 'wrist_pivot'),
                                   _expected_pivots(s.shoulder, s.elbow, s.wrist)):
            worst = max(worst, float(np.linalg.norm(frames[frame][:3, 3] - expected)))
        if quat is None:
            assert (q[7], q[8]) == (0.0, 0.0)                 # identity = neutral wrist
        else:
            assert q[7] == pytest.approx(-angles.wrist_flexion, abs=1e-12)
            assert q[8] == pytest.approx(angles.pronation, abs=1e-12)
        if previous is not None:                            # continuity: no branch flip, no 2π jump
            assert np.abs(q[:7] - previous[:7]).max() < 0.1
        previous = q
    assert worst <= 1e-9, f'largest pivot error {worst:.3g} m'
    assert ros_graph.processes[0].stop(signal.SIGINT) == 0
    counts = re.search(r'poses: published (\d+), received (\d+)$', link.proc.output(), re.M)
    assert counts and counts[1] == counts[2] and int(counts[1]) >= 250     # every pose answered, none refused


def _assert_rejected_then_alive(link, bad_msgs, reasons):
    """Send each bad message (built by a function of its stamp [ns]), then a probe; only probes are answered."""
    for make, reason in zip(bad_msgs, reasons):
        before = len(link.targets)
        link.send(make(link.next_stamp()))
        ns, _ = link.ask(*START)                            # the probe is answered ...
        stamps = [convert.stamp_to_ns(m.header.stamp) for m in link.targets[before:]]
        assert stamps == [ns], f'{reason}: only the probe may be answered, got {stamps}'  # ... and only it
    for m in link.targets:
        assert np.all(np.isfinite(np.asarray(m.position)))
    missing = lambda: [r for r in reasons if r not in link.proc.output()]  # noqa: E731
    try:
        link.graph.wait_for(lambda: not missing(), 5.0, f'warnings naming {reasons}')
    except AssertionError:
        raise AssertionError(f'no warning naming {missing()}:\n{link.proc.output()}') from None


def _edited(edit, frame_id='world', quaternion=None):
    """A function of the stamp: the start pose as a message, then ``edit(msg)``."""
    def make(ns):
        msg = pose_msg(ns, *START, quaternion=quaternion, frame_id=frame_id)
        edit(msg)
        return msg
    return make


def _pose(S, E, W):
    return lambda ns: pose_msg(ns, S, E, W)


def test_nan_wrongly_sized_two_pose_and_malformed_messages_are_rejected_without_a_target(ros_graph):
    link = IkLink(ros_graph, warn_period=0.0)
    bad = [_edited(lambda m: setattr(m.poses[1].position, 'y', math.nan)),
           _edited(lambda m: setattr(m, 'poses', m.poses[:2])),
           _edited(lambda m: setattr(m, 'poses', list(m.poses) + [m.poses[2]])),
           _edited(lambda m: None, frame_id='base_link'),
           _edited(lambda m: None, quaternion=(0.0, 0.0, 0.0, 2.0)),
           lambda ns: pose_msg(T0_NS + (link.tick - 1) * TICK_NS, *START)]    # the last probe's stamp again
    reasons = ['arm_pose.elbow = (', 'poses = 2: must hold 3 poses', 'poses = 4: must hold 3 poses',
               "'base_link': must be 'world'", 'unit norm', 'not newer than the last pose']
    _assert_rejected_then_alive(link, bad, reasons)
    assert ros_graph.processes[0].stop(signal.SIGINT) == 0
    assert 'invalid 5' in link.proc.output() and 'stale_stamp 1' in link.proc.output()


def test_unreachable_singular_and_mismatched_poses_produce_no_target_and_the_node_keeps_running(ros_graph):
    link = IkLink(ros_graph, warn_period=0.0)
    S, E, W = (np.asarray(p, float) for p in START)
    u = (E - S) / np.linalg.norm(E - S)
    down, ahead, far = np.array([0.0, 0.0, -1.0]), np.array([0.0, 1.0, 0.0]), np.array([2.0, 2.0, 0.0])
    low_elbow = S + PATIENT.upper_arm_length * down
    bad = [_pose(S, E, E + PATIENT.forearm_length * u),                          # elbow straight
           _pose(S, low_elbow, low_elbow + PATIENT.forearm_length * ahead),      # upper arm vertical
           _pose(S + far, E + far, W + far),                                     # far from the robot
           _pose(S, S + 1.1 * (E - S), W + 0.1 * (E - S))]                       # upper arm 3 cm too long
    reasons = ['elbow nearly fully extended', 'upper arm (nearly) vertical', 'out of reach', 'upper arm length']
    _assert_rejected_then_alive(link, bad, reasons)
    assert link.proc.running()
    assert ros_graph.processes[0].stop(signal.SIGINT) == 0
    out = link.proc.output()
    assert 'unreachable 3' in out and 'segment_length 1' in out


def test_parameters_are_validated_when_changed_and_applied(ros_graph):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    link = IkLink(ros_graph)
    client = ros_graph.node.create_client(SetParameters, '/human_robot_ik/set_parameters')
    ros_graph.wait_for(client.service_is_ready, 10.0, 'the set_parameters service')

    def set_param(name, value):
        value_msg = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
        future = client.call_async(SetParameters.Request(parameters=[Parameter(name=name, value=value_msg)]))
        ros_graph.wait_for(future.done, 5.0, 'the set_parameters answer')
        return future.result().results[0]

    S, E, W = (np.asarray(p, float) for p in START)
    longer = (S, S + (E - S) * 1.02, W + (E - S) * 0.02)             # upper arm 6 mm longer than the patient's
    link.ask(*longer)                                               # inside the default 1 cm tolerance
    refused = set_param('length_tolerance', -0.01)
    assert not refused.successful and 'length_tolerance' in refused.reason
    assert set_param('length_tolerance', 0.002).successful
    before = len(link.targets)
    link.send(pose_msg(link.next_stamp(), *longer))
    ns, _ = link.ask(*START)
    assert [convert.stamp_to_ns(m.header.stamp) for m in link.targets[before:]] == [ns]


def test_help_prints_usage_and_exits_0_without_ros():
    out = subprocess.run([sys.executable, '-m', MODULE, '--help'], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith('usage: human_robot_ik') and 'wrist_deviation_tolerance' in out.stdout


def test_invalid_parameter_at_start_exits_2_naming_it():
    lock = DomainLock()
    try:
        from rehab_robot.launch import ros_environment
        out = subprocess.run([sys.executable, '-m', MODULE, '--ros-args', '--params-file', str(CONFIG),
                              '-p', 'vertical_cone:=0.0'], capture_output=True, text=True, timeout=30,
                             env=ros_environment(lock.domain_id))
    finally:
        lock.release()
    assert out.returncode == 2
    assert 'vertical_cone' in out.stdout + out.stderr


def test_config_file_holds_exactly_the_declared_defaults():
    import yaml
    from rehab_robot.nodes.human_robot_ik import PARAMS
    values = yaml.safe_load(CONFIG.read_text())['human_robot_ik']['ros__parameters']
    assert set(values) == {p.name for p in PARAMS}
    for p in PARAMS:
        assert values[p.name] == pytest.approx(p.default, abs=1e-10) if isinstance(p.default, float) \
            else values[p.name] == p.default, p.name


def test_fed_by_circle_trajectory_every_pose_of_the_task_gets_a_target_with_its_stamp(ros_graph):
    poses, targets = [], []
    node = ros_graph.node
    node.create_subscription(graph.HUMAN_ARM_POSE.msg_class(), graph.HUMAN_ARM_POSE.name, poses.append,
                             graph.HUMAN_ARM_POSE.qos.to_rclpy(depth=1000))
    node.create_subscription(graph.ROBOT_JOINT_TARGETS.msg_class(), graph.ROBOT_JOINT_TARGETS.name, targets.append,
                             graph.ROBOT_JOINT_TARGETS.qos.to_rclpy(depth=1000))
    circle_config = CONFIG.with_name('circle_trajectory.yaml')
    ros_graph.start(MODULE, ros_args=['--params-file', str(CONFIG)])
    ros_graph.start('rehab_robot.nodes.circle_trajectory', ros_args=[
        '--params-file', str(circle_config), '-p', 'calibration_seconds:=0.0', '-p', 'period:=1.0',
        '-p', 'ramp_time:=0.25'])
    stamps = lambda msgs: [convert.stamp_to_ns(m.header.stamp) for m in msgs]  # noqa: E731

    def common():
        """Target and pose stamps from when the test heard both (discovery may differ) to the last target."""
        if not (poses and targets):
            return [], []
        lo, hi = max(stamps(poses)[0], stamps(targets)[0]), stamps(targets)[-1]
        return [[v for v in stamps(m) if lo <= v <= hi] for m in (targets, poses)]
    ros_graph.wait_for(lambda: len(common()[0]) >= 100 and stamps(poses)[-1] >= stamps(targets)[-1], 30.0,
                       '100 joint targets and the poses they answer')
    heard_targets, heard_poses = common()
    assert heard_targets == heard_poses                        # one target per pose, same stamp, in order
    for proc in ros_graph.processes:                           # one at a time, each must exit 0
        assert proc.stop(signal.SIGINT) == 0, proc.output()

