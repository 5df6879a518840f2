"""A recorded session as arrays: read a bag once (rosbags, or salvage when it is damaged) into time series.

Times are seconds since the first message of the bag (its first log time). Stamped messages are
placed at their header stamp (the time of the data), headerless ones at their log time, sample
blocks at their t0_ns label (graph.py). A topic whose stamps are on another clock than the log
times (more than an hour apart) falls back to log times. Every message is checked by convert.py;
a malformed one is skipped and counted per topic, never guessed at.
"""
from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from .. import convert, graph
from ..bag.metadata import read_metadata
from ..bag.reader import BagMessage
from ..core.dh import JOINT_NAMES
from ..core.errors import InvalidInput, RehabRobotError
from ..core.task_schedule import TaskPhase, TaskStatus

NS = 1_000_000_000
CLOCK_MISMATCH_NS = 3600 * NS
#: What the report reads; raw EMG/force blocks, commands to the IK and /clock are left undeserialised.
WANTED = (graph.JOINT_STATES, graph.SIM_HUMAN_POSE, graph.HUMAN_ARM_POSE, graph.TASK_TARGET, graph.TASK_STATUS,
          graph.EMG_ENVELOPE, graph.EMG_TRIGGER, graph.EMG_STATUS, *graph.FORCE_SENSOR_TOPICS,
          graph.FORCE_INTERACTION_TORQUE, graph.JOINT_COMMANDS, graph.CONTROLLER_STATUS, graph.ROBOT_DESCRIPTION)
CONTRACT_NAMES = frozenset(t.name for t in graph.TOPICS)


class ReportInputError(RehabRobotError):
    """A bag the report cannot use at all (not a bag, not a session, unreadable); the message says why."""


@dataclass(frozen=True, kw_only=True)
class ArmSeries:
    """Shoulder, elbow, wrist [m] (each N×3, world) at times ``t`` [s]."""
    t: np.ndarray
    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray


@dataclass(frozen=True, kw_only=True)
class Series:
    """N samples of named columns at times ``t`` [s]: ``values`` N×len(names)."""
    t: np.ndarray
    names: tuple[str, ...]
    values: np.ndarray


@dataclass(frozen=True, kw_only=True)
class StatusSample:
    """One DiagnosticStatus: time [s], level (0 OK … 3 STALE), message, key → value."""
    t: float
    level: int
    message: str
    values: dict[str, str]


@dataclass(kw_only=True)
class SessionData:
    """Everything the report uses of one bag (None / empty when the topic was not recorded)."""
    bag: Path
    name: str
    start_ns: int
    duration: float                           # [s] first to last message read
    started_utc: str                          # ISO time the session started ('' if unknown)
    topics_in_bag: dict[str, str]             # name → type of every topic the bag declares
    counts: dict[str, int] = field(default_factory=dict)    # messages used per topic
    skipped: dict[str, str] = field(default_factory=dict)   # topic → 'n malformed: first problem'
    reader: str = 'rosbags'
    complete: bool = True
    read_note: str = ''
    sim_pose: ArmSeries | None = None
    desired_pose: ArmSeries | None = None
    joints: Series | None = None              # positions [m | rad], JOINT_NAMES
    joint_commands: Series | None = None      # effort [N | N·m]
    interaction_torque: Series | None = None  # effort [N | N·m]
    target: Series | None = None              # x, y, z [m]
    task_status: list[tuple[float, str]] = field(default_factory=list)
    envelope: Series | None = None            # [µV] per channel
    triggers: Series | None = None            # 1/0 per movement
    emg_thresholds: dict[str, float] = field(default_factory=dict)   # [µV] from /emg/status
    forces: dict[str, Series] = field(default_factory=dict)          # sensor → fx fy fz [N]
    controller: list[StatusSample] = field(default_factory=list)
    urdf: str | None = None

    @property
    def running_laps(self) -> int:
        """The number of laps/trials the task announced ('running lap k/N' → N; 0 if none)."""
        laps = [task_status(text).laps for _, text in self.task_status]
        return max(laps, default=0)


