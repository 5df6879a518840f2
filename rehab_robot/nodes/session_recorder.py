"""session_recorder: records the session's topics to a rosbag2-compatible MCAP bag in bags/.

Subscribes to every contract topic (parameter ``topics``) without deserialising anything
(``raw=True``: DESIGN §2 — a raw subscription costs a fraction of a deserialising one) and writes
the bytes as they arrived, stamped with the receive time (wall clock; the ROS clock when
``use_sim_time`` is true). Subscriptions ask for the contract's reliability and durability with a
deep queue (``queue_depth``), so a reliable publisher loses nothing to a busy recorder and latched
topics (/robot_description) are caught when the recorder starts late. Crash safety comes from the
writer: at most ``flush_period`` [s] is lost on SIGKILL, nothing on SIGINT/SIGTERM (exit 0, bag
closed).

Publishes /recorder/status (latched, 1 Hz and whenever a publisher (un)matches): the bag path and,
per topic, messages recorded and publishers matched — a test or operator waits on it to know
recording is live before the session starts.

Parameters (all read-only): topics, output_dir, bag_path, flush_period, chunk_bytes, compression,
queue_depth.
"""
from __future__ import annotations

import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks

from .. import graph
from ..bag.writer import BagWriter, WriterOptions
from ..convert import RecorderStatus, recorder_status_msg
from .node_help import help_requested, usage
from .runtime import ParamSpec, RehabNode, run_node


def _topic_list_problem(entries: list) -> str | None:
    if not entries:
        return 'must name at least one topic'
    for entry in entries:
        try:
            parse_topic_entry(entry)
        except (KeyError, ValueError) as exc:
            return str(exc)
    return None


def parse_topic_entry(entry: str) -> tuple[str, str, graph.QosSpec]:
    """(name, type, QoS) of a ``topics`` entry: a contract topic, or ``/name:pkg/msg/Type`` for others."""
    if ':' in entry:
        name, type_name = entry.split(':', 1)
        graph.msg_class(type_name)
        return name, type_name, graph.STREAM_QOS
    spec = graph.topic(entry)
    return spec.name, spec.type_name, spec.qos


PARAMS = (
    ParamSpec(name='topics', default=[t.name for t in graph.TOPICS if t is not graph.RECORDER_STATUS], read_only=True,
              description='topics to record: contract names, or /name:pkg/msg/Type for others',
              check=_topic_list_problem),
    ParamSpec(name='output_dir', default='bags', read_only=True,
              description='directory for new bags (used when bag_path is empty)'),
    ParamSpec(name='bag_path', default='', read_only=True,
              description="the bag directory to create; '' = <output_dir>/session_<UTC date_time>"),
    ParamSpec(name='flush_period', default=0.5, lo=0.05, hi=10.0, read_only=True,
              description='[s] longest time data waits in memory; what a SIGKILL can lose'),
    ParamSpec(name='chunk_bytes', default=256 * 1024, lo=4096, hi=64 * 1024 * 1024, read_only=True,
              description='[B] MCAP chunk size before compression'),
    ParamSpec(name='compression', default='zstd', choices=('zstd', 'none'), read_only=True,
              description='MCAP chunk compression'),
    ParamSpec(name='queue_depth', default=1000, lo=1, hi=10000, read_only=True,
              description='[messages] subscription queue per topic (absorbs writer stalls)'),
)


#: Raw subscriptions on the EventsExecutor cost ~1/5 of deserialising ones on SingleThreadedExecutor
#: (rehab-robot bench executors).
EXECUTOR = 'events'


def default_bag_path(output_dir: str) -> Path:
    """``<output_dir>/session_<UTC YYYYmmdd_HHMMSS>`` (with a suffix if that exists already)."""
    base = Path(output_dir) / datetime.now(timezone.utc).strftime('session_%Y%m%d_%H%M%S')
    path, n = base, 1
    while path.exists():
        path, n = base.with_name(f'{base.name}_{n}'), n + 1
    return path


class SessionRecorder(RehabNode):
    """Raw subscriptions → BagWriter."""

    drain_limit_s = 1.0   # on SIGINT/SIGTERM, write what DDS already delivered before closing

    def __init__(self, **kwargs):
        super().__init__('session_recorder', **kwargs)
        p = self.declare_params(PARAMS)
        entries = [parse_topic_entry(e) for e in p['topics']]
        path = Path(p['bag_path']) if p['bag_path'] else default_bag_path(p['output_dir'])
        options = WriterOptions(chunk_bytes=p['chunk_bytes'], flush_period_s=p['flush_period'],
                                compression=p['compression'])
        self._writer = BagWriter(path, options=options, custom_data={
            'recorder': 'rehab_robot session_recorder', 'started_utc': datetime.now(timezone.utc).isoformat()})
        sim_time = self.get_parameter('use_sim_time').value
        self._now_ns = (lambda: self.get_clock().now().nanoseconds) if sim_time else time.time_ns
        self._subs = []
        self._status_pub = None
        for name, type_name, qos in entries:
            self._writer.add_topic(name, type_name, qos=qos)
            self._subs.append(self.create_subscription(
                graph.msg_class(type_name), name, self._writer_callback(name),
                qos.to_rclpy(depth=max(qos.depth, p['queue_depth'])), raw=True,
                event_callbacks=SubscriptionEventCallbacks(incompatible_qos=self._incompatible(name),
                                                           matched=lambda _info: self._publish_status())))
        self._status_pub = self.create_publisher(graph.RECORDER_STATUS.msg_class(), graph.RECORDER_STATUS.name,
                                                 graph.RECORDER_STATUS.qos.to_rclpy())
        # Steady timers: sim time may stand still, the flush deadline must not.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p['flush_period'] / 2, self._writer.flush_if_due, clock=steady)
        self.create_timer(1.0 / graph.RECORDER_STATUS.rate_hz, self._publish_status, clock=steady)
        self._publish_status()
        self.get_logger().info(f'recording {len(entries)} topics to {path}')

    @property
    def bag_dir(self) -> Path:
        return self._writer.bag_dir

    def _writer_callback(self, topic: str):
        write, now = self._writer.write, self._now_ns
        return lambda data: write(topic, now(), data)

    def _publish_status(self) -> None:
        if self._writer is None or self._status_pub is None:
            return
        counts = self._writer.counts
        topics = {sub.topic_name: (counts.get(sub.topic_name, 0), sub.get_publisher_count()) for sub in self._subs}
        status = RecorderStatus(bag=str(self._writer.bag_dir), topics=topics)
        self._status_pub.publish(recorder_status_msg(self._now_ns() / 1e9, status))

    def activity(self) -> int:
        return sum(self._writer.counts.values()) if self._writer else 0

    def _incompatible(self, topic: str):
        def warn(event) -> None:
            self.warn_throttled(f'qos:{topic}', f'{topic}: a publisher offers QoS this recorder cannot match '
                                                f'(policy {event.last_policy_kind}); it is not recorded', 5.0)
        return warn

    def close(self) -> None:
        writer, self._writer = getattr(self, '_writer', None), None
        if writer is None:
            return
        writer.close()
        counts = ', '.join(f'{t} {n}' for t, n in writer.counts.items() if n)
        self.get_logger().info(f'bag closed: {writer.bag_dir} ({counts or "no messages"})')


def main(args: list[str] | None = None) -> int:
    if help_requested(sys.argv[1:] if args is None else args[1:]):
        print(usage('session_recorder', __doc__, PARAMS), end='')
        return 0
    return run_node(SessionRecorder, args, executor=EXECUTOR)


if __name__ == '__main__':
    sys.exit(main())
