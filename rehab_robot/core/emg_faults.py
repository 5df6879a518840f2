"""Electrode faults of the raw sEMG, per channel: flat line, pinned at an amplifier rail, mains hum.

The raw (unfiltered) signal is judged over consecutive, non-overlapping analysis windows counted
from the stream's first sample (not from block boundaries, so the verdicts do not depend on how the
stream is cut into blocks). Per window and channel, in order of precedence:

* RAIL: at least ``rail_fraction`` of the samples have |x| ≥ ``rail_margin`` · ``full_scale``
  (the amplifier saturates: a lead off, or a DC offset beyond the input range);
* FLAT: the standard deviation is below ``flat_std`` [µV] (no signal reaches the amplifier);
* MAINS_HUM: the power at the mains frequency exceeds ``hum_dominance`` times the rest of the
  (mean-removed) signal's power (a high-impedance contact picking up the mains). The mains power is a
  single-bin DFT of the window at ``mains_hz`` — what the Goertzel recurrence computes — done as one
  product for all channels; the window should hold a whole number of mains periods (100 ms holds 5
  of 50 Hz and 6 of 60 Hz) so that the bin sits on the frequency.

A fault is reported from the sample after the window that showed it and clears only after
``clear_windows`` consecutive clean windows, so an intermittent contact does not flicker.
Before the first window is complete every channel is OK.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError


class ChannelFault(enum.IntEnum):
    """The fault state of one channel (integer codes, so per-sample arrays stay numeric)."""
    OK = 0
    FLAT = 1
    RAIL = 2
    MAINS_HUM = 3


@dataclass(frozen=True, kw_only=True)
class FaultConfig:
    """``window`` [s]; ``flat_std`` [µV]; ``full_scale`` [µV] the amplifier range ±; ``rail_margin``
    [-] share of full scale that counts as at the rail; ``rail_fraction`` [-] share of a window's
    samples at the rail that makes a fault; ``mains_hz`` [Hz]; ``hum_dominance`` [-] mains power over
    the rest of the power; ``clear_windows`` clean windows needed to clear a fault."""
    window: float = 0.1
    flat_std: float = 0.2
    full_scale: float = 5000.0
    rail_margin: float = 0.99
    rail_fraction: float = 0.2
    mains_hz: float = 50.0
    hum_dominance: float = 10.0
    clear_windows: int = 5

    def __post_init__(self) -> None:
        checks = (('window', 0.01, 10.0), ('flat_std', 0.0, 1000.0), ('full_scale', 1.0, 1e7),
                  ('rail_margin', 0.5, 1.0), ('rail_fraction', 0.0, 1.0), ('mains_hz', 1.0, 1000.0),
                  ('hum_dominance', 0.1, 1e6))
        for name, lo, hi in checks:
            if not lo <= getattr(self, name) <= hi:
                raise ConfigurationError(name, getattr(self, name), f'must be within [{lo}, {hi}]')
        if not self.rail_fraction > 0.0:
            raise ConfigurationError('rail_fraction', self.rail_fraction, 'must be > 0')
        if not isinstance(self.clear_windows, int) or not 1 <= self.clear_windows <= 1000:
            raise ConfigurationError('clear_windows', self.clear_windows, 'must be an integer within [1, 1000]')


def mains_basis(config: FaultConfig, sample_rate: float, n: int) -> np.ndarray:
    """(2, n) rows cos and sin of 2π·f_mains·k/fs, k = 0…n−1: the single DFT bin at the mains."""
    phase = 2 * math.pi * config.mains_hz / sample_rate * np.arange(n)
    return np.vstack((np.cos(phase), np.sin(phase)))


def classify_window(x: np.ndarray, config: FaultConfig, sample_rate: float,
                    basis: np.ndarray | None = None) -> np.ndarray:
    """ChannelFault codes (n_channels,) of one raw window x [µV], shape (n, n_channels)."""
    n = x.shape[0]
    if basis is None:
        basis = mains_basis(config, sample_rate, n)
    at_rail = np.count_nonzero(np.abs(x) >= config.rail_margin * config.full_scale, axis=0) \
        >= config.rail_fraction * n
    centred = x - x.mean(axis=0)
    power = np.einsum('ij,ij->j', centred, centred) / n
    bin_ = basis @ centred
    # |X(f)|²·2/n² is the power of a sinusoid at f (amplitude²/2).
    hum = 2.0 * np.einsum('ij,ij->j', bin_, bin_) / (n * n)
    other = np.maximum(power - hum, 0.0)
    codes = np.zeros(x.shape[1], dtype=np.int8)
    codes[hum > config.hum_dominance * other] = ChannelFault.MAINS_HUM
    codes[power < config.flat_std ** 2] = ChannelFault.FLAT
    codes[at_rail] = ChannelFault.RAIL
    return codes


class FaultMonitor:
    """Per-channel fault state of a raw stream of (n_samples, n_channels) blocks [µV]."""

    def __init__(self, config: FaultConfig, sample_rate: float, n_channels: int):
        self.config = config
        self.sample_rate = sample_rate
        self.n_window = max(2, int(round(config.window * sample_rate)))
        self._buffer = np.zeros((self.n_window, n_channels))
        self._basis = mains_basis(config, sample_rate, self.n_window)
        self.reset()

    def reset(self) -> None:
        """Forget the stream: every channel OK, the window empty."""
        n_channels = self._buffer.shape[1]
        self._fill = 0
        self._codes = np.zeros(n_channels, dtype=np.int8)
        self._clean = np.zeros(n_channels, dtype=np.int64)
        self._faults = (ChannelFault.OK,) * n_channels

    @property
    def faults(self) -> tuple[ChannelFault, ...]:
        """The current fault of each channel."""
        return self._faults

    def process(self, x: np.ndarray) -> np.ndarray:
        """Fault code (ChannelFault) of each channel in force at each sample, (n, n_channels) int8,
        for a checked raw block x [µV] (n, n_channels)."""
        n = x.shape[0]
        out = np.empty(x.shape, dtype=np.int8)
        start = 0
        while start < n:
            stop = min(n, start + self.n_window - self._fill)
            out[start:stop] = self._codes
            self._buffer[self._fill:self._fill + stop - start] = x[start:stop]
            self._fill += stop - start
            if self._fill == self.n_window:
                self._fill = 0
                self._judge(classify_window(self._buffer, self.config, self.sample_rate, self._basis))
            start = stop
        return out

    def _judge(self, verdict: np.ndarray) -> None:
        if not verdict.any() and not self._codes.any():
            return                                   # all healthy, as before: the usual case
        clean = verdict == ChannelFault.OK
        self._clean = np.where(clean, self._clean + 1, 0)
        cleared = clean & (self._clean >= self.config.clear_windows)
        codes = np.where(clean, np.where(cleared, ChannelFault.OK, self._codes), verdict).astype(np.int8)
        if not np.array_equal(codes, self._codes):
            self._codes = codes
            self._faults = tuple(ChannelFault(int(c)) for c in codes)
