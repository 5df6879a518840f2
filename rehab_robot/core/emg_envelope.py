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

Numerics: the stream is cut into aligned stretches of N samples (counted from the stream's first
sample). The window of any sample is the tail of the previous stretch plus the head of the current
one, so its sum of squares is a stored suffix sum of the previous stretch plus a running prefix sum
of the current one — sums of non-negative terms only, never a running "add new, subtract old". Nothing
cancels and nothing accumulates: the relative error of every value is bounded by ≈ N·eps (< 1e-13 for
N = 200) however long the run and however loud a burst that just left the window. Because the
stretches are aligned to the stream, not to the blocks, the output does not depend on block sizes.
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
        """Forget the stream (the window is empty again: the samples before count as zero)."""
        n, ch = self.n_window, self.n_channels
        self._current = np.zeros((n, ch))      # squares of the current aligned stretch so far
        self._fill = 0                          # how many of them
        self._prefix = np.zeros(ch)             # their sum
        self._suffix = np.zeros((n + 1, ch))    # suffix[k] = sum of the previous stretch's squares k…n-1

    def process(self, block) -> np.ndarray:
        """RMS envelope [µV] after each sample of ``block`` [µV], shape (n, n_channels), n ≥ 0."""
        return self.process_checked(check_block(block, self.n_channels))

    def process_checked(self, x: np.ndarray) -> np.ndarray:
        """``process`` for a block already through ``check_block``."""
        if x.shape[0] <= self.n_window - self._fill:
            return self._chunk(x)
        out = np.empty_like(x)
        start = 0
        while start < x.shape[0]:
            stop = min(x.shape[0], start + self.n_window - self._fill)
            out[start:stop] = self._chunk(x[start:stop])
            start = stop
        return out

    def _chunk(self, x: np.ndarray) -> np.ndarray:
        """Samples that stay inside the current aligned stretch of N.

        The window of the sample at position p of the stretch is the previous stretch's samples
        p+1…N-1 plus the current stretch's 0…p: a suffix sum plus a prefix sum, both of squares, so no
        subtraction ever cancels (a loud burst leaving the window costs no precision).
        """
        n = x.shape[0]
        if n == 0:
            return np.empty_like(x)
        sq = x * x
        lo, hi = self._fill, self._fill + n
        self._current[lo:hi] = sq
        sums = np.cumsum(sq, axis=0)
        sums += self._prefix
        self._prefix = sums[-1].copy()
        sums += self._suffix[lo + 1:hi + 1]
        self._fill = hi
        if hi == self.n_window:
            self._suffix[:-1] = np.cumsum(self._current[::-1], axis=0)[::-1]
            self._fill = 0
            self._prefix[:] = 0.0
        sums *= self._inv_n
        return np.sqrt(sums, out=sums)
