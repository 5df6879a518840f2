"""bag_player: publishes a recorded bag onto the graph with its original timing.

Messages go out as recorded (raw CDR, never deserialised) at their log times scaled by ``rate``,
on the contract's QoS (other topics: reliable, volatile, depth 10). With ``clock`` true the player
also publishes ``/clock`` from bag time at ``clock_rate`` [Hz] (a recorded /clock is then not
replayed), so nodes started with ``use_sim_time:=true`` run on the session's time. Playback runs in
its own thread so timing never waits on the executor; the node ends itself (exit 0) when the bag
is done unless ``loop`` is set.

Parameters (read-only): bag, rate, topics, loop, clock, clock_rate, delay, wait_for_subscribers.
"""
from __future__ import annotations

import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from .. import graph
from ..bag.reader import bag_topics, read_messages
from ..convert import clock_msg
from ..core.errors import ConfigurationError
from .node_help import help_requested, usage
from .runtime import ParamSpec, RehabNode, run_node

PARAMS = (
    ParamSpec(name='bag', default='', read_only=True, required=True, description='the bag directory to play'),
    ParamSpec(name='rate', default=1.0, lo=0.01, hi=100.0, read_only=True,
              description='[1] playback speed factor (2.0 = twice as fast)'),
    ParamSpec(name='topics', default=[''], read_only=True,
              description="topics to play; [''] = every topic in the bag"),
    ParamSpec(name='loop', default=False, read_only=True, description='start over at the end'),
    ParamSpec(name='clock', default=False, read_only=True, description='publish /clock from bag time'),
    ParamSpec(name='clock_rate', default=100.0, lo=1.0, hi=1000.0, read_only=True,
              description='[Hz] /clock publish rate (with clock true)'),
    ParamSpec(name='delay', default=0.0, lo=0.0, hi=60.0, read_only=True,
              description='[s] wait before playing (after subscribers, if waited for)'),
    ParamSpec(name='wait_for_subscribers', default=False, read_only=True,
              description='hold playback until every played topic has a subscriber'),
)


@dataclass(frozen=True, kw_only=True)
class PlaybackPlan:
    """What to play: the bag, its topics, the speed and the clock."""
    bag: Path
    topics: tuple[str, ...]
    rate: float
    loop: bool
    clock: bool
    clock_period_s: float


class BagPlayer(RehabNode):
    """A thread that sleeps until each message is due, then publishes its bytes."""

    def __init__(self, **kwargs):
        super().__init__('bag_player', **kwargs)
        p = self.declare_params(PARAMS)
        bag = Path(p['bag'])
        if not bag.is_dir():
            raise ConfigurationError('bag', p['bag'], 'is not a bag directory')
        available = {t.name: t for t in bag_topics(bag)}
        wanted = [t for t in p['topics'] if t] or list(available)
        missing = sorted(set(wanted) - set(available))
        if missing:
            raise ConfigurationError('topics', missing, f'not in the bag (it holds: {", ".join(available)})')
        if p['clock']:
            wanted = [t for t in wanted if t != graph.CLOCK.name]
        self.plan = PlaybackPlan(bag=bag, topics=tuple(wanted), rate=p['rate'], loop=p['loop'], clock=p['clock'],
                                 clock_period_s=1.0 / p['clock_rate'])
        self._pubs = {name: self.create_publisher(graph.msg_class(available[name].msgtype), name,
                                                  _qos(name)) for name in wanted}
        self._clock_pub = (self.create_publisher(graph.CLOCK.msg_class(), graph.CLOCK.name,
                                                 graph.CLOCK.qos.to_rclpy()) if p['clock'] else None)
        self.published = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._play, args=(p['delay'], p['wait_for_subscribers']),
                                        name='playback', daemon=True)

    def start(self) -> None:
        plan = self.plan
        self.get_logger().info(f'playing {plan.bag} ({", ".join(plan.topics)}) at ×{plan.rate:g}'
                               + (', looping' if plan.loop else '') + (', publishing /clock' if plan.clock else ''))
        self._thread.start()

    def _play(self, delay: float, wait_for_subscribers: bool) -> None:
        try:
            if wait_for_subscribers:
                while not self._stop.is_set() and any(p.get_subscription_count() == 0 for p in self._pubs.values()):
                    self._stop.wait(0.02)
            if self._stop.wait(delay):
                return
            while not self._stop.is_set():
                self._play_once()
                if not self.plan.loop:
                    break
        except Exception as exc:  # noqa: BLE001 - the thread must report, not vanish
            self.get_logger().error(f'playback failed: {type(exc).__name__}: {exc}')
        finally:
            self.finish()

    def _play_once(self) -> None:
        wall0 = None
        next_clock = 0.0
        for m in read_messages(self.plan.bag, topics=self.plan.topics, raw=True):
            if wall0 is None:
                wall0, bag0 = time.monotonic(), m.timestamp_ns
            due = wall0 + (m.timestamp_ns - bag0) / 1e9 / self.plan.rate
            while self._clock_pub is not None and wall0 + next_clock <= due:
                if self._wait_until(wall0 + next_clock):
                    return
                self._clock_pub.publish(clock_msg((bag0 + next_clock * self.plan.rate * 1e9) / 1e9))
                next_clock += self.plan.clock_period_s
            if self._wait_until(due):
                return
            self._pubs[m.topic].publish(m.message)
            self.published += 1

    def _wait_until(self, deadline: float) -> bool:
        """Sleep until ``deadline`` (time.monotonic) [s]; True if asked to stop meanwhile."""
        remaining = deadline - time.monotonic()
        return self._stop.wait(remaining) if remaining > 0 else self._stop.is_set()

    def close(self) -> None:
        self._stop.set()
        if getattr(self, '_thread', None) is not None and self._thread.is_alive():
            self._thread.join(timeout=1.0)
        self.get_logger().info(f'published {self.published} messages')


def _qos(name: str):
    try:
        return graph.topic(name).qos.to_rclpy()
    except KeyError:
        return graph.STREAM_QOS.to_rclpy()


def main(args: list[str] | None = None) -> int:
    if help_requested(sys.argv[1:] if args is None else args[1:]):
        print(usage('bag_player', __doc__, PARAMS), end='')
        return 0
    return run_node(BagPlayer, args)


if __name__ == '__main__':
    sys.exit(main())
