"""A fixed-period loop against a steady clock: how many ticks are due now, catching up when late.

A timer callback never fires exactly on time (and on a loaded machine it may be tens of ms late). The
simulation must still advance by exactly one period per tick, so the loop asks the schedule how many
ticks are due at the steady-clock time ``now`` and runs them back to back (a catch-up burst). A late
call (more than one tick due) counts as an overrun. A backlog longer than ``max_burst`` ticks is not
worked off — that would run the plant far ahead in a burst nobody can react to — but dropped: the
schedule moves forward, and the dropped ticks are counted, so the caller can shift its stamps by
``skipped · period`` and keep them near the wall clock.
"""
from __future__ import annotations

from dataclasses import dataclass

from .errors import InvalidInput


@dataclass(frozen=True, kw_only=True)
class Due:
    """What to do at one call: run ``ticks`` ticks now; ``skipped`` ticks were dropped first."""
    ticks: int
    skipped: int


class TickSchedule:
    """Tick k is due at ``start_ns + k·period_ns`` [ns, steady clock]; tick 0 is due at once."""

    def __init__(self, period_ns: int, start_ns: int, max_burst: int = 25):
        if not (isinstance(period_ns, int) and period_ns > 0):
            raise InvalidInput('period_ns', period_ns, 'must be a positive integer [ns]')
        if not (isinstance(max_burst, int) and max_burst >= 1):
            raise InvalidInput('max_burst', max_burst, 'must be an integer ≥ 1')
        self.period_ns = period_ns
        self.max_burst = max_burst
        self._start_ns = start_ns
        self.done = 0          # ticks handed out so far
        self.overruns = 0      # calls at which more than one tick was due
        self.skipped = 0       # ticks dropped in total

    def due(self, now_ns: int) -> Due:
        """The ticks due at ``now_ns`` [ns]; they count as done when this returns."""
        n = (now_ns - self._start_ns) // self.period_ns + 1 - self.done
        if n <= 0:
            return Due(ticks=0, skipped=0)
        skipped = 0
        if n > self.max_burst:
            skipped = n - 1
            self._start_ns += skipped * self.period_ns
            self.skipped += skipped
            n = 1
        if n > 1 or skipped:
            self.overruns += 1
        self.done += n
        return Due(ticks=n, skipped=skipped)
