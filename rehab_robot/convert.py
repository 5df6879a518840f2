"""Messages <-> core types: the only module that knows both ROS messages and the core's numpy arrays.

Every ``*_from_msg`` function validates what it reads and raises :class:`InvalidInput` (naming the
field and the offending value) for non-finite numbers, wrong sizes, unknown, missing or duplicate
joint names, wrong frames and malformed layouts; a node catches it, logs it and drops the message.
Every ``*_msg`` builder validates its inputs the same way, so nothing malformed leaves a node.

Time: ``builtin_interfaces/Time`` <-> float seconds [s] (resolution ~0.25 µs at today's Unix time,
enough for 2 kHz samples) or integer nanoseconds where exactness matters (bag timestamps, sample
blocks).

Sample blocks (/emg/raw, /emg/envelope, /force/raw) are ``std_msgs/Float64MultiArray`` with a 2-D
row-major layout: ``dim[0]`` = samples, label ``"samples t0_ns=<int> dt_ns=<int>"``; ``dim[1]`` =
channels, label ``"channels <name>,<name>,…"``. Channel names must not contain commas or spaces.
"""
from __future__ import annotations

import struct

import array
import re
from dataclasses import dataclass

import numpy as np

from .core.dh import JOINT_NAMES
from .core.errors import InvalidInput
from .graph import ARM_POSE_POINTS, WORLD_FRAME

NS_PER_S = 1_000_000_000
_INT32_MAX = 2**31 - 1


# ---------------------------------------------------------------------------------------- time

