"""/tf and /tf_static for a recorded session: what robot_state_publisher would have published.

The recorder does not run robot_state_publisher (no tf2 here), so a session bag holds the URDF
(/robot_description) and /joint_states but no transforms, and Foxglove's 3D panel cannot place the
robot's links. :func:`add_tf` reads both topics, computes every URDF joint's transform
(:mod:`rehab_robot.core.tf_tree`) and writes a new bag (default ``<bag>_tf``) holding every original
message unchanged plus

* /tf_static (tf2_msgs/TFMessage, once, at the bag's start): the fixed joints, offered
  transient-local depth 1 like tf2's static broadcaster, so ``ros2 bag play`` latches it;
* /tf (tf2_msgs/TFMessage): the movable joints of the first /joint_states sample in each
  ``1/rate_hz`` slot of header-stamp time (default 50 Hz), stamped with that sample's header stamp
  and logged at its log time, offered reliable volatile depth 100 like tf2's broadcaster.

A new bag rather than a second .mcap file in the recorded one: the patient's recording is never
modified (a failed or interrupted conversion cannot damage it, and the partial output is removed),
the result is one self-contained .mcap file that Foxglove opens on its own, and the other tools
(report, recover, salvage) expect one ``<name>_0.mcap`` per bag.

The URDF is the first /robot_description message. A /joint_states message picked for a slot whose
positions are not finite or do not match its names is skipped and counted (``rejected``), and the
next good sample fills the slot.
TFMessages are serialized with rosbags' Jazzy typestore (tf2_msgs has no Python wheel here), under
the definition text and RIHS01 hash rosbag2 records (:mod:`rehab_robot.bag.msgdefs`).
"""
from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from rosbags.typesys import Stores, get_typestore

from .. import graph
from ..convert import header_stamp_ns   # read from the bytes: only the picked samples are deserialised
from ..core.errors import InvalidInput, RehabRobotError
from ..core.tf_tree import TfTree, Transform
from ..graph import Durability, QosSpec, Reliability
from .metadata import read_metadata
from .reader import bag_span_ns, bag_topics, read_messages
from .writer import BagWriter, WriterOptions

TF_TOPIC = '/tf'
TF_STATIC_TOPIC = '/tf_static'
TF_TYPE = 'tf2_msgs/msg/TFMessage'
#: tf2_ros DynamicBroadcasterQoS (reliable, volatile, depth 100).
TF_QOS = QosSpec(reliability=Reliability.RELIABLE, durability=Durability.VOLATILE, depth=100)
#: tf2_ros StaticBroadcasterQoS (reliable, transient local, depth 1): the contract's latched profile.
TF_STATIC_QOS = graph.LATCHED_QOS
DEFAULT_RATE_HZ = 50.0
MAX_RATE_HZ = 10_000.0


class TfBagError(RehabRobotError):
    """The input cannot be turned into a tf bag (not a bag, a topic missing, output exists)."""


@dataclass(kw_only=True)
class TfResult:
    """What :func:`add_tf` wrote: output bag, messages copied per topic, /tf and /tf_static counts,
    /joint_states read and rejected (why, for the first one)."""
    out_dir: Path
    copied: dict[str, int] = field(default_factory=dict)
    tf_messages: int = 0
    static_transforms: int = 0
    joint_states: int = 0
    rejected: int = 0
    first_rejection: str = ''
    span_s: float = 0.0

    def describe(self) -> str:
        """A few lines for a person."""
        lines = [f'{self.out_dir}: {sum(self.copied.values())} messages copied from {len(self.copied)} topics '
                 f'over {self.span_s:.3f} s',
                 f'  {TF_STATIC_TOPIC}: 1 message, {self.static_transforms} fixed joints',
                 f'  {TF_TOPIC}: {self.tf_messages} messages from {self.joint_states} {graph.JOINT_STATES.name}']
        if self.rejected:
            lines.append(f'  skipped {self.rejected} bad {graph.JOINT_STATES.name} messages '
                         f'(first: {self.first_rejection})')
        return '\n'.join(lines)


