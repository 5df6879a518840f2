"""Streaming 2nd-order Butterworth low-pass filter (one biquad, any number of channels).

Designed by the bilinear transform with the cut-off pre-warped, so the −3 dB point is exactly at
``cutoff``; unity gain at DC. Run sample by sample (``step``) with state between calls. The
group delay at low frequencies is about √2 / (2π·f_c) (11 ms at 20 Hz).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError, InvalidInput


@dataclass(frozen=True, kw_only=True)
class BiquadCoefficients:
    """y[n] = b0 x[n] + b1 x[n−1] + b2 x[n−2] − a1 y[n−1] − a2 y[n−2]."""
    b0: float
    b1: float
    b2: float
    a1: float
    a2: float


def butterworth2(cutoff: float, sample_rate: float) -> BiquadCoefficients:
    """Coefficients of the 2nd-order Butterworth low-pass at ``cutoff`` [Hz] for ``sample_rate`` [Hz]."""
    if not 0.0 < sample_rate < 1e7:
        raise ConfigurationError('sample_rate', sample_rate, 'must be within (0, 1e7) Hz')
    if not 0.0 < cutoff < sample_rate / 2:
        raise ConfigurationError('cutoff', cutoff, f'must be within (0, {sample_rate / 2}) Hz (Nyquist)')
    k = math.tan(math.pi * cutoff / sample_rate)
    norm = 1.0 / (1.0 + math.sqrt(2.0) * k + k * k)
    b0 = k * k * norm
    return BiquadCoefficients(b0=b0, b1=2.0 * b0, b2=b0, a1=2.0 * (k * k - 1.0) * norm,
                              a2=(1.0 - math.sqrt(2.0) * k + k * k) * norm)


class LowPass:
    """A 2nd-order Butterworth low-pass over ``channels`` parallel signals (direct form II transposed)."""

    def __init__(self, cutoff: float, sample_rate: float, channels: int = 1):
        if not (isinstance(channels, int) and channels >= 1):
            raise ConfigurationError('channels', channels, 'must be a positive integer')
        self.cutoff = cutoff
        self.sample_rate = sample_rate
        self.channels = channels
        self.coefficients = butterworth2(cutoff, sample_rate)
        self._s1 = np.zeros(channels)
        self._s2 = np.zeros(channels)

    def reset(self, value=0.0) -> None:
        """Put the filter at rest with every output (and input) equal to ``value``."""
        c = self.coefficients
        x = np.broadcast_to(np.asarray(value, dtype=float), (self.channels,)).copy()
        self._s2 = (c.b2 - c.a2) * x
        self._s1 = (c.b1 - c.a1) * x + self._s2

    def step(self, x) -> np.ndarray:
        """Filter one sample per channel; returns the filtered sample (shape ``(channels,)``)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.channels,):
            raise InvalidInput('filter input shape', x.shape, f'must be ({self.channels},)')
        if not np.all(np.isfinite(x)):
            raise InvalidInput('filter input', x.tolist(), 'must be finite (no NaN or infinity)')
        c = self.coefficients
        y = c.b0 * x + self._s1
        self._s1 = c.b1 * x - c.a1 * y + self._s2
        self._s2 = c.b2 * x - c.a2 * y
        return y

    def run(self, block) -> np.ndarray:
        """Filter a block of samples, shape ``(n, channels)``, continuing from the current state."""
        block = np.asarray(block, dtype=float)
        if block.ndim != 2 or block.shape[1] != self.channels:
            raise InvalidInput('filter block shape', block.shape, f'must be (n, {self.channels})')
        return np.array([self.step(x) for x in block]).reshape(block.shape)
