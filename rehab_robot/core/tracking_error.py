"""How far a sampled path is from a moving target, per trial, and how that error develops over trials.

The target (e.g. /task/target, the wrist's desired position) is linearly interpolated at the path's
sample times; samples outside the target's time span are not judged. Per trial the error is the RMS
and the mean of the distance; the progression across trials is the FEL paper's measure (Shahar et
al. §3: reduction of the error from the first to the last trial, in percent of the first).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput


@dataclass(frozen=True, kw_only=True)
class TrialError:
    """Distance of the path from the target during one trial [m]: RMS, mean, max, samples judged."""
    trial: int
    rms: float
    mean: float
    max: float
    samples: int


@dataclass(frozen=True, kw_only=True)
class Progression:
    """First and last trial's RMS error [m], reduction first → last [% of the first, positive =
    better], and the least-squares slope of the RMS error against the trial number [m per trial]."""
    first: float
    last: float
    reduction_percent: float
    slope: float


def _series(what: str, t, p) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    p = np.asarray(p, dtype=float)
    if t.ndim != 1 or p.ndim != 2 or p.shape != (len(t), 3) or len(t) == 0:
        raise InvalidInput(what, (t.shape, p.shape), 'must be N times [s] and N×3 positions [m], N ≥ 1')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p))):
        raise InvalidInput(what, 'non-finite values', 'times and positions must be finite')
    if len(t) > 1 and not np.all(np.diff(t) > 0.0):
        raise InvalidInput(what, 'not increasing', 'sample times must be strictly increasing [s]')
    return t, p


def distance_to_target(t, path, t_target, target) -> tuple[np.ndarray, np.ndarray]:
    """(mask, distance [m]): which path samples lie within the target's time span, and their distance
    from the target interpolated at their times."""
    t, path = _series('path', t, path)
    tt, target = _series('target', t_target, target)
    inside = (t >= tt[0]) & (t <= tt[-1])
    at = np.column_stack([np.interp(t[inside], tt, target[:, k]) for k in range(3)])
    return inside, np.linalg.norm(path[inside] - at, axis=1)


def per_trial_error(distance, trial) -> list[TrialError]:
    """The error of every trial number present in ``trial`` (one label per distance sample), in order."""
    d = np.asarray(distance, dtype=float)
    trial = np.asarray(trial)
    if d.ndim != 1 or trial.shape != d.shape:
        raise InvalidInput('trial', (d.shape, trial.shape), 'needs one trial label per distance')
    if not np.all(np.isfinite(d)):
        raise InvalidInput('distance', 'non-finite values', 'distances must be finite [m]')
    out = []
    for k in np.unique(trial):
        dk = d[trial == k]
        out.append(TrialError(trial=int(k), rms=float(math.sqrt(np.mean(dk ** 2))), mean=float(dk.mean()),
                              max=float(dk.max()), samples=int(len(dk))))
    return out


def progression(trial_rms) -> Progression:
    """How the per-trial RMS error [m] develops (needs at least two trials and a non-zero first error)."""
    e = np.asarray(trial_rms, dtype=float)
    if e.ndim != 1 or len(e) < 2 or not np.all(np.isfinite(e)):
        raise InvalidInput('trial_rms', e.tolist(), 'a progression needs at least two finite trial errors')
    if not e[0] > 0.0:
        raise InvalidInput('trial_rms[0]', float(e[0]), 'the first trial error must be > 0 to express a reduction')
    slope = float(np.polyfit(np.arange(1, len(e) + 1), e, 1)[0])
    return Progression(first=float(e[0]), last=float(e[-1]), reduction_percent=float(100.0 * (1.0 - e[-1] / e[0])),
                       slope=slope)
