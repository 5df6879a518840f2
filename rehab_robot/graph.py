"""The node graph's public contract: every topic's name, message type, QoS, rate, units and frame.

Written once, here; nodes, the recorder, the player, the tests and the README table all read it.
Importing this module is cheap (no rclpy): message classes and rclpy QoS profiles are built on
demand by :meth:`TopicSpec.msg_class` and :meth:`QosSpec.to_rclpy`.

QoS policy (DESIGN §2 costs: a delivered message costs the receiver CPU; reliability on localhost
costs a few acknowledgements, not copies):

* every *publisher* of a stream offers RELIABLE: a reliable writer matches both reliable and
  best-effort readers, so the recorder can take every message (it asks for reliable) while a
  controller that wants only the newest sample may subscribe best-effort, depth 1;
* streams keep depth 10 (20 ms at 500 Hz): enough to ride out a scheduling hiccup, small enough
  that a slow reader never works through old data;
* commands (/robot/joint_targets, /joint_commands) are VOLATILE depth 10: a restarted node is never
  handed a stale one, and a stray message cannot push the real one out of the reader's queue
  (readers pick by stamp);
* every reliable volatile *writer* keeps WRITER_HISTORY (1000) samples (:meth:`QosSpec.publisher`), whatever
  its readers' depth. Measured here with depth 10: the simulator's publish calls blocked ~110 ms each
  (Fast DDS's max_blocking_time is 100 ms), 330 ms for a tick's three, just after the loop started — a
  stale-input stop at the controller; with the deep history no publish blocked in the loop in 11
  instrumented sessions. The trigger inside Fast DDS is not established (a reader whose process is
  stopped does not reproduce it; CPU-starved readers under load were there each time). Volatile still:
  a reader matching later gets nothing old;
* in lockstep (sim time) the readers a step waits for queue LOCKSTEP_DEPTH deep (:meth:`QosSpec.reader`):
  only one step's messages are in flight, so the depth costs nothing, and a burst of invalid messages
  from another publisher cannot evict the valid one the step is waiting for;
* /robot_description and /controller/status are TRANSIENT_LOCAL depth 1: a late joiner gets the URDF
  and the controller's current state (neither moves anything).

Headerless messages: /emg/raw, /emg/envelope and /force/raw are ``std_msgs/Float64MultiArray``
sample blocks (rows = samples, columns = channels). The layout's dimension labels carry what a header
would: ``"samples t0_ns=<int> dt_ns=<int>"`` (time of the first row and the sample period, in the
publisher's clock) and ``"channels <name>,<name>,…"``; see :mod:`rehab_robot.convert`. A consumer
orders and aligns blocks by t0_ns, never by arrival time.
"""
from __future__ import annotations

import enum
import importlib
from dataclasses import dataclass

from .core.dh import JOINT_NAMES

FORCE_SENSORS = ('upper_arm_flexion', 'upper_arm_abduction', 'forearm_flexion', 'forearm_rotation')
ARM_POSE_POINTS = ('shoulder', 'elbow', 'wrist')
WORLD_FRAME = 'world'


class Reliability(enum.Enum):
    RELIABLE = 'reliable'
    BEST_EFFORT = 'best_effort'


class Durability(enum.Enum):
    VOLATILE = 'volatile'
    TRANSIENT_LOCAL = 'transient_local'


@dataclass(frozen=True, kw_only=True)
class QosSpec:
    """A KEEP_LAST QoS profile: reliability, durability and history depth [messages].

    ``keep`` (transient-local only): how many messages the publisher keeps for late joiners, when
    more than ``depth``; a reader asking for a deep queue (the recorder) gets them all, a reader of
    ``depth`` only the newest."""
    reliability: Reliability
    durability: Durability
    depth: int
    keep: int | None = None

    def __post_init__(self) -> None:
        if not 1 <= self.depth <= 10_000:
            raise ValueError(f'QoS depth {self.depth!r} must be within [1, 10000]')
        if self.keep is not None and not (self.durability is Durability.TRANSIENT_LOCAL
                                          and self.depth <= self.keep <= 10_000):
            raise ValueError(f'QoS keep {self.keep!r} needs transient-local durability and depth ≤ keep ≤ 10000')

    def publisher(self):
        """The rclpy ``QoSProfile`` for the publisher: its history is ``keep`` when set, WRITER_HISTORY for a
        reliable volatile topic (module docstring: with depth 10, publish calls blocked ~110 ms), else
        ``depth``."""
        if self.keep is not None:
            return self.to_rclpy(depth=self.keep)
        if self.reliability is Reliability.RELIABLE and self.durability is Durability.VOLATILE:
            return self.to_rclpy(depth=max(self.depth, WRITER_HISTORY))
        return self.to_rclpy()

    def reader(self, *, lockstep: bool):
        """The rclpy ``QoSProfile`` for a reader: ``depth``, or LOCKSTEP_DEPTH deep in lockstep (sim time)."""
        return self.to_rclpy(depth=LOCKSTEP_DEPTH if lockstep else None)

    def to_rclpy(self, *, depth: int | None = None):
        """The rclpy ``QoSProfile`` (optionally with another depth, e.g. a recorder's deeper queue)."""
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=self.depth if depth is None else depth,
            reliability=(ReliabilityPolicy.RELIABLE if self.reliability is Reliability.RELIABLE
                         else ReliabilityPolicy.BEST_EFFORT),
            durability=(DurabilityPolicy.TRANSIENT_LOCAL if self.durability is Durability.TRANSIENT_LOCAL
                        else DurabilityPolicy.VOLATILE))

    def describe(self) -> str:
        """Short text for tables: ``reliable, volatile, depth 10 (publisher keeps 1000)``."""
        keep = self.publisher().depth
        kept = f' (publisher keeps {keep})' if keep != self.depth else ''
        return f'{self.reliability.value}, {self.durability.value}, depth {self.depth}{kept}'


