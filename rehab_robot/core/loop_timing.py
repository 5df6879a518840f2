"""The control loop's timing as the hardware sees it: state → command latency, command period, misses.

The simulator (the robot) notes when it published each /joint_states stamp and when a command
carrying that stamp came back — the loop's real latency, including both DDS hops and the
controller's scheduling, measured where it matters (no extra subscriber that adds load or its own
delay). From the same arrivals: the command period error |Δt − period| and the states never answered.
"""
from __future__ import annotations

from collections import OrderedDict

import numpy as np

NS = 1_000_000_000


def percentiles(values, unit: float) -> dict[str, float | None]:
    """p50 / p99 / max of ``values`` divided by ``unit`` (None each when there are none)."""
    if len(values) == 0:
        return {'p50': None, 'p99': None, 'max': None}
    x = np.asarray(values, dtype=float) / unit
    return {'p50': round(float(np.percentile(x, 50)), 3), 'p99': round(float(np.percentile(x, 99)), 3),
            'max': round(float(x.max()), 3)}


class LoopTiming:
    """Publication and answer times [s, one monotonic clock] of the loop's states, keyed by stamp [ns].

    ``settle`` [s]: the first seconds after the first answer are left out (discovery, first callbacks).
    ``capacity``: states kept waiting for an answer (older ones count as unanswered)."""

    def __init__(self, *, period: float, settle: float = 1.0, capacity: int = 1000):
        self.period = period
        self.settle = settle
        self._waiting: OrderedDict[int, float] = OrderedDict()
        self._capacity = capacity
        self._first_answer: float | None = None
        self._latency: list[float] = []
        self._arrivals: list[float] = []
        self.published = 0
        self.unanswered = 0

    def _counting(self, sent: float) -> bool:
        """Whether a state published at ``sent`` is in the window (from the first answer + settle, less
        one period: the state that answer was for counts too)."""
        return self._first_answer is not None and sent + self.period > self._first_answer + self.settle

    def state_published(self, stamp_ns: int, now: float) -> None:
        """/joint_states ``stamp_ns`` went out at ``now``."""
        self._waiting[stamp_ns] = now
        while len(self._waiting) > self._capacity:
            _, at = self._waiting.popitem(last=False)
            if self._counting(at):
                self.unanswered += 1
                self.published += 1

    def command_received(self, stamp_ns: int, now: float) -> None:
        """A command answering ``stamp_ns`` arrived at ``now`` (a repeat or an unknown stamp is ignored)."""
        if self._first_answer is None:
            self._first_answer = now
        sent = self._waiting.pop(stamp_ns, None)
        if sent is None:
            return
        # states published before this one and never answered: the controller skipped them
        skipped = [s for s in self._waiting if s < stamp_ns]
        for s in skipped:
            if self._counting(self._waiting.pop(s)):
                self.unanswered += 1
                self.published += 1
        if self._counting(sent):
            self.published += 1
            self._latency.append(now - sent)
            self._arrivals.append(now)

    def summary(self) -> dict:
        """Latency and period error [ms] (p50/p99/max), commands, states resolved (answered or skipped; the
        last few, still in flight, are not), unanswered states and their share [%]."""
        intervals = np.diff(self._arrivals)
        counted = self.published
        return {'commands': len(self._arrivals), 'states': counted,
                'latency_ms': percentiles(self._latency, 1e-3),
                'period_error_ms': percentiles(np.abs(intervals - self.period), 1e-3),
                'unanswered': self.unanswered,
                'unanswered_percent': round(100.0 * self.unanswered / counted, 3) if counted else None}
