"""Reading a recorded bag with rosbags' AnyReader, no running graph needed.

``read_messages`` yields ``BagMessage(topic, timestamp_ns, msgtype, message)`` in log-time order,
where ``message`` is rosbags' deserialized dataclass (field names as in the .msg), or the raw CDR
bytes with ``raw=True`` (what the player republishes, untouched).
"""
from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore


@dataclass(frozen=True, kw_only=True)
class BagMessage:
    """One recorded message: topic, log time [ns], type 'pkg/msg/Name', message (or raw CDR bytes)."""
    topic: str
    timestamp_ns: int
    msgtype: str
    message: object


@dataclass(frozen=True, kw_only=True)
class BagTopic:
    """A topic of a bag: name, type, message count."""
    name: str
    msgtype: str
    count: int


def _reader(bag_dir: os.PathLike | str) -> AnyReader:
    return AnyReader([Path(bag_dir)], default_typestore=get_typestore(Stores.ROS2_JAZZY))


def bag_topics(bag_dir: os.PathLike | str) -> list[BagTopic]:
    """The bag's topics with their types and message counts (from its index)."""
    with _reader(bag_dir) as reader:
        counts: dict[str, BagTopic] = {}
        for conn in reader.connections:
            prev = counts.get(conn.topic)
            counts[conn.topic] = BagTopic(name=conn.topic, msgtype=conn.msgtype,
                                          count=conn.msgcount + (prev.count if prev else 0))
        return list(counts.values())


def bag_span_ns(bag_dir: os.PathLike | str) -> tuple[int, int]:
    """(first, last) log time [ns] of the bag's messages."""
    with _reader(bag_dir) as reader:
        return reader.start_time, reader.end_time - 1 if reader.end_time > reader.start_time else reader.start_time


def read_messages(bag_dir: os.PathLike | str, *, topics: list[str] | tuple[str, ...] | None = None,
                  raw: bool = False) -> Iterator[BagMessage]:
    """The bag's messages (of ``topics``, default all) in log-time order."""
    with _reader(bag_dir) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        if topics is not None:
            missing = sorted(set(topics) - {c.topic for c in reader.connections})
            if missing:
                raise KeyError(f'topics not in bag {bag_dir}: {", ".join(missing)}')
        for conn, timestamp, data in reader.messages(connections=conns):
            message = bytes(data) if raw else reader.deserialize(data, conn.msgtype)
            yield BagMessage(topic=conn.topic, timestamp_ns=timestamp, msgtype=conn.msgtype, message=message)