#: Depth of a lockstep reader's queue [messages] (QosSpec.reader): 2 s of /joint_states at 500 Hz.
LOCKSTEP_DEPTH = 1000
#: History of every reliable volatile writer [messages] (QosSpec.publisher): 2 s at 500 Hz.
WRITER_HISTORY = 1000
STREAM_QOS = QosSpec(reliability=Reliability.RELIABLE, durability=Durability.VOLATILE, depth=10)
#: Commands: volatile, so a restarted node is never handed a stale command. Depth 10, not 1: with depth 1
#: one stray publisher's message overwrites the real command in a busy reader's queue (seen: a garbage
#: /joint_commands replaced the controller's answer and stalled a lockstep run); readers pick by stamp.
COMMAND_QOS = QosSpec(reliability=Reliability.RELIABLE, durability=Durability.VOLATILE, depth=10)
EVENT_QOS = QosSpec(reliability=Reliability.RELIABLE, durability=Durability.VOLATILE, depth=10)
LATCHED_QOS = QosSpec(reliability=Reliability.RELIABLE, durability=Durability.TRANSIENT_LOCAL, depth=1)
#: Status topics: latched, and the last 100 kept for a recorder that matches late (a node's first
#: statuses predate the recorder's match when the node starts after it, e.g. the controller in lockstep).
STATUS_QOS = QosSpec(reliability=Reliability.RELIABLE, durability=Durability.TRANSIENT_LOCAL, depth=1, keep=100)
#: What rclpy's TimeSource subscribes with is best-effort depth 1; a reliable writer matches it.
CLOCK_QOS = QosSpec(reliability=Reliability.RELIABLE, durability=Durability.VOLATILE, depth=1)


@dataclass(frozen=True, kw_only=True)
class TopicSpec:
    """One topic of the contract. ``rate_hz`` is the default publish rate (None: on change / once)."""
    name: str
    type_name: str          # ROS 2 interface name, 'pkg/msg/Name'
    qos: QosSpec
    rate_hz: float | None
    units: str
    frame: str
    publisher: str
    description: str
    rate_note: str = 'on change'   # shown in tables when rate_hz is None

    def msg_class(self):
        """The message class (imports the message package on first use)."""
        return msg_class(self.type_name)

    @property
    def type_short(self) -> str:
        """'pkg/Name', the spelling the ROS docs and DESIGN use."""
        pkg, _, name = self.type_name.split('/')
        return f'{pkg}/{name}'


def msg_class(type_name: str):
    """The Python class of interface ``pkg/msg/Name``; raises ValueError for an unknown name."""
    try:
        pkg, kind, name = type_name.split('/')
        return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
    except (ValueError, ImportError, AttributeError) as exc:
        raise ValueError(f'unknown message type {type_name!r}: {exc}') from exc


def force_topic(sensor: str) -> str:
    """The per-sensor wrench topic, /force/<sensor>."""
    if sensor not in FORCE_SENSORS:
        raise ValueError(f'unknown force sensor {sensor!r} (known: {", ".join(FORCE_SENSORS)})')
    return f'/force/{sensor}'


JOINT_STATES = TopicSpec(
    name='/joint_states', type_name='sensor_msgs/msg/JointState', qos=STREAM_QOS, rate_hz=500.0,
    units='position rad (joint1: m), velocity rad/s (joint1: m/s), effort N·m (joint1: N)', frame='',
    publisher='sim_hardware', description=f'measured state of the 9 robot joints {JOINT_NAMES[0]}…{JOINT_NAMES[-1]}')