# --------------------------------------------------------------------------------------- locating

def locate_bag(path: os.PathLike | str) -> tuple[Path, Path]:
    """(bag directory, its MCAP file) for a bag directory or its .mcap file; ReportInputError otherwise."""
    from ..bag.writer import mcap_path
    path = Path(path)
    if not path.exists():
        raise ReportInputError(f'{path}: no such file or directory')
    if path.is_file():
        if path.suffix != '.mcap':
            raise ReportInputError(f'{path} is not a bag: expected a bag directory (metadata.yaml + .mcap) '
                                   'or an .mcap file')
        return path.parent, path
    candidate = mcap_path(path)
    if candidate.is_file():
        return path, candidate
    files = sorted(path.glob('*.mcap'))
    if len(files) == 1:
        return path, files[0]
    if not files:
        raise ReportInputError(f'{path} is not a bag: it holds no .mcap file (a rosbag2 MCAP bag is a '
                               'directory with metadata.yaml and <name>_0.mcap)')
    raise ReportInputError(f'{path}: several .mcap files ({", ".join(f.name for f in files)}); '
                           'split bags are not supported, pass one file')


# ---------------------------------------------------------------------------------------- reading

ProgressFn = Callable[[float, str], None]


def load_session(path: os.PathLike | str, *, progress: ProgressFn | None = None) -> SessionData:
    """Read one session bag; damaged bags are read as far as they are readable (``complete`` False)."""
    bag_dir, mcap_file = locate_bag(path)
    progress = progress or (lambda fraction, text: None)
    meta = read_metadata(bag_dir)
    try:
        return _read_with_rosbags(bag_dir, mcap_file, meta, progress)
    except _RosbagsFailed as failure:
        return _read_salvaged(bag_dir, mcap_file, meta, progress, str(failure))


class _RosbagsFailed(Exception):
    pass


def _read_with_rosbags(bag_dir: Path, mcap_file: Path, meta: dict | None, progress: ProgressFn) -> SessionData:
    from ..bag.reader import bag_topics, read_messages
    if meta is None:
        raise _RosbagsFailed('metadata.yaml is missing or unreadable')
    try:
        declared = bag_topics(bag_dir)
    except Exception as exc:  # noqa: BLE001 - rosbags' errors vary by damage; salvage decides
        raise _RosbagsFailed(f'rosbags cannot open it ({type(exc).__name__}: {exc})') from None
    types = {t.name: t.msgtype for t in declared}
    _check_session(bag_dir, types)
    wanted = [t.name for t in WANTED if t.name in types]
    total = max(1, sum(t.count for t in declared if t.name in wanted))
    collector = _Collector()
    messages = read_messages(bag_dir, topics=wanted)
    n = 0
    while True:
        try:
            msg = next(messages)
        except StopIteration:
            break
        except Exception as exc:  # noqa: BLE001 - a broken chunk mid-file: start over, salvaging
            raise _RosbagsFailed(f'rosbags stopped reading ({type(exc).__name__}: {exc})') from None
        collector.add(msg)
        n += 1
        if n % 2000 == 0:
            progress(n / total, f'{n} of {total} messages')
    progress(1.0, f'{n} messages')
    return collector.finish(bag_dir, meta, mcap_file, types, reader='rosbags', complete=True, note='')


