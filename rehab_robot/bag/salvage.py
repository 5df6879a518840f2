"""Reading what is readable of a damaged bag, without changing it.

rosbags (bag/reader.py) needs metadata.yaml and an MCAP summary section; a recorder killed mid-write
or a file cut short leaves neither usable. This streams the MCAP file record by record (as
bag/recover.py does, but read-only: a report must not rewrite the patient's recording), checks
every chunk's CRC, stops at the first damaged or truncated record, and deserialises the messages
with rosbags' Jazzy type store. ``SalvageState`` says how far it got and why it stopped.
"""
from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Channel, Chunk, Footer, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.typesys import Stores, get_typestore

from .reader import BagMessage


@dataclass(kw_only=True)
class SalvageState:
    """Progress and outcome of a salvage read: bytes of ``path`` read [B] of ``size``; ``complete``
    once the footer was reached; ``error`` what ended the readable part ('' if nothing did)."""
    path: Path
    size: int
    bytes_read: int = 0
    complete: bool = False
    error: str = ''
    messages: int = 0
    undecodable: int = 0


def salvage_messages(mcap_file: os.PathLike | str, state: SalvageState, *,
                     topics: set[str] | None = None) -> Iterator[BagMessage]:
    """The readable messages of ``mcap_file`` (of ``topics``, default all) in file order; ``state``
    is updated as it goes. Messages of a type rosbags does not know are counted, not yielded."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    with open(mcap_file, 'rb') as f:
        try:
            for record in StreamReader(f, emit_chunks=True).records:
                inner = breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else [record]
                for rec in inner:
                    if isinstance(rec, Schema):
                        schemas[rec.id] = rec.name
                    elif isinstance(rec, Channel):
                        channels[rec.id] = (rec.topic, schemas.get(rec.schema_id, ''))
                    elif isinstance(rec, Message) and rec.channel_id in channels:
                        topic, msgtype = channels[rec.channel_id]
                        if topics is not None and topic not in topics:
                            continue
                        try:
                            message = typestore.deserialize_cdr(rec.data, msgtype)
                        except Exception:  # noqa: BLE001 - unknown type or bad bytes: count, go on
                            state.undecodable += 1
                            continue
                        state.messages += 1
                        yield BagMessage(topic=topic, timestamp_ns=rec.log_time, msgtype=msgtype, message=message)
                state.bytes_read = f.tell()
                state.complete = state.complete or isinstance(record, Footer)
        except Exception as exc:  # noqa: BLE001 - any damage ends the readable part
            state.error = f'{type(exc).__name__}: {exc}'.strip().rstrip(':')
