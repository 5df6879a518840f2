"""Minimum-jerk point-to-point trajectories (FEL paper eq. 3.21, as corrected in DESIGN §5).

θ(t) = θi + (θf − θi)·σ(s), σ(s) = 10s³ − 15s⁴ + 6s⁵, s = t/T. σ rises from 0 to 1 with zero first
and second derivative at both ends, so a trial starts and ends at rest with no step in acceleration.
The same σ is the smooth ramp the circle task uses for its start and stop.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput


@dataclass(frozen=True, kw_only=True)
class MinimumJerkSamples:
    """Position [rad or m], velocity [/s] and acceleration [/s²], each of shape ``t.shape + start.shape``."""
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def scaling(s):
    """The minimum-jerk time scaling σ(s) and its derivatives dσ/ds, d²σ/ds² (eq. 3.21), s in [0, 1].

    Works on floats and numpy arrays alike (no checks: callers validate s).
    """
    s2 = s * s
    s3 = s2 * s
    sigma = s3 * (10.0 - 15.0 * s + 6.0 * s2)
    dsigma = 30.0 * s2 * (1.0 - 2.0 * s + s2)
    ddsigma = 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2)
    return sigma, dsigma, ddsigma


def scaling_integral(s):
    """∫₀ˢ σ(x) dx = 2.5s⁴ − 3s⁵ + s⁶ (equals 1/2 at s = 1): the phase gained while ramping up."""
    s2 = s * s
    return s2 * s2 * (2.5 - 3.0 * s + s2)


def minimum_jerk(start, end, duration: float, t) -> MinimumJerkSamples:
    """Minimum-jerk motion from ``start`` to ``end`` in ``duration`` [s], sampled at times ``t`` [s].

    ``start`` and ``end`` are scalars or arrays of the same shape (e.g. joint angles [rad]); ``t`` is a
    scalar or an array of times within [0, duration]. Eq. 3.21: θ = θi + (θf − θi)(10s³ − 15s⁴ + 6s⁵).
    Raises InvalidInput for non-finite values, a duration that is not > 0, mismatched shapes, or a time
    outside [0, duration] (the trajectory is not defined there; hold the end value yourself if needed).
    """
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    t = np.asarray(t, dtype=float)
    if start.shape != end.shape:
        raise InvalidInput('end', end.shape, f'must have the shape of start {start.shape}')
    for what, arr in (('start', start), ('end', end), ('t', t)):
        if not np.all(np.isfinite(arr)):
            raise InvalidInput(what, arr.tolist(), 'must be finite (no NaN or infinity)')
    if not (math.isfinite(duration) and duration > 0.0):
        raise InvalidInput('duration', duration, 'must be a finite time > 0 s')
    if t.size and not (t.min() >= 0.0 and t.max() <= duration):
        raise InvalidInput('t', (float(t.min()), float(t.max())), f'must lie within [0, {duration}] s')
    s = t / duration
    sigma, dsigma, ddsigma = scaling(s)
    delta = end - start
    extra = (1,) * delta.ndim
    sigma = sigma.reshape(t.shape + extra)
    dsigma = dsigma.reshape(t.shape + extra)
    ddsigma = ddsigma.reshape(t.shape + extra)
    return MinimumJerkSamples(
        position=start + delta * sigma,
        velocity=delta * dsigma / duration,
        acceleration=delta * ddsigma / duration ** 2,
    )
