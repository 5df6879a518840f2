"""When a lockstep consumer may answer: the inputs it needs for time t have arrived (pure function).

In a lockstep run every node reads sim time; a consumer that answers a /joint_states message stamped t
must use exactly the inputs that a real-time run would have had, or the run is not reproducible. An input
published every ``period`` at multiples of the period, with the data of that instant, is ready for t once
a message stamped at the latest multiple ≤ t (or later) is in. Stamps are integer nanoseconds so that
the comparison is exact.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class InputRequirement:
    """One input: its name, publish period [ns] (0 = must match t exactly) and phase offset [ns]."""
    name: str
    period_ns: int
    offset_ns: int = 0

    def __post_init__(self) -> None:
        if not self.period_ns >= 0:
            raise ValueError(f'{self.name}: period_ns {self.period_ns!r} must be ≥ 0')

    def needed_stamp(self, t_ns: int) -> int:
        """The stamp [ns] a message must have (at least) to count as this input at time t."""
        if self.period_ns == 0:
            return t_ns
        if t_ns < self.offset_ns:
            return -1  # the first message of this input describes a later instant
        k = (t_ns - self.offset_ns) // self.period_ns
        return k * self.period_ns + self.offset_ns


def missing_inputs(t_ns: int, latest_stamps: dict[str, int | None],
                   requirements: tuple[InputRequirement, ...]) -> tuple[str, ...]:
    """Names of the inputs not yet in for time t (empty tuple: ready to answer).

    ``latest_stamps`` maps input names to the stamp [ns] of the newest message received (None: none yet).
    An input whose needed stamp is before the start of time (negative) is never waited for.
    """
    missing = []
    for req in requirements:
        needed = req.needed_stamp(t_ns)
        if needed < 0:
            continue
        latest = latest_stamps.get(req.name)
        if latest is None or latest < needed:
            missing.append(req.name)
    return tuple(missing)