def _read_salvaged(bag_dir: Path, mcap_file: Path, meta: dict | None, progress: ProgressFn,
                   why: str) -> SessionData:
    from ..bag.salvage import SalvageState, salvage_messages
    state = SalvageState(path=mcap_file, size=mcap_file.stat().st_size)
    collector = _Collector()
    wanted = {t.name for t in WANTED}
    for i, msg in enumerate(salvage_messages(mcap_file, state, topics=None)):
        collector.types.setdefault(msg.topic, msg.msgtype)
        if msg.topic in wanted:
            collector.add(msg)
        if i % 2000 == 0:
            progress(state.bytes_read / max(1, state.size), f'{state.bytes_read >> 10} of {state.size >> 10} KiB')
    progress(1.0, f'{state.messages} messages salvaged')
    if state.messages == 0 and not collector.types:
        raise ReportInputError(f'{bag_dir}: not a readable MCAP bag ({why}; reading the file directly: '
                               f'{state.error or "no messages"})')
    _check_session(bag_dir, collector.types)
    if state.complete and not state.error:
        note = f'read without rosbags ({why}); the MCAP file itself is complete'
    else:
        lost = state.size - state.bytes_read
        tail = (f'{lost} bytes unreadable ({state.error})' if lost else
                'the file ends without its summary: the recorder did not close it')
        note = (f'TRUNCATED bag: {why}; read {state.messages} messages from the first {state.bytes_read} of '
                f'{state.size} bytes, {tail}; metrics cover only the readable part')
    return collector.finish(bag_dir, meta, mcap_file, dict(collector.types), reader='mcap stream (salvage)',
                            complete=state.complete and not state.error, note=note)


def _check_session(bag_dir: Path, types: dict[str, str]) -> None:
    if not set(types) & CONTRACT_NAMES:
        shown = ', '.join(sorted(types)[:8]) or 'no topics at all'
        raise ReportInputError(f'{bag_dir} is not a rehab_robot session: none of its topics ({shown}) is a '
                               'contract topic (rehab_robot/graph.py)')


# ---------------------------------------------------------------------------------------- collecting