def ns_to_stamp(ns: int):
    """``builtin_interfaces/Time`` for ``ns`` [ns] since the clock's epoch (must be ≥ 0)."""
    from builtin_interfaces.msg import Time
    if not isinstance(ns, (int, np.integer)) or not 0 <= ns <= _INT32_MAX * NS_PER_S:
        raise InvalidInput('stamp [ns]', ns, f'must be an integer within [0, {_INT32_MAX * NS_PER_S}]')
    sec, nanosec = divmod(int(ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def stamp_to_ns(stamp) -> int:
    """Nanoseconds [ns] of a ``builtin_interfaces/Time``."""
    if not 0 <= stamp.nanosec < NS_PER_S:
        raise InvalidInput('stamp.nanosec', stamp.nanosec, f'must be within [0, {NS_PER_S})')
    return stamp.sec * NS_PER_S + stamp.nanosec


def seconds_to_stamp(t: float):
    """``builtin_interfaces/Time`` for ``t`` [s] (finite, ≥ 0), rounded to the nearest ns."""
    if not 0.0 <= t <= _INT32_MAX:
        raise InvalidInput('stamp [s]', t, f'must be a finite time within [0, {_INT32_MAX}] s')
    return ns_to_stamp(round(t * NS_PER_S))


def stamp_to_seconds(stamp) -> float:
    """Seconds [s] of a ``builtin_interfaces/Time``."""
    return stamp_to_ns(stamp) / NS_PER_S


def clock_msg(t: float):
    """``rosgraph_msgs/Clock`` at ``t`` [s]."""
    from rosgraph_msgs.msg import Clock
    return Clock(clock=seconds_to_stamp(t))


def clock_seconds(msg) -> float:
    """The time [s] a ``rosgraph_msgs/Clock`` carries."""
    return stamp_to_seconds(msg.clock)


def _header(stamp: float, frame_id: str):
    from std_msgs.msg import Header
    return Header(stamp=seconds_to_stamp(stamp), frame_id=frame_id)


def _check_frame(what: str, header, expected: str | None) -> None:
    if expected is not None and header.frame_id != expected:
        raise InvalidInput(f'{what}.header.frame_id', header.frame_id, f'must be {expected!r} (no tf here)')


# ------------------------------------------------------------------------------------- vectors

def _float_array(values) -> array.array:
    out = array.array('d')
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


def _vector(what: str, values, size: int | None = None) -> np.ndarray:
    """``values`` as a finite 1-D float array (of ``size`` elements when given)."""
    try:
        vec = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(what, values, f'must be numbers: {exc}') from None
    if vec.ndim != 1:
        raise InvalidInput(what, values, f'must be one-dimensional, got shape {vec.shape}')
    if size is not None and vec.size != size:
        raise InvalidInput(what, values, f'must have {size} elements, got {vec.size}')
    if not np.isfinite(vec).all():
        raise InvalidInput(what, values, 'must be finite (no NaN or infinity)')
    return vec


def _xyz(what: str, values) -> np.ndarray:
    return _vector(what, values, 3)


def _names(what: str, names, expected: tuple[str, ...] | None) -> list[str]:
    names = list(names)
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InvalidInput(what, dup, 'duplicate names')
    if expected is not None:
        unknown = sorted(set(names) - set(expected))
        missing = [n for n in expected if n not in names]
        if unknown:
            raise InvalidInput(what, unknown, f'unknown names (known: {", ".join(expected)})')
        if missing:
            raise InvalidInput(what, missing, 'missing names')
    return names


# --------------------------------------------------------------------------------- joint state

@dataclass(frozen=True, kw_only=True)
class JointSample:
    """Joint values at ``stamp`` [s], ordered like ``names``; a field is None when absent."""
    stamp: float
    names: tuple[str, ...]
    position: np.ndarray | None
    velocity: np.ndarray | None
    effort: np.ndarray | None


def joint_state_msg(stamp: float, *, names: tuple[str, ...] = JOINT_NAMES, position=None, velocity=None,
                    effort=None):
    """``sensor_msgs/JointState`` with the given arrays (each of len(names), or None to leave empty).

    Units: position [rad, m], velocity [rad/s, m/s], effort [N·m, N].
    """
    from sensor_msgs.msg import JointState
    names = _names('names', names, None)
    msg = JointState(header=_header(stamp, ''), name=names)
    for field in ('position', 'velocity', 'effort'):
        values = locals()[field]
        if values is not None:
            setattr(msg, field, _float_array(_vector(field, values, len(names))))
    return msg


def joint_state_from_msg(msg, *, names: tuple[str, ...] = JOINT_NAMES,
                         require: tuple[str, ...] = ('position',)) -> JointSample:
    """A JointState's arrays reordered to ``names``; fields in ``require`` must be filled.

    Raises InvalidInput for unknown, missing or duplicate names, arrays whose length is neither
    0 nor len(name), a required field left empty, or non-finite values.
    """
    if tuple(msg.name) == names:
        got, order = names, None         # the common case: the publisher's order is ours
    else:
        got = _names('name', msg.name, names)
        order = [got.index(n) for n in names]
    fields = {}
    for field in ('position', 'velocity', 'effort'):
        values = getattr(msg, field)
        if len(values) == 0:
            if field in require:
                raise InvalidInput(field, [], f'must hold {len(names)} values')
            fields[field] = None
            continue
        vec = _vector(field, values, len(got))
        fields[field] = vec.copy() if order is None else vec[order]
    return JointSample(stamp=stamp_to_seconds(msg.header.stamp), names=tuple(names), **fields)


def refill_effort_msg(msg, stamp_ns: int, effort) -> None:
    """Overwrite, in place, the stamp [ns] and ``effort`` [N·m, N] (one value per name) of a JointState
    built by :func:`joint_state_msg` (names and other fields kept); cheaper than a new message."""
    values = _vector('effort', effort, len(msg.name))
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.effort = _float_array(values)


def refill_joint_state_msg(msg, stamp_ns: int, *, position, velocity, effort) -> None:
    """Overwrite, in place, the stamp [ns] and the three arrays (one value per name each) of a JointState
    built by :func:`joint_state_msg` with all three filled; names kept. Cheaper than a new message at 500 Hz."""
    n = len(msg.name)
    arrays = [_float_array(_vector(field, values, n))
              for field, values in (('position', position), ('velocity', velocity), ('effort', effort))]
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.position, msg.velocity, msg.effort = arrays


def joint_command_msg(stamp: float, effort, *, names: tuple[str, ...] = JOINT_NAMES):
    """/joint_commands message: torques [N·m] (force [N] for the prismatic joint1) in ``effort``."""
    return joint_state_msg(stamp, names=names, effort=effort)


def joint_command_from_msg(msg, *, names: tuple[str, ...] = JOINT_NAMES) -> JointSample:
    """A /joint_commands message's efforts, ordered like ``names`` (effort required)."""
    return joint_state_from_msg(msg, names=names, require=('effort',))


# ------------------------------------------------------------------------------- sample blocks

@dataclass(frozen=True, kw_only=True)
class SampleBlock:
    """``data[i, c]`` is channel ``channels[c]`` at time ``t0_ns + i·dt_ns`` [ns]."""
    t0_ns: int
    dt_ns: int
    channels: tuple[str, ...]
    data: np.ndarray

    def __post_init__(self) -> None:
        if not isinstance(self.t0_ns, (int, np.integer)) or not 0 <= self.t0_ns:
            raise InvalidInput('t0_ns', self.t0_ns, 'must be an integer ≥ 0')
        if not isinstance(self.dt_ns, (int, np.integer)) or not 0 < self.dt_ns:
            raise InvalidInput('dt_ns', self.dt_ns, 'must be an integer > 0')
        if not self.channels:
            raise InvalidInput('channels', self.channels, 'need at least one channel')
        for name in self.channels:
            if not name or not _CHANNEL_NAME.fullmatch(name):
                raise InvalidInput('channels', name, 'a channel name is letters, digits, _ - . only')
        _names('channels', self.channels, None)
        data = np.asarray(self.data, dtype=np.float64)
        if data.ndim != 2 or data.shape[1] != len(self.channels) or data.shape[0] == 0:
            raise InvalidInput('data', data.shape, f'must be samples × {len(self.channels)} channels, '
                                                   'at least one sample')
        if not np.all(np.isfinite(data)):
            raise InvalidInput('data', data, 'must be finite (no NaN or infinity)')
        object.__setattr__(self, 'data', data)

    @property
    def times_ns(self) -> np.ndarray:
        """Sample times [ns] (int64, exact)."""
        return self.t0_ns + self.dt_ns * np.arange(self.data.shape[0], dtype=np.int64)


_CHANNEL_NAME = re.compile(r'[A-Za-z0-9_.\-]+')
_SAMPLES_LABEL = re.compile(r'samples t0_ns=(\d+) dt_ns=(\d+)')


def block_msg(block: SampleBlock):
    """``std_msgs/Float64MultiArray`` for a sample block (layout in the module docstring)."""
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
    n, c = block.data.shape
    layout = MultiArrayLayout(dim=[
        MultiArrayDimension(label=f'samples t0_ns={int(block.t0_ns)} dt_ns={int(block.dt_ns)}',
                            size=n, stride=n * c),
        MultiArrayDimension(label='channels ' + ','.join(block.channels), size=c, stride=c),
    ], data_offset=0)
    return Float64MultiArray(layout=layout, data=_float_array(block.data.ravel()))


def refill_block_msg(msg, t0_ns: int, data) -> None:
    """Overwrite, in place, the start time [ns] and the samples of a Float64MultiArray built by
    :func:`block_msg` (channels, period and the number of samples kept); cheaper than a new message."""
    dims = msg.layout.dim
    n, c = dims[0].size, dims[1].size
    values = np.asarray(data, dtype=np.float64)
    if values.shape != (n, c):
        raise InvalidInput('data', values.shape, f'must be {n} samples × {c} channels, as the message was built')
    if not np.isfinite(values).all():
        raise InvalidInput('data', values, 'must be finite (no NaN or infinity)')
    if not isinstance(t0_ns, (int, np.integer)) or not 0 <= t0_ns:
        raise InvalidInput('t0_ns', t0_ns, 'must be an integer ≥ 0')
    dt_ns = _SAMPLES_LABEL.fullmatch(dims[0].label)[2]
    dims[0].label = f'samples t0_ns={int(t0_ns)} dt_ns={dt_ns}'
    msg.data = _float_array(values.ravel())


def block_from_msg(msg, *, channels: tuple[str, ...] | None = None) -> SampleBlock:
    """The sample block a Float64MultiArray carries, columns reordered to ``channels`` when given."""
    dims = msg.layout.dim
    if len(dims) != 2:
        raise InvalidInput('layout.dim', len(dims), 'must have 2 dimensions (samples, channels)')
    match = _SAMPLES_LABEL.fullmatch(dims[0].label)
    if match is None:
        raise InvalidInput('layout.dim[0].label', dims[0].label, "must be 'samples t0_ns=<int> dt_ns=<int>'")
    if not dims[1].label.startswith('channels '):
        raise InvalidInput('layout.dim[1].label', dims[1].label, "must be 'channels <name>,<name>,…'")
    names = tuple(dims[1].label[len('channels '):].split(','))
    n, c = dims[0].size, dims[1].size
    if c != len(names) or dims[1].stride != c or dims[0].stride != n * c or msg.layout.data_offset != 0:
        raise InvalidInput('layout', [(d.label, d.size, d.stride) for d in dims],
                           f'inconsistent sizes/strides for {len(names)} named channels, data_offset 0')
    if len(msg.data) != n * c:
        raise InvalidInput('data', len(msg.data), f'must hold {n} × {c} = {n * c} values')
    data = np.frombuffer(msg.data, dtype=np.float64).reshape(n, c) if n * c else np.empty((0, c))
    block = SampleBlock(t0_ns=int(match[1]), dt_ns=int(match[2]), channels=names, data=data)
    if channels is None:
        return block
    got = _names('channels', names, channels)
    order = [got.index(name) for name in channels]
    return SampleBlock(t0_ns=block.t0_ns, dt_ns=block.dt_ns, channels=tuple(channels),
                       data=block.data[:, order])


# ------------------------------------------------------------------------------------ geometry

@dataclass(frozen=True, kw_only=True)
class ArmPose:
    """Human arm pivots [m] in ``world`` at ``stamp`` [s]."""
    stamp: float
    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray


def arm_pose_msg(stamp: float, shoulder, elbow, wrist, *, frame_id: str = WORLD_FRAME):
    """``geometry_msgs/PoseArray``: poses = shoulder, elbow, wrist [m]; orientations identity."""
    from geometry_msgs.msg import Point, Pose, PoseArray
    poses = []
    for name, xyz in zip(ARM_POSE_POINTS, (shoulder, elbow, wrist)):
        x, y, z = _xyz(name, xyz)
        poses.append(Pose(position=Point(x=float(x), y=float(y), z=float(z))))
    return PoseArray(header=_header(stamp, frame_id), poses=poses)


def arm_pose_from_msg(msg, *, frame_id: str | None = WORLD_FRAME) -> ArmPose:
    """The (shoulder, elbow, wrist) positions [m] of a PoseArray (exactly 3 poses, in ``frame_id``)."""
    _check_frame('arm_pose', msg.header, frame_id)
    if len(msg.poses) != len(ARM_POSE_POINTS):
        raise InvalidInput('arm_pose.poses', len(msg.poses), 'must hold 3 poses: shoulder, elbow, wrist')
    points = {name: _xyz(f'arm_pose.{name}', (p.position.x, p.position.y, p.position.z))
              for name, p in zip(ARM_POSE_POINTS, msg.poses)}
    return ArmPose(stamp=stamp_to_seconds(msg.header.stamp), **points)


def wrist_orientation_from_msg(msg) -> np.ndarray:
    """The wrist pose's orientation (x, y, z, w) of an /human/arm_pose PoseArray: the hand's rotation from
    its neutral posture (identity = neutral; see core.wrist_orientation, which checks the unit norm)."""
    if len(msg.poses) != len(ARM_POSE_POINTS):
        raise InvalidInput('arm_pose.poses', len(msg.poses), 'must hold 3 poses: shoulder, elbow, wrist')
    o = msg.poses[2].orientation
    return _vector('arm_pose.wrist.orientation', (o.x, o.y, o.z, o.w), 4)


def task_status_msg(text: str):
    """/task/status message ('waiting', 'running lap k/N' or 'done'; core.task_schedule)."""
    from std_msgs.msg import String

    from .core.task_schedule import parse_status
    parse_status(text)
    return String(data=text)


def task_status_from_msg(msg):
    """The core.task_schedule.TaskStatus of a /task/status message."""
    from .core.task_schedule import parse_status
    return parse_status(msg.data)


def point_msg(stamp: float, xyz, *, frame_id: str = WORLD_FRAME):
    """``geometry_msgs/PointStamped`` at ``xyz`` [m]."""
    from geometry_msgs.msg import Point, PointStamped
    x, y, z = _xyz('point', xyz)
    return PointStamped(header=_header(stamp, frame_id), point=Point(x=float(x), y=float(y), z=float(z)))


def point_from_msg(msg, *, frame_id: str | None = WORLD_FRAME) -> tuple[float, np.ndarray]:
    """(stamp [s], xyz [m]) of a PointStamped in ``frame_id``."""
    _check_frame('point', msg.header, frame_id)
    p = msg.point
    return stamp_to_seconds(msg.header.stamp), _xyz('point', (p.x, p.y, p.z))


def wrench_msg(stamp: float, force, torque, *, frame_id: str):
    """``geometry_msgs/WrenchStamped``: force [N] and torque [N·m] in ``frame_id``."""
    from geometry_msgs.msg import Vector3, Wrench, WrenchStamped
    f, t = _xyz('force', force), _xyz('torque', torque)
    return WrenchStamped(header=_header(stamp, frame_id), wrench=Wrench(
        force=Vector3(x=float(f[0]), y=float(f[1]), z=float(f[2])),
        torque=Vector3(x=float(t[0]), y=float(t[1]), z=float(t[2]))))


def refill_wrench_msg(msg, stamp_ns: int, force) -> None:
    """Overwrite, in place, the stamp [ns] and force [N] of a WrenchStamped built by :func:`wrench_msg`
    (frame and torque kept). For streams of hundreds of Hz: ~8× cheaper than building a new message;
    safe to reuse once published (``publish`` serialises at once)."""
    x, y, z = _xyz('force', force).tolist()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    f = msg.wrench.force
    f.x, f.y, f.z = x, y, z


def wrench_from_msg(msg, *, frame_id: str | None = None) -> tuple[float, np.ndarray, np.ndarray]:
    """(stamp [s], force [N], torque [N·m]) of a WrenchStamped (frame checked when given)."""
    _check_frame('wrench', msg.header, frame_id)
    f, t = msg.wrench.force, msg.wrench.torque
    return (stamp_to_seconds(msg.header.stamp), _xyz('wrench.force', (f.x, f.y, f.z)),
            _xyz('wrench.torque', (t.x, t.y, t.z)))


# ---------------------------------------------------------------------------------- EMG trigger

@dataclass(frozen=True, kw_only=True)
class TriggerState:
    """Per-movement EMG trigger at ``stamp`` [s] (eq. 22); margin = min over the set of envelope/threshold."""
    stamp: float
    movements: tuple[str, ...]
    triggered: np.ndarray   # bool
    margin: np.ndarray      # [1]


def trigger_msg(stamp: float, movements: tuple[str, ...], triggered, margin):
    """/emg/trigger message: JointState with name = movements, position = 1/0, effort = margin [1]."""
    trig = np.asarray(triggered)
    if trig.dtype != np.bool_:
        raise InvalidInput('triggered', triggered, 'must be booleans')
    margin = _vector('margin', margin, len(movements))
    return joint_state_msg(stamp, names=tuple(movements), position=trig.astype(np.float64), effort=margin)


def trigger_from_msg(msg, *, movements: tuple[str, ...] | None = None) -> TriggerState:
    """The trigger state of an /emg/trigger message (movements reordered when given)."""
    names = tuple(msg.name) if movements is None else tuple(movements)
    sample = joint_state_from_msg(msg, names=names, require=('position', 'effort'))
    if not np.all((sample.position == 0.0) | (sample.position == 1.0)):
        raise InvalidInput('position', sample.position, 'trigger states must be 0 or 1')
    return TriggerState(stamp=sample.stamp, movements=names, triggered=sample.position == 1.0,
                        margin=sample.effort)


# ---------------------------------------------------------------------------- controller status

def controller_command_msg(text: str):
    """/controller/command message ('rearm', 'hold', 'stop' or 'mode <name>')."""
    from std_msgs.msg import String
    parse_controller_command(text)
    return String(data=text)


def parse_controller_command(text: str) -> tuple[str, str | None]:
    """('rearm' | 'hold' | 'stop' | 'mode', argument or None) of a controller command; InvalidInput otherwise.

    'stop' latches an operator protective stop (the controller's e-stop button)."""
    words = text.split()
    if words in (['rearm'], ['hold'], ['stop']):
        return words[0], None
    if len(words) == 2 and words[0] == 'mode' and _CHANNEL_NAME.fullmatch(words[1]):
        return 'mode', words[1]
    raise InvalidInput('controller command', text, "must be 'rearm', 'hold', 'stop' or 'mode <name>'")


def controller_status_msg(stamp: float, *, level: int, mode: str, armed: bool, stop_reason: str = '',
                          message: str = ''):
    """/controller/status message: one DiagnosticStatus named 'controller'.

    ``level`` is diagnostic_msgs' OK (0), WARN (1), ERROR (2: protective stop) or STALE (3).
    """
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from std_msgs.msg import Header
    if level not in (0, 1, 2, 3):
        raise InvalidInput('level', level, 'must be 0 (OK), 1 (WARN), 2 (ERROR) or 3 (STALE)')
    status = DiagnosticStatus(level=bytes([level]), name='controller', message=message, hardware_id='rehab_robot',
                              values=[KeyValue(key='mode', value=mode),
                                      KeyValue(key='armed', value='true' if armed else 'false'),
                                      KeyValue(key='stop_reason', value=stop_reason)])
    return DiagnosticArray(header=Header(stamp=seconds_to_stamp(stamp)), status=[status])



# ------------------------------------------------------------------------------ node diagnostics

DIAGNOSTIC_LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}


@dataclass(frozen=True, kw_only=True)
class NodeStatus:
    """One DiagnosticStatus of a node's status topic (/emg/status, /force/status)."""
    stamp: float
    name: str
    level: int
    message: str
    values: dict[str, str]


def status_msg(stamp: float, *, name: str, level: int, message: str, values: dict[str, str]):
    """``diagnostic_msgs/DiagnosticArray`` holding one DiagnosticStatus (``level`` 0 OK, 1 WARN,
    2 ERROR, 3 STALE; ``values`` key → text, in the given order)."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from std_msgs.msg import Header
    if level not in DIAGNOSTIC_LEVELS:
        raise InvalidInput('level', level, 'must be 0 (OK), 1 (WARN), 2 (ERROR) or 3 (STALE)')
    bad = [k for k, v in values.items() if not isinstance(k, str) or not isinstance(v, str)]
    if bad:
        raise InvalidInput('status values', bad, 'keys and values must be strings')
    status = DiagnosticStatus(level=bytes([level]), name=name, message=message, hardware_id='rehab_robot',
                              values=[KeyValue(key=k, value=v) for k, v in values.items()])
    return DiagnosticArray(header=Header(stamp=seconds_to_stamp(stamp)), status=[status])


def status_from_msg(msg) -> NodeStatus:
    """The single DiagnosticStatus of a node status message."""
    if len(msg.status) != 1:
        raise InvalidInput('status', len(msg.status), 'must hold exactly one DiagnosticStatus')
    s = msg.status[0]
    level = s.level[0] if isinstance(s.level, (bytes, bytearray)) else int(s.level)
    if level not in DIAGNOSTIC_LEVELS:
        raise InvalidInput('status.level', level, 'must be 0, 1, 2 or 3')
    return NodeStatus(stamp=stamp_to_seconds(msg.header.stamp), name=s.name, level=level, message=s.message,
                      values={kv.key: kv.value for kv in s.values})


# ------------------------------------------------------------------------------ stamps, strings

def with_stamp_ns(msg, ns: int):
    """``msg`` with ``header.stamp`` set to exactly ``ns`` [ns] (a float-seconds stamp at today's Unix
    time is only good to ~0.2 µs; a publisher whose stamps must match integer sample times uses this)."""
    msg.header.stamp = ns_to_stamp(ns)
    return msg


def robot_description_msg(urdf: str):
    """/robot_description message: the URDF text (must look like a ``<robot>`` document)."""
    from std_msgs.msg import String
    if not isinstance(urdf, str) or '<robot' not in urdf:
        raise InvalidInput('robot_description', str(urdf)[:60], 'must be URDF text with a <robot> element')
    return String(data=urdf)


# ----------------------------------------------------------------------------- recorder status

@dataclass(frozen=True, kw_only=True)
class RecorderStatus:
    """What the recorder reports: its bag, and per topic (messages recorded, publishers matched)."""
    bag: str
    topics: dict[str, tuple[int, int]]


_RECORDER_VALUE = re.compile(r'(\d+) msgs, (\d+) pubs')


def recorder_status_msg(stamp: float, status: RecorderStatus):
    """/recorder/status message: one DiagnosticStatus named 'session_recorder', message = bag path."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from std_msgs.msg import Header
    values = [KeyValue(key=topic, value=f'{count} msgs, {pubs} pubs') for topic, (count, pubs) in status.topics.items()]
    return DiagnosticArray(header=Header(stamp=seconds_to_stamp(stamp)), status=[DiagnosticStatus(
        level=bytes([0]), name='session_recorder', message=status.bag, hardware_id='rehab_robot', values=values)])


def recorder_status_from_msg(msg) -> RecorderStatus:
    """The RecorderStatus a /recorder/status message carries."""
    if len(msg.status) != 1:
        raise InvalidInput('status', len(msg.status), 'must hold one DiagnosticStatus')
    topics = {}
    for kv in msg.status[0].values:
        match = _RECORDER_VALUE.fullmatch(kv.value)
        if match is None:
            raise InvalidInput(f'status[{kv.key}]', kv.value, "must read '<n> msgs, <m> pubs'")
        topics[kv.key] = (int(match[1]), int(match[2]))
    return RecorderStatus(bag=msg.status[0].message, topics=topics)


# ------------------------------------------------------------------------------ EMG thresholds text

def parse_thresholds(text: str) -> dict[str, float]:
    """EMG thresholds as text, 'ch=µV, ch=µV, …' (the emg_preprocessor parameter and /emg/status value)
    → {channel: threshold [µV]}; '' → {}. ValueError on malformed text."""
    out: dict[str, float] = {}
    for item in filter(None, (part.strip() for part in text.split(','))):
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise ValueError(f"'{item}' is not channel=µV")
        number = float(value)
        if not 0.0 < number < 1e4:
            raise ValueError(f'{name.strip()} = {number!r} must be within (0, 10000) µV')
        out[name.strip()] = number
    return out


def header_stamp_ns(raw: bytes) -> int:
    """header.stamp [ns] of a serialised message whose first field is a std_msgs/Header, read from its
    bytes without deserialising it (int32 sec, uint32 nanosec after the 4-byte CDR encapsulation header,
    in the byte order it names: odd id = little endian), unchecked: for ordering and picking (the session
    monitor, the /tf derivation)."""
    if len(raw) < 12:
        raise InvalidInput('CDR message', f'{len(raw)} bytes', 'is too short to hold a header stamp')
    sec, nanosec = struct.unpack_from('<iI' if raw[1] & 1 else '>iI', raw, 4)
    return sec * NS_PER_S + nanosec