EMG_RAW = TopicSpec(
    name='/emg/raw', type_name='std_msgs/msg/Float64MultiArray', qos=STREAM_QOS, rate_hz=100.0,
    units='µV', frame='',
    publisher='sim_hardware',
    description='raw sEMG block, samples × channels (2 kHz sampling, 20 samples per block); '
                'labels carry t0_ns, dt_ns and channel names')
EMG_ENVELOPE = TopicSpec(
    name='/emg/envelope', type_name='std_msgs/msg/Float64MultiArray', qos=STREAM_QOS, rate_hz=100.0,
    units='µV (RMS)', frame='', publisher='emg_preprocessor',
    description='RMS envelope per channel (eq. 21), a 1 × channels block; labels as /emg/raw')
EMG_TRIGGER = TopicSpec(
    name='/emg/trigger', type_name='sensor_msgs/msg/JointState', qos=STREAM_QOS, rate_hz=100.0,
    units='position: 1 triggered / 0 not; effort: margin min(envelope/threshold) [1]', frame='',
    publisher='emg_preprocessor',
    description='per-movement trigger (eq. 22): name = movements; a movement is on when every '
                'channel of its set is above threshold (margin > 1)')
FORCE_RAW = TopicSpec(
    name='/force/raw', type_name='std_msgs/msg/Float64MultiArray', qos=STREAM_QOS, rate_hz=500.0,
    units='V (bridge output)', frame='', publisher='sim_hardware',
    description=f'raw strain-gauge bridge signals, samples × sensors ({", ".join(FORCE_SENSORS)})')
def sensor_frame(sensor: str) -> str:
    """The URDF frame a force sensor's wrench is expressed in: the cuff it sits on."""
    force_topic(sensor)
    return 'upper_arm_cuff' if sensor.startswith('upper_arm') else 'forearm_cuff'


FORCE_SENSOR_TOPICS = tuple(
    TopicSpec(name=force_topic(s), type_name='geometry_msgs/msg/WrenchStamped', qos=STREAM_QOS,
              rate_hz=500.0, units='N, N·m', frame=sensor_frame(s), publisher='force_sensor_driver',
              description=f'calibrated, tared, filtered {s.replace("_", " ")} force, along the sensor\'s axis '
                          'in its cuff frame')
    for s in FORCE_SENSORS)
HUMAN_ARM_POSE = TopicSpec(
    name='/human/arm_pose', type_name='geometry_msgs/msg/PoseArray', qos=STREAM_QOS, rate_hz=100.0,
    units='m', frame=WORLD_FRAME, publisher='circle_trajectory',
    description='desired human arm pose: poses = shoulder, elbow, wrist (in this order)')
TASK_TARGET = TopicSpec(
    name='/task/target', type_name='geometry_msgs/msg/PointStamped', qos=STREAM_QOS, rate_hz=100.0,
    units='m', frame=WORLD_FRAME, publisher='circle_trajectory', description='where the wrist should be now')
ROBOT_JOINT_TARGETS = TopicSpec(
    name='/robot/joint_targets', type_name='sensor_msgs/msg/JointState', qos=COMMAND_QOS, rate_hz=100.0,
    units='rad (joint1: m)', frame='', publisher='human_robot_ik',
    description='IK solution (eqs. 1-17): positions of the 9 joints')
JOINT_COMMANDS = TopicSpec(
    name='/joint_commands', type_name='sensor_msgs/msg/JointState', qos=COMMAND_QOS, rate_hz=500.0,
    units='effort N·m (joint1: N)', frame='', publisher='controller',
    description='joint torque commands for the 9 joints, in `effort`; position/velocity empty')
CONTROLLER_STATUS = TopicSpec(
    name='/controller/status', type_name='diagnostic_msgs/msg/DiagnosticArray', qos=STATUS_QOS,
    rate_hz=10.0, units='', frame='', publisher='controller',
    description='one DiagnosticStatus: level OK/WARN/ERROR (ERROR = protective stop), message = why, '
                'values: mode, armed, loop (waiting | running), stop_reason, counters of rejected inputs')
CONTROLLER_COMMAND = TopicSpec(
    name='/controller/command', type_name='std_msgs/msg/String', qos=EVENT_QOS, rate_hz=None,
    units='', frame='', publisher='operator (CLI, UI)',
    description="operator command: 'rearm', 'hold', 'stop' or 'mode passive|active'; the effect shows on "
                "/controller/status")