class _Collector:
    """Turns messages into per-topic rows; malformed messages are counted and skipped."""

    def __init__(self):
        self.rows: dict[str, list] = {}
        self.bad: dict[str, list] = {}
        self.first_log_ns: int | None = None
        self.last_log_ns: int | None = None
        self.types: dict[str, str] = {}
        self.clock_offset: dict[str, bool] = {}   # topic → use log times (stamps on another clock)
        self.movements: tuple[str, ...] | None = None

    def add(self, m: BagMessage) -> None:
        self.first_log_ns = m.timestamp_ns if self.first_log_ns is None else min(self.first_log_ns, m.timestamp_ns)
        self.last_log_ns = m.timestamp_ns if self.last_log_ns is None else max(self.last_log_ns, m.timestamp_ns)
        try:
            row = self._row(m)
        except (InvalidInput, ValueError, AttributeError, TypeError, IndexError) as exc:
            self.bad.setdefault(m.topic, []).append(str(exc))
            return
        if row is not None:
            self.rows.setdefault(m.topic, []).append(row)

    def _stamp(self, m: BagMessage, stamp_ns: int) -> int:
        """The data time [ns] of a message: its stamp, unless the topic's stamps are on another clock."""
        use_log = self.clock_offset.setdefault(m.topic, abs(stamp_ns - m.timestamp_ns) > CLOCK_MISMATCH_NS)
        return m.timestamp_ns if use_log else stamp_ns

    def _row(self, m: BagMessage):
        msg, topic = m.message, m.topic
        if topic in (graph.SIM_HUMAN_POSE.name, graph.HUMAN_ARM_POSE.name):
            p = convert.arm_pose_from_msg(msg)
            return self._stamp(m, convert.stamp_to_ns(msg.header.stamp)), p.shoulder, p.elbow, p.wrist
        if topic == graph.JOINT_STATES.name:
            s = convert.joint_state_from_msg(msg)
            return self._stamp(m, convert.stamp_to_ns(msg.header.stamp)), s.position
        if topic in (graph.JOINT_COMMANDS.name, graph.FORCE_INTERACTION_TORQUE.name):
            s = convert.joint_command_from_msg(msg)
            return self._stamp(m, convert.stamp_to_ns(msg.header.stamp)), s.effort
        if topic == graph.TASK_TARGET.name:
            _, xyz = convert.point_from_msg(msg)
            return self._stamp(m, convert.stamp_to_ns(msg.header.stamp)), xyz
        if topic == graph.TASK_STATUS.name:
            task_status(msg.data)
            return m.timestamp_ns, msg.data
        if topic == graph.EMG_ENVELOPE.name:
            block = convert.block_from_msg(msg)
            return [(self._stamp(m, int(t)), row) for t, row in zip(block.times_ns, block.data)], block.channels
        if topic == graph.EMG_TRIGGER.name:
            state = convert.trigger_from_msg(msg, movements=self.movements)
            self.movements = state.movements
            return self._stamp(m, convert.stamp_to_ns(msg.header.stamp)), state.triggered.astype(float)
        if topic == graph.EMG_STATUS.name:
            return m.timestamp_ns, convert.status_from_msg(msg)
        if topic == graph.CONTROLLER_STATUS.name:
            s = convert.status_from_msg(msg)
            return self._stamp(m, convert.stamp_to_ns(msg.header.stamp)), s
        if topic.startswith('/force/') and topic.removeprefix('/force/') in graph.FORCE_SENSORS:
            _, force, _ = convert.wrench_from_msg(msg)
            return self._stamp(m, convert.stamp_to_ns(msg.header.stamp)), force
        if topic == graph.ROBOT_DESCRIPTION.name:
            return m.timestamp_ns, _urdf(msg.data)
        return None

    # -- assembling ------------------------------------------------------------------------------
    def finish(self, bag_dir: Path, meta: dict | None, mcap_file: Path, types: dict[str, str], *,
               reader: str, complete: bool, note: str) -> SessionData:
        t0 = self.first_log_ns or 0
        sec = lambda ns: (np.asarray(ns, dtype=np.int64) - t0) / NS  # noqa: E731
        data = SessionData(bag=bag_dir, name=bag_dir.name, start_ns=t0,
                           duration=((self.last_log_ns or t0) - t0) / NS,
                           started_utc=_started_utc(meta, t0, mcap_file), topics_in_bag=dict(types),
                           reader=reader, complete=complete, read_note=note)
        data.counts = {topic: len(rows) for topic, rows in self.rows.items()}
        data.skipped = {topic: f'{len(problems)} malformed, skipped (first: {problems[0]})'
                        for topic, problems in self.bad.items()}
        for topic, attr in ((graph.SIM_HUMAN_POSE.name, 'sim_pose'), (graph.HUMAN_ARM_POSE.name, 'desired_pose')):
            rows = self._sorted(topic)
            if rows:
                setattr(data, attr, ArmSeries(t=sec([r[0] for r in rows]), shoulder=np.array([r[1] for r in rows]),
                                              elbow=np.array([r[2] for r in rows]), wrist=np.array([r[3] for r in rows])))
        for topic, attr, names in ((graph.JOINT_STATES.name, 'joints', JOINT_NAMES),
                                   (graph.JOINT_COMMANDS.name, 'joint_commands', JOINT_NAMES),
                                   (graph.FORCE_INTERACTION_TORQUE.name, 'interaction_torque', JOINT_NAMES),
                                   (graph.TASK_TARGET.name, 'target', ('x', 'y', 'z')),
                                   (graph.EMG_TRIGGER.name, 'triggers', self.movements or ())):
            rows = self._sorted(topic)
            if rows:
                setattr(data, attr, Series(t=sec([r[0] for r in rows]), names=tuple(names),
                                           values=np.array([r[1] for r in rows])))
        for sensor in graph.FORCE_SENSORS:
            rows = self._sorted(graph.force_topic(sensor))
            if rows:
                data.forces[sensor] = Series(t=sec([r[0] for r in rows]), names=('fx', 'fy', 'fz'),
                                             values=np.array([r[1] for r in rows]))
        self._envelope(data, sec)
        data.task_status = [(float(sec(t)), text) for t, text in self._sorted(graph.TASK_STATUS.name, unique=False)]
        data.controller = [StatusSample(t=float(sec(t)), level=s.level, message=s.message, values=s.values)
                           for t, s in self._sorted(graph.CONTROLLER_STATUS.name, unique=False)]
        for _, status in self._sorted(graph.EMG_STATUS.name, unique=False):
            data.emg_thresholds = _status_thresholds(status.values.get('thresholds_uV', '')) or data.emg_thresholds
        urdf = self._sorted(graph.ROBOT_DESCRIPTION.name, unique=False)
        data.urdf = urdf[-1][1] if urdf else None
        return data

    def _sorted(self, topic: str, *, unique: bool = True) -> list:
        """The rows of ``topic`` ordered by time; with ``unique``, one row per stamp (the first)."""
        rows = sorted(self.rows.get(topic, []), key=lambda r: r[0])
        if unique:
            rows = [r for i, r in enumerate(rows) if i == 0 or r[0] != rows[i - 1][0]]
        return rows

    def _envelope(self, data: SessionData, sec) -> None:
        blocks = self.rows.get(graph.EMG_ENVELOPE.name, [])
        if not blocks:
            return
        channels = blocks[0][1]
        samples = sorted(((t, row) for rows, ch in blocks if ch == channels for t, row in rows), key=lambda s: s[0])
        samples = [s for i, s in enumerate(samples) if i == 0 or s[0] != samples[i - 1][0]]
        data.envelope = Series(t=sec([s[0] for s in samples]), names=tuple(channels),
                               values=np.array([s[1] for s in samples]))