class RateGate:
    """Passes the first stamp of each ``1/rate_hz`` slot (slots of stamp time from 0) [ns]."""

    def __init__(self, rate_hz: float):
        if not 0.0 < rate_hz <= MAX_RATE_HZ:
            raise InvalidInput('rate', rate_hz, f'must be within (0, {MAX_RATE_HZ:g}] Hz')
        self.period_ns = max(1, round(1e9 / rate_hz))
        self._slot: int | None = None

    def due(self, stamp_ns: int) -> bool:
        """True if ``stamp_ns`` falls in a slot not yet taken (a stamp going backwards is due too)."""
        return stamp_ns // self.period_ns != self._slot

    def take(self, stamp_ns: int) -> None:
        """Mark the slot of ``stamp_ns`` as published."""
        self._slot = stamp_ns // self.period_ns


def default_out_dir(bag_dir: os.PathLike | str) -> Path:
    """``<bag>_tf`` beside the bag."""
    bag_dir = Path(bag_dir)
    return bag_dir.with_name(bag_dir.name + '_tf')


def add_tf(bag_dir: os.PathLike | str, out_dir: os.PathLike | str | None = None, *,
           rate_hz: float = DEFAULT_RATE_HZ) -> TfResult:
    """Write ``out_dir`` (default ``<bag>_tf``): ``bag_dir``'s messages plus /tf and /tf_static."""
    gate = RateGate(rate_hz)
    bag_dir = _bag_dir(bag_dir)
    out_dir = default_out_dir(bag_dir) if out_dir is None else Path(out_dir)
    if out_dir.exists():
        raise TfBagError(f'{out_dir} exists already; a bag is never overwritten (choose another --out)')
    topics = _topics(bag_dir)
    try:
        tree = TfTree.from_urdf(_urdf(bag_dir))
    except InvalidInput as exc:
        raise TfBagError(f'{bag_dir}: its {graph.ROBOT_DESCRIPTION.name} is no usable URDF: {exc}') from exc
    meta = read_metadata(bag_dir) or {}
    start_ns, end_ns = bag_span_ns(bag_dir)
    custom = dict(meta.get('custom_data') or {})
    custom.update({'tf_source_bag': str(bag_dir), 'tf_rate_hz': f'{rate_hz:g}'})
    result = TfResult(out_dir=out_dir, span_s=(end_ns - start_ns) / 1e9)
    writer = BagWriter(out_dir, options=WriterOptions(chunk_bytes=1024 * 1024, flush_period_s=5.0),
                       custom_data=custom)
    try:
        _write_all(writer, bag_dir, topics, _qos_by_topic(meta), tree, gate, start_ns, result)
    except BaseException:
        writer.close()
        shutil.rmtree(out_dir, ignore_errors=True)
        raise
    writer.close()
    return result


def _bag_dir(path: os.PathLike | str) -> Path:
    path = Path(path)
    if path.is_file() and path.suffix == '.mcap':
        path = path.parent
    if not path.is_dir():
        raise TfBagError(f'{path}: no such bag directory')
    if read_metadata(path) is None:
        raise TfBagError(f'{path} is not a bag: no readable metadata.yaml (a rosbag2 bag is a directory '
                         'with metadata.yaml and <name>_0.mcap)')
    return path


def _topics(bag_dir: Path) -> dict[str, str]:
    try:
        topics = {t.name: t.msgtype for t in bag_topics(bag_dir)}
    except Exception as exc:  # noqa: BLE001 - rosbags raises its own error types for damaged files
        raise TfBagError(f'{bag_dir}: not readable ({type(exc).__name__}: {exc}); if its recorder was killed, '
                         f'repair it first: python -m rehab_robot.bag.recover {bag_dir}') from exc
    missing = [t for t in (graph.ROBOT_DESCRIPTION.name, graph.JOINT_STATES.name) if t not in topics]
    if missing:
        raise TfBagError(f'{bag_dir} has no {" and no ".join(missing)}: /tf needs the URDF '
                         f'({graph.ROBOT_DESCRIPTION.name}) and the joint positions ({graph.JOINT_STATES.name})')
    for name in (TF_TOPIC, TF_STATIC_TOPIC):
        if name in topics:
            raise TfBagError(f'{bag_dir} has {name} already')
    return topics


