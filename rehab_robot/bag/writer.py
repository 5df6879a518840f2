"""rosbag2-compatible MCAP writing that survives the recorder being killed.

A bag is a directory ``<name>/`` holding ``<name>_0.mcap`` and ``metadata.yaml`` (the rosbag2
layout). The MCAP file uses profile ``ros2``, schemas in ``ros2msg`` encoding with the full message
definition text, channels in ``cdr`` with ``offered_qos_profiles`` and ``topic_type_hash`` metadata —
what ``ros2 bag``, Foxglove, PlotJuggler, rosbags and the mcap readers expect.

Crash safety: messages are grouped in small chunks, and the open chunk is written out and the
stream flushed at least every ``flush_period_s`` [s] (and whenever it exceeds ``chunk_bytes``), so a
SIGKILL loses at most the last period. ``metadata.yaml`` is written when the bag opens and rewritten
(atomically) after every flush, describing exactly what the flushed file holds; the MCAP summary
section is written only by :meth:`BagWriter.close`. A bag left without its summary is repaired by
:mod:`rehab_robot.bag.recover`.
"""
from __future__ import annotations

import functools
import os
import time
from dataclasses import dataclass
from pathlib import Path

from mcap.writer import CompressionType, Writer

from ..core.errors import InvalidInput
from ..graph import QosSpec
from .metadata import BagSummary, TopicRecord, information_yaml, qos_yaml, write_metadata
from .msgdefs import message_definition

LIBRARY = 'rehab_robot bag writer (mcap)'


@dataclass(frozen=True, kw_only=True)
class WriterOptions:
    """Chunking and flushing: ``chunk_bytes`` [B] uncompressed, ``flush_period_s`` [s]."""
    chunk_bytes: int = 256 * 1024
    flush_period_s: float = 0.5
    compression: str = 'zstd'       # 'zstd' or 'none'

    def __post_init__(self) -> None:
        if not 1024 <= self.chunk_bytes <= 64 * 1024 * 1024:
            raise InvalidInput('chunk_bytes', self.chunk_bytes, 'must be within [1 KiB, 64 MiB]')
        if not 0.01 <= self.flush_period_s <= 60.0:
            raise InvalidInput('flush_period_s', self.flush_period_s, 'must be within [0.01, 60] s')
        if self.compression not in ('zstd', 'none'):
            raise InvalidInput('compression', self.compression, "must be 'zstd' or 'none'")


def mcap_path(bag_dir: Path) -> Path:
    """The MCAP file of a bag directory, ``<dir>/<dir name>_0.mcap``."""
    bag_dir = Path(bag_dir)
    return bag_dir / f'{bag_dir.name}_0.mcap'


