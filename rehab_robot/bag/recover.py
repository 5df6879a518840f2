"""Repair a bag whose recorder was killed: rebuild the MCAP summary and metadata.yaml from what is readable.

A killed :class:`~rehab_robot.bag.writer.BagWriter` leaves every flushed chunk intact but no summary
section (readers that seek, rosbags among them, need it) and a metadata.yaml from its last
checkpoint. Recovery streams the file record by record, keeps every chunk whose CRC checks, stops at
the first damaged or truncated record, and writes a complete MCAP file with the same schemas,
channels and messages, then a metadata.yaml that counts them. The damaged original is kept beside it
as ``<file>.damaged`` unless asked otherwise. ``lost_tail_bytes`` says how much of the file was
unreadable; messages the recorder still held in memory when it died are not in the file at all
(at most ``flush_period_s`` of data).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.records import Channel, Chunk, Footer, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer

from ..graph import Durability, QosSpec, Reliability
from .metadata import BagSummary, TopicRecord, information_yaml, read_metadata, write_metadata
from .writer import LIBRARY, mcap_path


@dataclass(kw_only=True)
class RecoveryReport:
    """What recovery found: per-topic counts recovered, the checkpoint's counts, bytes lost [B]."""
    bag_dir: Path
    was_complete: bool
    recovered: dict[str, int] = field(default_factory=dict)
    checkpoint: dict[str, int] = field(default_factory=dict)
    lost_tail_bytes: int = 0
    tail_error: str = ''
    start_ns: int | None = None
    end_ns: int | None = None

    def describe(self) -> str:
        """A few lines for a person: what is in the bag now and what was lost."""
        if self.was_complete:
            return f'{self.bag_dir}: complete, nothing to recover ({sum(self.recovered.values())} messages)'
        span = 0.0 if self.start_ns is None else (self.end_ns - self.start_ns) / 1e9
        lines = [f'{self.bag_dir}: recovered {sum(self.recovered.values())} messages over {span:.3f} s; '
                 f'{self.lost_tail_bytes} unreadable bytes at the end'
                 + (f' ({self.tail_error})' if self.tail_error else '')]
        for topic, n in sorted(self.recovered.items()):
            lines.append(f'  {topic}: {n} (last checkpoint: {self.checkpoint.get(topic, 0)})')
        return '\n'.join(lines)


class _Copier:
    """Streams the readable records of a damaged file into a new, complete MCAP file."""

    def __init__(self, f, relative_path: str, custom_data: dict):
        self.writer = Writer(f, chunk_size=1024 * 1024, compression=CompressionType.ZSTD)
        self.writer.start(profile='ros2', library=LIBRARY + ' (recovered)')
        self.summary = BagSummary(relative_path=relative_path, custom_data=custom_data)
        self.schemas: dict[int, tuple[int, str]] = {}
        self.channels: dict[int, tuple[int, TopicRecord]] = {}

    def add(self, rec) -> None:
        if isinstance(rec, Schema) and rec.id not in self.schemas:
            self.schemas[rec.id] = (self.writer.register_schema(rec.name, rec.encoding, rec.data), rec.name)
        elif isinstance(rec, Channel) and rec.id not in self.channels:
            schema_id, type_name = self.schemas.get(rec.schema_id, (0, ''))
            record = TopicRecord(name=rec.topic, type_name=type_name,
                                 qos=_qos_from_yaml(rec.metadata.get('offered_qos_profiles', '')),
                                 rihs01=rec.metadata.get('topic_type_hash', ''))
            self.channels[rec.id] = (self.writer.register_channel(rec.topic, rec.message_encoding, schema_id,
                                                                  rec.metadata), record)
            self.summary.topics.append(record)
        elif isinstance(rec, Message) and rec.channel_id in self.channels:
            channel_id, record = self.channels[rec.channel_id]
            self.writer.add_message(channel_id=channel_id, log_time=rec.log_time, data=rec.data,
                                    publish_time=rec.publish_time, sequence=rec.sequence)
            record.count += 1
            self.summary.include(rec.log_time)

    def finish(self) -> None:
        self.writer.add_metadata('rosbag2', {'serialized_metadata': information_yaml(self.summary)})
        self.writer.finish()


def _copy_readable(src: Path, dst: Path, copier_args: tuple) -> tuple[BagSummary, int, str, bool]:
    """Copy every record of ``src`` up to the first damaged one (chunk CRCs checked) into ``dst``.

    Returns (summary, offset of the end of the last good record [B], the error that ended it, whether
    the source was complete).
    """
    good_offset, error, complete = 0, '', False
    with open(src, 'rb') as f, open(dst, 'wb') as out:
        copier = _Copier(out, *copier_args)
        try:
            for record in StreamReader(f, emit_chunks=True).records:
                inner = breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else [record]
                for rec in inner:
                    copier.add(rec)
                good_offset = f.tell()
                complete = complete or isinstance(record, Footer)
        except Exception as exc:  # noqa: BLE001 - any damage ends the readable part
            error = f'{type(exc).__name__} {exc}'.strip()
        copier.finish()
        out.flush()
        os.fsync(out.fileno())
    return copier.summary, good_offset, error, complete


def _qos_from_yaml(text: str) -> QosSpec | None:
    try:
        profiles = yaml.safe_load(text) or []
        p = profiles[0]
        return QosSpec(reliability=Reliability(p['reliability']), durability=Durability(p['durability']),
                       depth=int(p['depth']))
    except (yaml.YAMLError, LookupError, TypeError, ValueError):
        return None


def recover(bag_dir: os.PathLike | str, *, keep_damaged: bool = True) -> RecoveryReport:
    """Repair ``bag_dir`` in place (see module docstring); returns what was recovered and lost."""
    bag_dir = Path(bag_dir)
    path = mcap_path(bag_dir)
    if not path.is_file():
        raise FileNotFoundError(f'{bag_dir} holds no {path.name}')
    old = read_metadata(bag_dir) or {}
    checkpoint = {t['topic_metadata']['name']: t['message_count']
                  for t in old.get('topics_with_message_count', [])}
    tmp = path.with_name(path.name + '.recovering')
    summary, good_offset, error, complete = _copy_readable(path, tmp, (path.name, old.get('custom_data') or {}))
    report = RecoveryReport(bag_dir=bag_dir, was_complete=complete,
                            recovered={t.name: t.count for t in summary.topics}, checkpoint=checkpoint,
                            lost_tail_bytes=path.stat().st_size - good_offset, tail_error=error,
                            start_ns=summary.start_ns, end_ns=summary.end_ns)
    if complete:
        tmp.unlink()
    else:
        if keep_damaged:
            os.replace(path, path.with_name(path.name + '.damaged'))
        os.replace(tmp, path)
    write_metadata(bag_dir, summary, fsync=True)
    return report


def main(argv: list[str] | None = None) -> int:
    """``python -m rehab_robot.bag.recover BAG [BAG …]``: repair bags, print what was recovered."""
    import argparse
    parser = argparse.ArgumentParser(prog='python -m rehab_robot.bag.recover', description=main.__doc__)
    parser.add_argument('bags', nargs='+', help='bag directories')
    parser.add_argument('--no-keep', action='store_true', help='do not keep the damaged original')
    args = parser.parse_args(argv)
    for bag in args.bags:
        print(recover(bag, keep_damaged=not args.no_keep).describe())
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