def _urdf(bag_dir: Path) -> str:
    for m in read_messages(bag_dir, topics=[graph.ROBOT_DESCRIPTION.name]):
        return m.message.data
    raise TfBagError(f'{bag_dir}: {graph.ROBOT_DESCRIPTION.name} holds no message')


def _qos_by_topic(meta: dict) -> dict[str, QosSpec | None]:
    """Each recorded topic's first offered QoS profile from metadata.yaml (None if unreadable)."""
    out = {}
    for entry in meta.get('topics_with_message_count') or []:
        topic = entry.get('topic_metadata') or {}
        profiles = topic.get('offered_qos_profiles') or []
        if isinstance(profiles, str):   # rosbag2 before v9 stored a YAML string
            profiles = yaml.safe_load(profiles) or []
        try:
            p = profiles[0]
            out[topic['name']] = QosSpec(reliability=Reliability(p['reliability']),
                                         durability=Durability(p['durability']), depth=max(1, int(p['depth'])))
        except (LookupError, TypeError, ValueError):
            out[topic.get('name', '')] = None
    return out


def _write_all(writer: BagWriter, bag_dir: Path, topics: dict[str, str], qos: dict[str, QosSpec | None],
               tree: TfTree, gate: RateGate, start_ns: int, result: TfResult) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    for name, msgtype in topics.items():
        try:
            writer.add_topic(name, msgtype, qos=qos.get(name))
        except LookupError as exc:   # the copy needs the type's definition for its schema
            raise TfBagError(f'{bag_dir}: cannot copy {name}: {exc}') from exc
    writer.add_topic(TF_STATIC_TOPIC, TF_TYPE, qos=TF_STATIC_QOS)
    writer.add_topic(TF_TOPIC, TF_TYPE, qos=TF_QOS)
    static = tree.static_transforms()
    writer.write(TF_STATIC_TOPIC, start_ns, serialize_tf(store, static, start_ns))
    result.static_transforms = len(static)
    result.copied = dict.fromkeys(topics, 0)
    for m in read_messages(bag_dir, raw=True):
        writer.write(m.topic, m.timestamp_ns, m.message)
        result.copied[m.topic] += 1
        if m.topic != graph.JOINT_STATES.name:
            continue
        result.joint_states += 1
        stamp_ns = header_stamp_ns(m.message)
        if not gate.due(stamp_ns):
            continue
        state = store.deserialize_cdr(m.message, m.msgtype)
        try:
            transforms = tree.transforms(list(state.name), list(state.position))
        except InvalidInput as exc:   # the slot stays open: the next good sample fills it
            result.rejected += 1
            result.first_rejection = result.first_rejection or f'at {stamp_ns / 1e9:.3f} s: {exc}'
            continue
        gate.take(stamp_ns)
        writer.write(TF_TOPIC, m.timestamp_ns, serialize_tf(store, transforms, stamp_ns))
        result.tf_messages += 1


def tf_message(store, transforms, stamp_ns: int):
    """A rosbags ``tf2_msgs/msg/TFMessage`` of ``transforms``, each stamped ``stamp_ns`` [ns]."""
    types = store.types
    Time, Header = types['builtin_interfaces/msg/Time'], types['std_msgs/msg/Header']
    Stamped, Tf = types['geometry_msgs/msg/TransformStamped'], types['geometry_msgs/msg/Transform']
    Vector3, Quaternion = types['geometry_msgs/msg/Vector3'], types['geometry_msgs/msg/Quaternion']
    stamp = Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)

    def one(t: Transform):
        return Stamped(header=Header(stamp=stamp, frame_id=t.parent), child_frame_id=t.child,
                       transform=Tf(translation=Vector3(x=t.translation[0], y=t.translation[1], z=t.translation[2]),
                                    rotation=Quaternion(x=t.rotation[0], y=t.rotation[1], z=t.rotation[2],
                                                        w=t.rotation[3])))
    return types[TF_TYPE](transforms=[one(t) for t in transforms])


def serialize_tf(store, transforms, stamp_ns: int) -> bytes:
    """CDR bytes of the TFMessage of ``transforms`` stamped ``stamp_ns`` [ns]."""
    return bytes(store.serialize_cdr(tf_message(store, transforms, stamp_ns), TF_TYPE))
