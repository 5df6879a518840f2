"""The per-movement EMG trigger TC_mov (paper eq. 22) with hysteresis and minimum on/off times.

Eq. 22's product means a movement is triggered only when *every* channel of its set is above its own
threshold (DESIGN §5). Raw eq. 22 chatters when an envelope hovers at its threshold, so:

* on:  every channel of the set above its threshold T_ch (eq. 22 itself);
* off: any channel of the set below ``off_fraction`` · T_ch (hysteresis band in between);
* once on, it stays on for at least ``min_on_time``; once off, it stays off for ``min_off_time``;
* a blocked movement (one of its channels has an electrode fault) is off at once, overriding the
  minimum on-time, and cannot come on while blocked;
* without thresholds (not calibrated yet) every movement is off.

The state machine runs per sample, but only transitions are looked for one by one: a block in which
no movement can change state costs a few vectorised operations for all movements together.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError, InvalidInput


@dataclass(frozen=True, kw_only=True)
class Movement:
    """A movement of the upper limb and the muscles (channel names) that must all be active for it."""
    name: str
    channels: tuple[str, ...]


@dataclass(frozen=True, kw_only=True)
class EmgMuscleMap:
    """The recorded channels in order and the movements they serve (config/emg_muscles.yaml)."""
    channels: tuple[str, ...]
    movements: tuple[Movement, ...]

    def __post_init__(self) -> None:
        if not self.channels or len(set(self.channels)) != len(self.channels):
            raise ConfigurationError('channels', self.channels, 'must be non-empty and unique')
        names = [m.name for m in self.movements]
        if len(set(names)) != len(names):
            raise ConfigurationError('movements', names, 'movement names must be unique')
        for m in self.movements:
            if not m.channels:
                raise ConfigurationError(f'movements.{m.name}', m.channels, 'needs at least one channel')
            unknown = [c for c in m.channels if c not in self.channels]
            if unknown:
                raise ConfigurationError(f'movements.{m.name}', unknown[0],
                                         f'unknown channel (channels: {", ".join(self.channels)})')

    @property
    def movement_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.movements)

    def mask(self) -> np.ndarray:
        """(n_channels, n_movements) 0/1 matrix: channel c belongs to movement m."""
        out = np.zeros((len(self.channels), len(self.movements)))
        for j, m in enumerate(self.movements):
            for c in m.channels:
                out[self.channels.index(c), j] = 1.0
        return out


@dataclass(frozen=True, kw_only=True)
class TriggerConfig:
    """``off_fraction`` [-] of T_ch below which a triggered movement turns off (hysteresis);
    ``min_on_time`` and ``min_off_time`` [s] the shortest on and off periods."""
    off_fraction: float = 0.8
    min_on_time: float = 0.1
    min_off_time: float = 0.05

    def __post_init__(self) -> None:
        if not 0.0 < self.off_fraction <= 1.0:
            raise ConfigurationError('off_fraction', self.off_fraction, 'must be within (0, 1]')
        for name in ('min_on_time', 'min_off_time'):
            if not 0.0 <= getattr(self, name) <= 10.0:
                raise ConfigurationError(name, getattr(self, name), 'must be within [0, 10] s')


def check_thresholds(thresholds, n_channels: int) -> np.ndarray:
    """Thresholds [µV] as a (n_channels,) array; InvalidInput unless each is finite and > 0."""
    t = np.asarray(thresholds, dtype=float)
    if t.shape != (n_channels,):
        raise InvalidInput('EMG thresholds shape', t.shape, f'must be ({n_channels},)')
    bad = ~(t > 0.0) | ~np.isfinite(t)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InvalidInput(f'EMG threshold [{i}]', float(t[i]), 'must be finite and > 0 µV')
    return t


class MovementTrigger:
    """Per-movement trigger states (eq. 22) of a stream of envelope blocks."""

    def __init__(self, muscle_map: EmgMuscleMap, config: TriggerConfig, sample_rate: float):
        self.muscle_map = muscle_map
        self.config = config
        # Each movement's channel indices, padded with its first channel (a min over them is unchanged).
        sets = [[muscle_map.channels.index(c) for c in m.channels] for m in muscle_map.movements]
        width = max((len(s) for s in sets), default=1)
        members = np.array([s + s[:1] * (width - len(s)) for s in sets], dtype=np.intp).reshape(-1, width)
        self._member_columns = [members[:, j].copy() for j in range(width)]
        self._min_on = max(1, int(round(config.min_on_time * sample_rate)))
        self._min_off = max(1, int(round(config.min_off_time * sample_rate)))
        self.thresholds: np.ndarray | None = None
        self._inverse = None
        self.reset()

    def reset(self) -> None:
        """All movements off, free to turn on at once."""
        n_mov = len(self.muscle_map.movements)
        self._state = np.zeros(n_mov, dtype=bool)
        self._elapsed = np.full(n_mov, self._min_off, dtype=np.int64)  # samples spent in the state

    def set_thresholds(self, thresholds) -> None:
        """Set T_ch [µV] per channel (order of ``muscle_map.channels``), or None to disarm."""
        if thresholds is None:
            self.thresholds = self._inverse = None
            self.reset()
            return
        self.thresholds = check_thresholds(thresholds, len(self.muscle_map.channels))
        self._inverse = 1.0 / self.thresholds

    @property
    def state(self) -> np.ndarray:
        """Trigger state per movement after the last sample processed."""
        return self._state.copy()

    def process(self, envelope: np.ndarray, blocked: np.ndarray) -> np.ndarray:
        """Trigger state TC_mov after each sample, (n, n_movements) bool, from the envelope [µV]
        (n, n_channels) and the per-sample ``blocked`` flags (n, n_movements) bool (eq. 22).

        A movement's level is min over its channels of E_ch / T_ch: above 1 means every channel is
        above its threshold (eq. 22), below ``off_fraction`` means one has fallen under the band.
        """
        n = envelope.shape[0]
        if self._inverse is None:
            return np.zeros((n, self._state.size), dtype=bool)
        ratio = envelope * self._inverse
        self._elapsed += n
        if not self._state.any() and not ratio.max(initial=0.0) > 1.0:
            return np.zeros((n, self._state.size), dtype=bool)   # at rest: nothing on, nothing can be
        level = ratio.take(self._member_columns[0], axis=1)
        for columns in self._member_columns[1:]:
            np.minimum(level, ratio.take(columns, axis=1), out=level)
        # Screen: which movements could change state in this block at all (holds aside).
        falling = level <= self.config.off_fraction
        falling |= blocked
        could = falling.any(axis=0) & self._state
        could |= (level > 1.0).any(axis=0) & ~self._state
        out = np.repeat(self._state[None, :], n, axis=0)
        if could.any():
            for m in np.flatnonzero(could):
                out[:, m] = self._walk(m, level[:, m], blocked[:, m])
        return out

    def _walk(self, m: int, level: np.ndarray, blocked: np.ndarray) -> np.ndarray:
        """Movement m through a block that may hold transitions, one transition at a time."""
        n = level.shape[0]
        out = np.empty(n, dtype=bool)
        state, elapsed, i = bool(self._state[m]), int(self._elapsed[m]) - n, 0
        while i < n:
            since = np.arange(n - i) + elapsed
            if state:
                switch = (level[i:] <= self.config.off_fraction) & (since >= self._min_on) | blocked[i:]
            else:
                switch = (level[i:] > 1.0) & ~blocked[i:] & (since >= self._min_off)
            hits = np.flatnonzero(switch)
            if hits.size == 0:
                out[i:] = state
                elapsed += n - i
                break
            k = i + int(hits[0])
            out[i:k] = state
            state = not state
            out[k] = state
            elapsed, i = 1, k + 1
        self._state[m], self._elapsed[m] = state, elapsed
        return out