class BagWriter:
    """Writes serialized (CDR) messages to a new bag directory; use as a context manager."""

    def __init__(self, bag_dir: os.PathLike | str, *, options: WriterOptions = WriterOptions(),
                 custom_data: dict[str, str] | None = None, clock=time.monotonic):
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists():
            raise FileExistsError(f'{self.bag_dir} exists already; a bag is never overwritten')
        self.bag_dir.mkdir(parents=True)
        self.options = options
        self._clock = clock
        self._file = open(mcap_path(self.bag_dir), 'wb')
        self._mcap = Writer(self._file, chunk_size=options.chunk_bytes,
                            compression=CompressionType.ZSTD if options.compression == 'zstd'
                            else CompressionType.NONE)
        self._mcap.start(profile='ros2', library=LIBRARY)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, tuple[int, TopicRecord]] = {}
        self._pending = BagSummary(relative_path=mcap_path(self.bag_dir).name, custom_data=dict(custom_data or {}))
        self._flushed = _copy(self._pending)
        self._last_flush = self._clock()
        self._closed = False
        write_metadata(self.bag_dir, self._flushed)

    @property
    def path(self) -> Path:
        """The MCAP file being written."""
        return mcap_path(self.bag_dir)

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far per topic (flushed or not)."""
        return {t.name: t.count for t in self._pending.topics}

    def add_topic(self, name: str, type_name: str, *, qos: QosSpec | None = None) -> None:
        """Register topic ``name`` of interface ``type_name`` ('pkg/msg/Name'), offered with ``qos``."""
        if name in self._channels:
            raise InvalidInput('topic', name, 'is registered already')
        definition = message_definition(type_name)
        if type_name not in self._schemas:
            self._schemas[type_name] = self._mcap.register_schema(
                name=type_name, encoding='ros2msg', data=definition.text.encode())
        channel = self._mcap.register_channel(
            topic=name, message_encoding='cdr', schema_id=self._schemas[type_name],
            metadata={'offered_qos_profiles': qos_yaml(qos), 'topic_type_hash': definition.rihs01})
        record = TopicRecord(name=name, type_name=type_name, qos=qos, rihs01=definition.rihs01)
        self._channels[name] = (channel, record)
        self._pending.topics.append(record)

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Append one serialized message received at ``log_time_ns`` [ns]; flushes when due."""
        try:
            channel, record = self._channels[topic]
        except KeyError:
            raise InvalidInput('topic', topic, 'is not registered (add_topic first)') from None
        record.count += 1
        self._mcap.add_message(channel_id=channel, log_time=log_time_ns, publish_time=log_time_ns,
                               sequence=record.count, data=bytes(data))
        self._pending.include(log_time_ns)
        self.flush_if_due()

    def write_message(self, topic: str, log_time_ns: int, msg) -> None:
        """Serialize an in-memory message (rclpy or any object with the fields) and write it.

        Uses mcap-ros2's encoder built from the embedded definition, not rclpy's
        ``serialize_message``: that one pads a message ending in empty float sequences with up to
        8 spare bytes, which rosbags refuses ("CDR message size mismatch"); what a subscription
        receives off the wire is exact, so the recorder writes its bytes as they come.
        """
        _, record = self._channels.get(topic, (None, None))
        if record is None:
            raise InvalidInput('topic', topic, 'is not registered (add_topic first)')
        self.write(topic, log_time_ns, serialize(record.type_name, msg))

    def flush_if_due(self) -> bool:
        """Flush if ``flush_period_s`` has passed since the last flush; True if it flushed."""
        if self._clock() - self._last_flush < self.options.flush_period_s:
            return False
        self.flush()
        return True

    def flush(self) -> None:
        """Write the open chunk, flush the file and rewrite metadata.yaml to match it."""
        self._mcap.flush()
        self._flushed = _copy(self._pending)
        self._last_flush = self._clock()
        write_metadata(self.bag_dir, self._flushed)

    def close(self) -> None:
        """Finish the MCAP file (summary, rosbag2 metadata record) and write the final metadata.yaml."""
        if self._closed:
            return
        self._closed = True
        self._mcap.add_metadata('rosbag2', {'serialized_metadata': information_yaml(self._pending)})
        self._mcap.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self._flushed = _copy(self._pending)
        write_metadata(self.bag_dir, self._flushed, fsync=True)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def serialize(type_name: str, msg) -> bytes:
    """Exact CDR bytes of ``msg`` (interface ``type_name``), as a publisher puts them on the wire."""
    return _encoder(type_name)(_FieldView(msg))


class _FieldView:
    """An rclpy message as mcap-ros2's encoder reads it: a ``byte`` field (rclpy: 1-byte bytes) as int."""
    __slots__ = ('_msg',)

    def __init__(self, msg):
        self._msg = msg

    def __getattr__(self, name):
        value = getattr(self._msg, name)
        if isinstance(value, bytes) and len(value) == 1:
            return value[0]
        if hasattr(value, 'get_fields_and_field_types'):
            return _FieldView(value)
        if isinstance(value, list) and value and hasattr(value[0], 'get_fields_and_field_types'):
            return [_FieldView(v) for v in value]
        if isinstance(value, list) and value and isinstance(value[0], bytes):
            return b''.join(value)
        return value


@functools.lru_cache(maxsize=None)
def _encoder(type_name: str):
    from mcap_ros2._dynamic import serialize_dynamic
    return serialize_dynamic(type_name, message_definition(type_name).text)[type_name]


def _copy(summary: BagSummary) -> BagSummary:
    return BagSummary(relative_path=summary.relative_path,
                      topics=[TopicRecord(name=t.name, type_name=t.type_name, qos=t.qos, rihs01=t.rihs01,
                                          count=t.count) for t in summary.topics],
                      start_ns=summary.start_ns, end_ns=summary.end_ns, custom_data=dict(summary.custom_data))
