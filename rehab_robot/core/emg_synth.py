"""Synthetic surface EMG: band-limited noise whose RMS follows a profile, plus optional mains hum.

The model of DESIGN §4: sEMG is (to first order) zero-mean Gaussian noise shaped by the muscle's
spectrum, with an amplitude set by activation, over a resting noise floor. Two independent Gaussian
sources with the same spectrum add to one with the summed variance, so an activation ``a`` in [0, 1]
of a muscle of maximal RMS ``max_rms`` over a floor ``rest_rms`` gives an RMS of
sqrt(rest_rms² + (a·max_rms)²) (``activation_to_rms``).

``EmgSynthesizer`` is streaming and seeded: white noise through a causal Butterworth band-pass whose
state is kept between blocks, scaled to unit variance by the filter's noise gain, times the RMS
profile; the hum phase runs on with the sample count. Generating a stream in blocks draws the same
random numbers as generating it whole.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal

from .errors import ConfigurationError, InvalidInput


def activation_to_rms(activation, rest_rms: float, max_rms: float) -> np.ndarray:
    """RMS [µV] of a muscle at ``activation`` [0..1] over a rest floor ``rest_rms`` [µV]."""
    a = np.asarray(activation, dtype=float)
    if not (np.all(a >= 0.0) and np.all(a <= 1.0)):
        raise InvalidInput('activation', a.min() if a.size else a, 'must be within [0, 1]')
    return np.sqrt(rest_rms ** 2 + (a * max_rms) ** 2)


class EmgSynthesizer:
    """Streaming generator of raw sEMG [µV], shape (n_samples, n_channels) per call."""

    def __init__(self, *, n_channels: int, sample_rate: float = 2000.0, band: tuple[float, float] = (20.0, 450.0),
                 hum_amplitude: float = 0.0, mains_hz: float = 50.0, dc_offset: float = 0.0, seed: int = 0):
        if not 0.0 < band[0] < band[1] < sample_rate / 2:
            raise ConfigurationError('band', band, f'must satisfy 0 < low < high < {sample_rate / 2} Hz')
        if not 0.0 <= hum_amplitude <= 1e5:
            raise ConfigurationError('hum_amplitude', hum_amplitude, 'must be within [0, 1e5] µV')
        self.n_channels = n_channels
        self.sample_rate = sample_rate
        self.hum_amplitude = hum_amplitude
        self.mains_hz = mains_hz
        self.dc_offset = dc_offset
        self._rng = np.random.default_rng(seed)
        self._sos = signal.butter(4, band, btype='bandpass', fs=sample_rate, output='sos')
        impulse = signal.sosfilt(self._sos, np.r_[1.0, np.zeros(int(20 * sample_rate / band[0]))])
        self._noise_gain = math.sqrt(float(np.sum(impulse ** 2)))
        self._zi = np.zeros((self._sos.shape[0], 2, n_channels))
        self._hum_phase = self._rng.uniform(0.0, 2 * math.pi, n_channels)
        self._n = 0
        # Run the band-pass past its start-up so the first samples already have the stationary spread.
        self._warm_up(int(sample_rate))

    def _warm_up(self, n: int) -> None:
        _, self._zi = signal.sosfilt(self._sos, self._rng.standard_normal((n, self.n_channels)),
                                     axis=0, zi=self._zi)

    def generate(self, rms) -> np.ndarray:
        """Raw EMG [µV] following an RMS profile [µV] of shape (n, n_channels), n ≥ 0."""
        rms = np.asarray(rms, dtype=float)
        if rms.ndim != 2 or rms.shape[1] != self.n_channels:
            raise InvalidInput('RMS profile shape', rms.shape, f'must be (n_samples, {self.n_channels})')
        if not (np.all(rms >= 0.0) and np.all(np.isfinite(rms))):
            raise InvalidInput('RMS profile', rms, 'must be finite and ≥ 0 µV')
        n = rms.shape[0]
        noise, self._zi = signal.sosfilt(self._sos, self._rng.standard_normal((n, self.n_channels)),
                                         axis=0, zi=self._zi)
        x = rms * noise / self._noise_gain + self.dc_offset
        if self.hum_amplitude > 0.0:
            t = (self._n + np.arange(n))[:, None] / self.sample_rate
            x += self.hum_amplitude * np.sin(2 * math.pi * self.mains_hz * t + self._hum_phase)
        self._n += n
        return x
