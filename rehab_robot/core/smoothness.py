"""Movement smoothness: spectral arc length (SPARC) and log dimensionless jerk (LDLJ).

SPARC follows Balasubramanian et al., "On the analysis of movement smoothness", J NeuroEng Rehabil 12:112
(2015): the arc length of the normalised Fourier magnitude spectrum of the speed profile, over an adaptive
band up to 10 Hz. LDLJ is the velocity-based log dimensionless jerk of Hogan & Sternad (2009) as used there.
Both are negative; closer to zero is smoother.
"""
from __future__ import annotations

import math

import numpy as np

from .errors import InvalidInput


def speed_profile(path, dt: float) -> np.ndarray:
    """Speed [m/s] of a sampled path (N×D positions [m], sample period dt [s]) by central differences."""
    p = np.asarray(path, dtype=float)
    if p.ndim == 1:
        p = p[:, None]
    if not dt > 0.0:
        raise InvalidInput('dt', dt, 'sample period must be > 0 s')
    if len(p) < 3 or not np.all(np.isfinite(p)):
        raise InvalidInput('path', p.shape, 'needs at least 3 finite samples')
    return np.linalg.norm(np.gradient(p, dt, axis=0), axis=1)


def sparc(speed, fs: float, *, padlevel: int = 4, fc: float = 10.0, amp_th: float = 0.05) -> float:
    """Spectral arc length of a speed profile [m/s] sampled at fs [Hz] (dimensionless, ≤ 0)."""
    v = np.asarray(speed, dtype=float)
    if v.ndim != 1 or len(v) < 3 or not np.all(np.isfinite(v)):
        raise InvalidInput('speed', v.shape, 'must be a 1-D finite profile of at least 3 samples')
    if not fs > 0.0:
        raise InvalidInput('fs', fs, 'sample rate must be > 0 Hz')
    nfft = int(2 ** (math.ceil(math.log2(len(v))) + padlevel))
    freq = np.arange(nfft) * fs / nfft
    mag = np.abs(np.fft.fft(v, nfft))
    if not mag.max() > 0.0:
        raise InvalidInput('speed', 'all zero', 'a still movement has no smoothness')
    mag = mag / mag.max()
    sel = freq <= fc
    freq, mag = freq[sel], mag[sel]
    above = np.nonzero(mag >= amp_th)[0]
    freq, mag = freq[above[0]:above[-1] + 1], mag[above[0]:above[-1] + 1]
    dfreq = np.diff(freq) / (freq[-1] - freq[0]) if freq[-1] > freq[0] else np.zeros(0)
    return float(-np.sum(np.hypot(dfreq, np.diff(mag))))


def log_dimensionless_jerk(path, dt: float) -> float:
    """Log dimensionless jerk of a sampled path (N×D [m], dt [s]): −ln(T³/v_peak² ∫|jerk|² dt)."""
    p = np.asarray(path, dtype=float)
    if p.ndim == 1:
        p = p[:, None]
    v = np.gradient(p, dt, axis=0)
    jerk = np.gradient(np.gradient(v, dt, axis=0), dt, axis=0)
    duration = (len(p) - 1) * dt
    vpeak = float(np.max(np.linalg.norm(v, axis=1)))
    if not vpeak > 0.0:
        raise InvalidInput('path', 'still', 'a still movement has no jerk measure')
    integral = float(np.trapezoid(np.sum(jerk ** 2, axis=1), dx=dt))
    return float(-math.log(duration ** 3 / vpeak ** 2 * integral))
