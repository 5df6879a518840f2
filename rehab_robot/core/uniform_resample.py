"""Resampling a recorded series onto a uniform time grid (what spectral and jerk measures assume).

Recorded stamps jitter (real-time runs) and messages can be lost; SPARC and the dimensionless jerk
take a fixed sample period. Values are linearly interpolated at t₀, t₀ + 1/fs, … ≤ t_end; a gap in the
record longer than ``max_gap`` [s] is refused rather than bridged by a straight line that would
read as a perfectly smooth movement.
"""
from __future__ import annotations

import numpy as np

from .errors import InvalidInput


def resample_uniform(t, values, fs: float, *, max_gap: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """(times [s], values) of ``values`` (N or N×D) at times ``t`` [s] resampled at ``fs`` [Hz]."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(values, dtype=float)
    squeeze = x.ndim == 1
    x = x[:, None] if squeeze else x
    if t.ndim != 1 or x.ndim != 2 or len(x) != len(t) or len(t) < 2:
        raise InvalidInput('series', (t.shape, x.shape), 'needs N ≥ 2 times and N values (or N×D)')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise InvalidInput('series', 'non-finite values', 'times and values must be finite')
    if not np.all(np.diff(t) > 0.0):
        raise InvalidInput('t', 'not increasing', 'sample times must be strictly increasing [s]')
    if not 0.0 < fs <= 1e5:
        raise InvalidInput('fs', fs, 'must be within (0, 100000] Hz')
    gap = float(np.max(np.diff(t)))
    if not gap <= max_gap:
        raise InvalidInput('t', gap, f'the record has a gap of {gap:.3f} s (> {max_gap} s)')
    n = int(np.floor((t[-1] - t[0]) * fs + 1e-9)) + 1
    tu = t[0] + np.arange(n) / fs
    xu = np.column_stack([np.interp(tu, t, x[:, k]) for k in range(x.shape[1])])
    return tu, (xu[:, 0] if squeeze else xu)
