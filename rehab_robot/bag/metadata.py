"""rosbag2 ``metadata.yaml`` (format version 9, what Jazzy's ``ros2 bag`` writes and reads).

The bag's summary as ``ros2 bag info`` shows it: storage, files, time span, per-topic types, QoS
and message counts. Written atomically (temp file + rename) so a reader never sees half a file,
even when the recorder is killed while updating it.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ..graph import Durability, QosSpec, Reliability

VERSION = 9
FILENAME = 'metadata.yaml'


@dataclass(kw_only=True)
class TopicRecord:
    """One topic of a bag: name, type, QoS offered, RIHS01 hash and how many messages it holds."""
    name: str
    type_name: str
    qos: QosSpec | None
    rihs01: str = ''
    count: int = 0


@dataclass(kw_only=True)
class BagSummary:
    """What metadata.yaml records. Times [ns] since the epoch of the recorder's clock."""
    relative_path: str
    topics: list[TopicRecord] = field(default_factory=list)
    start_ns: int | None = None
    end_ns: int | None = None
    custom_data: dict[str, str] = field(default_factory=dict)

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self.topics)

    def include(self, stamp_ns: int) -> None:
        """Widen the time span to include ``stamp_ns``."""
        self.start_ns = stamp_ns if self.start_ns is None else min(self.start_ns, stamp_ns)
        self.end_ns = stamp_ns if self.end_ns is None else max(self.end_ns, stamp_ns)


_INFINITE = {'sec': 0, 'nsec': 0}   # rmw "unspecified" = the default (infinite) duration


def qos_dict(qos: QosSpec) -> dict:
    """A QoS profile as rosbag2 v9 writes it in offered_qos_profiles."""
    return {
        'history': 'keep_last',
        'depth': qos.depth,
        'reliability': 'reliable' if qos.reliability is Reliability.RELIABLE else 'best_effort',
        'durability': 'transient_local' if qos.durability is Durability.TRANSIENT_LOCAL else 'volatile',
        'deadline': dict(_INFINITE), 'lifespan': dict(_INFINITE), 'liveliness': 'automatic',
        'liveliness_lease_duration': dict(_INFINITE), 'avoid_ros_namespace_conventions': False,
    }


def qos_yaml(qos: QosSpec | None) -> str:
    """offered_qos_profiles as the YAML text rosbag2 stores in an MCAP channel's metadata."""
    return yaml.safe_dump([qos_dict(qos)] if qos else [], default_flow_style=False, sort_keys=False).strip()


def bagfile_information(summary: BagSummary) -> dict:
    """The ``rosbag2_bagfile_information`` mapping."""
    start = summary.start_ns or 0
    duration = 0 if summary.start_ns is None else summary.end_ns - summary.start_ns
    count = summary.message_count
    return {
        'version': VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [{
            'topic_metadata': {
                'name': t.name, 'type': t.type_name, 'serialization_format': 'cdr',
                'offered_qos_profiles': [qos_dict(t.qos)] if t.qos else [],
                'type_description_hash': t.rihs01,
            },
            'message_count': t.count,
        } for t in summary.topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [summary.relative_path],
        'files': [{'path': summary.relative_path, 'starting_time': {'nanoseconds_since_epoch': start},
                   'duration': {'nanoseconds': duration}, 'message_count': count}],
        'custom_data': dict(summary.custom_data),
        'ros_distro': 'jazzy',
    }


def information_yaml(summary: BagSummary) -> str:
    """The bagfile information alone as YAML (what rosbag2 embeds in the MCAP metadata record)."""
    return yaml.dump(bagfile_information(summary), Dumper=_Dumper, default_flow_style=False, sort_keys=False)


def write_metadata(bag_dir: Path, summary: BagSummary, *, fsync: bool = False) -> Path:
    """Write ``bag_dir/metadata.yaml`` atomically; returns its path.

    The rename alone survives the writer being killed; ``fsync`` also survives a power cut.
    """
    path = Path(bag_dir) / FILENAME
    tmp = path.with_name(FILENAME + '.tmp')
    text = yaml.dump({'rosbag2_bagfile_information': bagfile_information(summary)}, Dumper=_Dumper,
                     default_flow_style=False, sort_keys=False)
    with open(tmp, 'w', encoding='utf8') as f:
        f.write(text)
        if fsync:
            f.flush()
            os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def read_metadata(bag_dir: Path) -> dict | None:
    """The bagfile information of ``bag_dir/metadata.yaml``, or None if absent or unreadable."""
    try:
        data = yaml.safe_load((Path(bag_dir) / FILENAME).read_text())
        return data['rosbag2_bagfile_information']
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return None


_Dumper = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)