RECORDER_STATUS = TopicSpec(
    name='/recorder/status', type_name='diagnostic_msgs/msg/DiagnosticArray', qos=LATCHED_QOS, rate_hz=1.0,
    units='', frame='', publisher='session_recorder',
    description="one DiagnosticStatus: message = bag path; values per recorded topic: "
                "'<topic>' = '<messages> msgs, <matched publishers> pubs'; also on every (un)match")
ROBOT_DESCRIPTION = TopicSpec(
    name='/robot_description', type_name='std_msgs/msg/String', qos=LATCHED_QOS, rate_hz=None,
    units='', frame='', publisher='sim_hardware', description='the exoskeleton URDF', rate_note='once')
CLOCK = TopicSpec(
    name='/clock', type_name='rosgraph_msgs/msg/Clock', qos=CLOCK_QOS, rate_hz=None,
    units='s', frame='', publisher='sim_hardware / bag_player --clock',
    description='simulation time (only in sim-time runs, use_sim_time:=true)', rate_note='100 Hz of sim time (lockstep)')

TASK_STATUS = TopicSpec(
    name='/task/status', type_name='std_msgs/msg/String', qos=STATUS_QOS, rate_hz=None,
    units='', frame='', publisher='circle_trajectory',
    description="task progress: 'waiting' (start pose held during calibration), 'running lap k/N', "
                "'done' (end pose held)")

SIM_HUMAN_POSE = TopicSpec(
    name='/sim/human_pose', type_name='geometry_msgs/msg/PoseArray', qos=STREAM_QOS, rate_hz=100.0,
    units='m', frame=WORLD_FRAME, publisher='sim_hardware',
    description='true simulated human arm pose: poses = shoulder, elbow, wrist (ground truth for metrics; '
                'a real robot has none)')

FORCE_INTERACTION_TORQUE = TopicSpec(
    name='/force/interaction_torque', type_name='sensor_msgs/msg/JointState', qos=STREAM_QOS, rate_hz=500.0,
    units='effort N·m (joint1: N)', frame='', publisher='force_sensor_driver',
    description='interaction torque τ = Σ Jᵢᵀ Fᵢ of the trusted cuff forces, per joint, in `effort`; '
                'header.stamp = stamp of the /force/raw sample it came from')
FORCE_STATUS = TopicSpec(
    name='/force/status', type_name='diagnostic_msgs/msg/DiagnosticArray', qos=STATUS_QOS, rate_hz=None,
    units='', frame='', publisher='force_sensor_driver',
    description='one DiagnosticStatus: level OK / WARN (taring, no URDF yet) / ERROR (a sensor saturated or '
                'overloaded); values: tare, model, <sensor> = ok|overload|saturated, excluded (from τ)')
EMG_STATUS = TopicSpec(
    name='/emg/status', type_name='diagnostic_msgs/msg/DiagnosticArray', qos=STATUS_QOS, rate_hz=None,
    units='', frame='', publisher='emg_preprocessor',
    description='one DiagnosticStatus: level OK / WARN (calibrating, calibration failed) / ERROR (an '
                'electrode fault); values: calibration, thresholds, <channel> = ok|flat|rail|mains_hum, blocked')

TOPICS: tuple[TopicSpec, ...] = (
    JOINT_STATES, EMG_RAW, EMG_ENVELOPE, EMG_TRIGGER, FORCE_RAW, *FORCE_SENSOR_TOPICS, HUMAN_ARM_POSE,
    TASK_TARGET, TASK_STATUS, ROBOT_JOINT_TARGETS, JOINT_COMMANDS, CONTROLLER_STATUS, CONTROLLER_COMMAND,
    ROBOT_DESCRIPTION, CLOCK, SIM_HUMAN_POSE, FORCE_INTERACTION_TORQUE, FORCE_STATUS, EMG_STATUS, RECORDER_STATUS)
_BY_NAME = {t.name: t for t in TOPICS}


def topic(name: str) -> TopicSpec:
    """The contract entry for topic ``name``; raises KeyError naming the known topics."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f'{name!r} is not a contract topic (known: {", ".join(_BY_NAME)})') from None


def markdown_table(topics: tuple[TopicSpec, ...] = TOPICS) -> str:
    """The README's topic table, generated from the records above."""
    def rate(t: TopicSpec) -> str:
        return t.rate_note if t.rate_hz is None else f'{t.rate_hz:g} Hz'
    lines = ['| topic | type | QoS | rate | units | frame | publisher | content |',
             '|---|---|---|---|---|---|---|---|']
    for t in topics:
        lines.append(f'| `{t.name}` | `{t.type_short}` | {t.qos.describe()} | {rate(t)} | {t.units or "–"} | '
                     f'{t.frame or "–"} | {t.publisher} | {t.description} |')
    return '\n'.join(lines)