def _urdf(text: str) -> str:
    if '<robot' not in text:
        raise InvalidInput('robot_description', text[:60], 'is not URDF text')
    return text


def _status_thresholds(text: str) -> dict[str, float]:
    """/emg/status 'thresholds_uV' → {channel: µV}; {} when empty or malformed (the report goes on)."""
    try:
        return convert.parse_thresholds(text)
    except ValueError:
        return {}


def _started_utc(meta: dict | None, t0_ns: int, mcap_file: Path) -> str:
    """When the session started: the recorder's 'started_utc', else the first log time when it is a
    wall-clock time (after 2001), else the file's modification time."""
    custom = (meta or {}).get('custom_data') or {}
    if custom.get('started_utc'):
        return str(custom['started_utc'])
    seconds = t0_ns / NS if t0_ns > 1_000_000_000 * NS else mcap_file.stat().st_mtime
    return datetime.fromtimestamp(seconds, timezone.utc).isoformat()


_STATUS = re.compile(r'running (?:lap|trial) (\d+)/(\d+)')


def task_status(text: str) -> TaskStatus:
    """The TaskStatus of a /task/status string: 'waiting', 'done', or 'running lap k/N' (core.task_schedule's
    form) / 'running trial k/N' (a trial-based task); InvalidInput otherwise."""
    if text in ('waiting', 'done'):
        return TaskStatus(phase=TaskPhase(text), lap=0, laps=0)
    match = _STATUS.fullmatch(text)
    if match is None or not 1 <= int(match[1]) <= int(match[2]):
        raise InvalidInput('task status', text, "must be 'waiting', 'running lap|trial k/N' or 'done'")
    return TaskStatus(phase=TaskPhase.RUNNING, lap=int(match[1]), laps=int(match[2]))


def running_window(data: SessionData) -> tuple[float, float] | None:
    """(start, end) [s] of the task's running phase from /task/status, or None if it never ran."""
    start = end = None
    for t, text in data.task_status:
        phase = task_status(text).phase
        if phase is TaskPhase.RUNNING and start is None:
            start = t
        elif phase is TaskPhase.DONE and start is not None and end is None:
            end = t
    if start is None:
        return None
    return start, (end if end is not None else data.duration)


def lap_at(data: SessionData, t) -> np.ndarray:
    """The lap under way (1 … N; 0 outside the running phase) at times ``t`` [s], from /task/status."""
    t = np.asarray(t, dtype=float)
    if not data.task_status:
        return np.zeros(len(t), dtype=int)
    times = np.array([s for s, _ in data.task_status])
    laps = np.array([task_status(text).lap if task_status(text).phase is TaskPhase.RUNNING else 0
                     for _, text in data.task_status])
    idx = np.searchsorted(times, t, side='right') - 1
    return np.where(idx >= 0, laps[np.clip(idx, 0, None)], 0)
