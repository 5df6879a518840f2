"""Streaming RMS envelope of band-passed sEMG over a sliding window T (paper eq. 21).

E_ch(t) = sqrt( (1/T) ∫_{t-T}^{t} m_ch²(τ) dτ ), discretely the root of the mean of the last
N = round(T·fs) squared samples, one value per input sample.

Default T = 100 ms: the variance of the estimate falls with the window (band-limited 20-450 Hz noise
gives ≈ 2·430·T ≈ 86 degrees of freedom, a ±8 % standard deviation of the rest envelope, which is what
keeps rest from crossing a threshold), while the onset latency grows only with the fraction of the
window a burst must fill (a 5× burst crosses a 1.4× threshold after ≈ 5 % of T = 5 ms) and the offset
lag is at most T. 100 ms is also ten publishing periods of the 100 Hz node output.

Before N samples have arrived the missing ones count as zero (the integral starts at the stream
start), so the envelope ramps up over the first window instead of reporting noisy short-window values.

Numerics: a running sum of squares per channel over a ring buffer, re-anchored to an exact sum of the
buffer every time the ring wraps (every N samples), so rounding never accumulates over a long run.
Blocks are processed in chunks that end at the wrap, which also makes the output independent of how
the stream is split into blocks.
"""
from __future__ import annotations

import numpy as np

from .errors import ConfigurationError
from .emg_filter import check_block


def window_samples(window: float, sample_rate: float) -> int:
    """The window T [s] in samples at ``sample_rate`` [Hz]: round(T·fs), at least 1."""
    if not 0.0 < sample_rate < 1e6:
        raise ConfigurationError('sample_rate', sample_rate, 'must be within (0, 1e6) Hz')
    if not 0.0 < window <= 10.0:
        raise ConfigurationError('envelope window', window, 'must be within (0, 10] s')
    n = int(round(window * sample_rate))
    if n < 1:
        raise ConfigurationError('envelope window', window, f'is shorter than one sample at {sample_rate} Hz')
    return n


class RmsEnvelope:
    """Sliding-window RMS [µV] of a stream of (n_samples, n_channels) blocks [µV] (eq. 21)."""

    def __init__(self, window: float, sample_rate: float, n_channels: int):
        self.window = window
        self.sample_rate = sample_rate
        self.n_channels = n_channels
        self.n_window = window_samples(window, sample_rate)
        self._inv_n = 1.0 / self.n_window
        self.reset()

    def reset(self) -> None:
        """Forget the stream (the window is empty again)."""
        self._ring = np.zeros((self.n_window, self.n_channels))
        self._head = 0                      # ring slot of the oldest square (next to be replaced)
        self._sum = np.zeros(self.n_channels)

    def process(self, block) -> np.ndarray:
        """RMS envelope [µV] after each sample of ``block`` [µV], shape (n, n_channels), n ≥ 0."""
        return self.process_checked(check_block(block, self.n_channels))

    def process_checked(self, x: np.ndarray) -> np.ndarray:
        """``process`` for a block already through ``check_block``."""
        if x.shape[0] <= self.n_window - self._head:
            return self._chunk(x)
        out = np.empty_like(x)
        start = 0
        while start < x.shape[0]:
            stop = min(x.shape[0], start + self.n_window - self._head)
            out[start:stop] = self._chunk(x[start:stop])
            start = stop
        return out

    def _chunk(self, x: np.ndarray) -> np.ndarray:
        """A chunk that does not run past the ring's wrap: the dropped squares sit where the new go."""
        n = x.shape[0]
        if n == 0:
            return np.empty_like(x)
        sq = x * x
        slots = slice(self._head, self._head + n)
        sums = sq - self._ring[slots]
        np.cumsum(sums, axis=0, out=sums)
        sums += self._sum
        self._ring[slots] = sq
        self._head += n
        if self._head == self.n_window:
            self._head = 0
            # Exact re-anchor: the rounding of the running updates is discarded once per window.
            self._sum = self._ring.sum(axis=0)
        else:
            self._sum = sums[-1].copy()
        # Cancellation in the running update can leave a tiny negative instead of zero.
        np.maximum(sums, 0.0, out=sums)
        sums *= self._inv_n
        return np.sqrt(sums, out=sums)
