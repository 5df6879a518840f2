"""Piecewise-constant signals known at sample times: rising edges, on-intervals, time spent per value.

A recorded state (an EMG trigger, the controller's mode, its stop level) is a sequence of samples
(tᵢ, vᵢ); between samples it keeps its last value (zero-order hold), and the last sample holds until
``end`` [s]. Before the first sample the state is unknown: a signal that starts on counts as one
rising edge at its first sample (the activation began at or before it).
"""
from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np

from .errors import InvalidInput


def _times(t, n: int | None = None) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or (n is not None and len(t) != n):
        raise InvalidInput('t', t.shape, f'must be a 1-D array of {n if n is not None else "N"} sample times [s]')
    if not np.all(np.isfinite(t)):
        raise InvalidInput('t', 'non-finite values', 'sample times must be finite [s]')
    if len(t) > 1 and not np.all(np.diff(t) >= 0.0):
        raise InvalidInput('t', 'decreasing', 'sample times must be non-decreasing [s]')
    return t


def _end(t: np.ndarray, end: float) -> float:
    if len(t) and not end >= t[-1]:
        raise InvalidInput('end', end, f'must be ≥ the last sample time {t[-1]} s')
    return float(end)


def rising_edges(t, on) -> np.ndarray:
    """Times [s] at which a boolean signal turns on (an initial on-sample counts as an edge)."""
    on = np.asarray(on, dtype=bool)
    t = _times(t, len(on))
    if not len(on):
        return np.zeros(0)
    before = np.concatenate([[False], on[:-1]])
    return t[on & ~before]


def on_intervals(t, on, end: float) -> list[tuple[float, float]]:
    """(start, stop) [s] of every stretch the signal is on, the last sample held until ``end`` [s]."""
    on = np.asarray(on, dtype=bool)
    t = _times(t, len(on))
    end = _end(t, end)
    starts = rising_edges(t, on)
    after = np.concatenate([on[1:], [False]])
    stop_idx = np.nonzero(on & ~after)[0]
    stops = [t[i + 1] if i + 1 < len(t) else end for i in stop_idx]
    return [(float(a), float(b)) for a, b in zip(starts, stops)]


def time_on(t, on, end: float) -> float:
    """Total time [s] the signal is on."""
    return float(sum(b - a for a, b in on_intervals(t, on, end)))


def durations_by_value(t, values: Sequence[Hashable], end: float) -> dict:
    """Time [s] spent at each value of a piecewise-constant signal (first sample to ``end``)."""
    t = _times(t, len(values))
    end = _end(t, end)
    spans = np.diff(np.append(t, end))
    out: dict = {}
    for value, span in zip(values, spans):
        out[value] = out.get(value, 0.0) + float(span)
    return out


def entries_into(t, values: Sequence[Hashable], target: Hashable) -> list[int]:
    """Indices of the samples where the signal enters ``target`` (from another value, or at the start)."""
    _times(t, len(values))
    return [i for i, v in enumerate(values) if v == target and (i == 0 or values[i - 1] != target)]
