"""Streaming sEMG band-pass (20-450 Hz, paper §IV.C.1) with an optional mains notch.

Online processing cannot be zero-phase, so this is a causal IIR: a Butterworth band-pass as
second-order sections, optionally followed by IIR notches at the mains frequency (and its
harmonics), all run as one SOS cascade with its state ``zi`` kept per channel between blocks. The
cascade runs as one matrix product per block for all channels (``sos_block_filter``: same output as
``scipy.signal.sosfilt`` with kept ``zi``, without its per-call overhead).

The state starts at the steady state for the first sample held constant, so an electrode's DC offset
(often hundreds of µV) does not ring through the band-pass as a start-up step — which would
otherwise look like a muscle burst at the start of every session.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from .errors import ConfigurationError, InvalidInput
from .sos_block_filter import SosBlockFilter


@dataclass(frozen=True, kw_only=True)
class EmgFilterConfig:
    """Band-pass and notch settings.

    ``sample_rate`` [Hz]; ``band`` (low, high) [Hz], the paper's 20-450 Hz; ``order`` the Butterworth
    prototype order N (scipy's ``N``: the band-pass has 2N poles, N second-order sections);
    ``notch_hz`` the mains frequency [Hz] or None for no notch; ``notch_harmonics`` how many of
    f, 2f, 3f, … to notch (those at or above Nyquist are an error); ``notch_q`` the notch quality
    factor (bandwidth ≈ f/Q: 30 gives ≈ 1.7 Hz at 50 Hz).
    """
    sample_rate: float = 2000.0
    band: tuple[float, float] = (20.0, 450.0)
    order: int = 4
    notch_hz: float | None = None
    notch_harmonics: int = 1
    notch_q: float = 30.0

    def __post_init__(self) -> None:
        fs = self.sample_rate
        if not 0.0 < fs < 1e6:
            raise ConfigurationError('sample_rate', fs, 'must be within (0, 1e6) Hz')
        if len(self.band) != 2:
            raise ConfigurationError('band', self.band, 'must be two frequencies (low, high) [Hz]')
        lo, hi = self.band
        if not 0.0 < lo < hi < fs / 2:
            raise ConfigurationError('band', self.band,
                                     f'must satisfy 0 < low < high < Nyquist ({fs / 2} Hz)')
        if not isinstance(self.order, int) or not 1 <= self.order <= 10:
            raise ConfigurationError('order', self.order, 'must be an integer within [1, 10]')
        if self.notch_hz is not None:
            if not isinstance(self.notch_harmonics, int) or not 1 <= self.notch_harmonics <= 10:
                raise ConfigurationError('notch_harmonics', self.notch_harmonics,
                                         'must be an integer within [1, 10]')
            top = self.notch_hz * self.notch_harmonics
            if not (0.0 < self.notch_hz and top < fs / 2):
                raise ConfigurationError('notch_hz', self.notch_hz,
                                         f'it and its {self.notch_harmonics} harmonic(s) (up to {top} Hz) '
                                         f'must lie in (0, Nyquist = {fs / 2} Hz)')
            if not 1.0 <= self.notch_q <= 1000.0:
                raise ConfigurationError('notch_q', self.notch_q, 'must be within [1, 1000]')


def design_sos(config: EmgFilterConfig) -> np.ndarray:
    """The cascade's second-order sections, shape (n_sections, 6): band-pass, then the notches."""
    sections = [signal.butter(config.order, config.band, btype='bandpass', fs=config.sample_rate,
                              output='sos')]
    if config.notch_hz is not None:
        for k in range(1, config.notch_harmonics + 1):
            b, a = signal.iirnotch(k * config.notch_hz, config.notch_q, fs=config.sample_rate)
            sections.append(signal.tf2sos(b, a))
    return np.vstack(sections)


def check_block(block, n_channels: int) -> np.ndarray:
    """``block`` as a float (n_samples, n_channels) array; InvalidInput if its shape or values are bad."""
    x = np.asarray(block, dtype=float)
    if x.ndim != 2 or x.shape[1] != n_channels:
        raise InvalidInput('EMG block shape', x.shape, f'must be (n_samples, {n_channels})')
    if not np.isfinite(x).all():
        row, col = np.argwhere(~np.isfinite(x))[0]
        raise InvalidInput(f'EMG sample [{row}, {col}]', float(x[row, col]), 'must be finite [µV]')
    return x


class EmgBandpass:
    """Causal band-pass (+ notch) of a stream of (n_samples, n_channels) blocks [µV → µV]."""

    def __init__(self, config: EmgFilterConfig, n_channels: int):
        if not isinstance(n_channels, int) or not 1 <= n_channels <= 256:
            raise ConfigurationError('n_channels', n_channels, 'must be an integer within [1, 256]')
        self.config = config
        self.n_channels = n_channels
        self.sos = design_sos(config)
        # Steady-state state per unit constant input, broadcast per channel on the first sample.
        self._zi_unit = signal.sosfilt_zi(self.sos)[:, :, None]
        self._cascade = SosBlockFilter(self.sos, n_channels)
        self._started = False

    def reset(self) -> None:
        """Forget the stream: the next sample starts a new one."""
        self._started = False

    def process(self, block) -> np.ndarray:
        """Filter one block [µV], shape (n, n_channels), n ≥ 0; returns the filtered block [µV].

        Splitting a stream into blocks of any sizes gives the same output as filtering it whole.
        """
        return self.process_checked(check_block(block, self.n_channels))

    def process_checked(self, x: np.ndarray) -> np.ndarray:
        """``process`` for a block already through ``check_block``."""
        if x.shape[0] == 0:
            return x.copy()
        if not self._started:
            self._cascade.set_state(self._zi_unit * x[0][None, None, :])
            self._started = True
        return self._cascade.process(x)


def passband_gain(config: EmgFilterConfig, frequency: float) -> float:
    """|H(f)| of the cascade at ``frequency`` [Hz] (for documentation and tests)."""
    if not 0.0 <= frequency < config.sample_rate / 2 or math.isnan(frequency):
        raise InvalidInput('frequency', frequency, f'must be within [0, {config.sample_rate / 2}) Hz')
    _, h = signal.sosfreqz(design_sos(config), worN=[frequency], fs=config.sample_rate)
    return float(abs(h[0]))
