"""Continuity of a stream of sample blocks: does a block start where the last one ended?

A block (EMG or bridge samples) carries the time of its first sample ``t0_ns`` and the sample period
``dt_ns`` [ns]; the next block of a continuous stream starts at ``t0_ns + n·dt_ns``. A streaming
filter fed blocks that are not contiguous filters a signal that never existed, so a consumer must
know, per block, which of these it is (:class:`BlockTiming`):

* FIRST: nothing seen yet (or after ``reset``);
* CONTIGUOUS: starts where expected (within half a sample period, for publishers that round);
* GAP: starts later than expected — samples were lost; ``gap_ns`` > 0 says how many ns;
* REPEAT: starts exactly where the previous accepted block started — that block sent again (a
  lockstep simulator repeats its first messages until the graph answers): nothing new, no error;
* OVERLAP: starts earlier than expected, by less than ``restart_jump_ns`` — a duplicate or
  out-of-order block (its data were already seen or are older than what was seen);
* RESTART: starts earlier by ``restart_jump_ns`` or more — the publisher started a new stream (a
  restarted simulator, a replayed bag looping).

What to do with each is the consumer's choice; :meth:`SampleStreamClock.check` only judges.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

from .errors import ConfigurationError, InvalidInput


class BlockTiming(enum.Enum):
    """How a block's start relates to the end of the previous accepted block."""
    FIRST = 'first'
    CONTIGUOUS = 'contiguous'
    GAP = 'gap'
    REPEAT = 'repeat'
    OVERLAP = 'overlap'
    RESTART = 'restart'


@dataclass(frozen=True, kw_only=True)
class TimingVerdict:
    """``gap_ns`` [ns] = t0 − expected start (> 0: samples missing, < 0: overlap); 0 for FIRST."""
    timing: BlockTiming
    gap_ns: int


class SampleStreamClock:
    """The expected start [ns] of the next block of one stream."""

    def __init__(self, *, restart_jump_ns: int = 1_000_000_000):
        if not isinstance(restart_jump_ns, int) or not restart_jump_ns > 0:
            raise ConfigurationError('restart_jump_ns', restart_jump_ns, 'must be a positive integer [ns]')
        self.restart_jump_ns = restart_jump_ns
        self.expected_ns: int | None = None
        self.last_t0_ns: int | None = None

    def reset(self) -> None:
        """Forget the stream: the next block is FIRST."""
        self.expected_ns = self.last_t0_ns = None

    def check(self, t0_ns: int, dt_ns: int) -> TimingVerdict:
        """Judge a block starting at ``t0_ns`` with period ``dt_ns`` [ns] (the clock is not moved)."""
        if not dt_ns > 0:
            raise InvalidInput('dt_ns', dt_ns, 'must be > 0')
        if self.expected_ns is None:
            return TimingVerdict(timing=BlockTiming.FIRST, gap_ns=0)
        gap = int(t0_ns) - self.expected_ns
        if int(t0_ns) == self.last_t0_ns:
            return TimingVerdict(timing=BlockTiming.REPEAT, gap_ns=gap)
        if 2 * abs(gap) < dt_ns:
            return TimingVerdict(timing=BlockTiming.CONTIGUOUS, gap_ns=gap)
        if gap > 0:
            return TimingVerdict(timing=BlockTiming.GAP, gap_ns=gap)
        if -gap < self.restart_jump_ns:
            return TimingVerdict(timing=BlockTiming.OVERLAP, gap_ns=gap)
        return TimingVerdict(timing=BlockTiming.RESTART, gap_ns=gap)

    def accept(self, t0_ns: int, dt_ns: int, n_samples: int) -> None:
        """Record that the block (t0_ns, dt_ns, n_samples) was consumed."""
        self.expected_ns = int(t0_ns) + int(dt_ns) * int(n_samples)
        self.last_t0_ns = int(t0_ns)
