"""A short history of stamped values, to pair a sample with the newest value at or before its time.

The force sensor driver maps each force sample to joint space with the Jacobians of the joint
configuration at that sample's instant: the newest /joint_states whose stamp is ≤ the force
sample's stamp (never a later one: that would use the future). Stamps are integer ns and strictly
increasing; the history keeps the last ``capacity`` values.
"""
from __future__ import annotations

import bisect
from typing import Generic, TypeVar

from .errors import ConfigurationError, InvalidInput

T = TypeVar('T')


class StampedHistory(Generic[T]):
    """The last ``capacity`` (stamp [ns], value) pairs, stamps strictly increasing."""

    def __init__(self, capacity: int = 64):
        if not isinstance(capacity, int) or not 1 <= capacity <= 100_000:
            raise ConfigurationError('capacity', capacity, 'must be an integer within [1, 100000]')
        self.capacity = capacity
        self._stamps: list[int] = []
        self._values: list[T] = []

    def __len__(self) -> int:
        return len(self._stamps)

    @property
    def newest_stamp(self) -> int | None:
        """Stamp [ns] of the newest value, None when empty."""
        return self._stamps[-1] if self._stamps else None

    def clear(self) -> None:
        self._stamps.clear()
        self._values.clear()

    def push(self, stamp_ns: int, value: T) -> None:
        """Append a value; InvalidInput if its stamp is not after the newest one's."""
        if self._stamps and not stamp_ns > self._stamps[-1]:
            raise InvalidInput('stamp [ns]', stamp_ns, f'must be after the newest one ({self._stamps[-1]} ns)')
        self._stamps.append(int(stamp_ns))
        self._values.append(value)
        if len(self._stamps) > self.capacity:
            del self._stamps[0], self._values[0]

    def at_or_before(self, stamp_ns: int) -> tuple[int, T] | None:
        """(stamp, value) of the newest value stamped ≤ ``stamp_ns``; None if all are later."""
        i = bisect.bisect_right(self._stamps, stamp_ns)
        return None if i == 0 else (self._stamps[i - 1], self._values[i - 1])
