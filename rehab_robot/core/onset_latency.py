"""Onset latency: how long after an EMG trigger turns on the wrist starts to move.

Definition (this project's; there is no standard for a continuous task): for a trigger rising edge
at tₑ, the onset is the first upward crossing of the speed threshold v_th after tₑ, located by
linear interpolation between speed samples; the latency is t_onset − tₑ. An edge where the wrist
already moves at v ≥ v_th is counted as *already moving* (no latency: the trigger did not start
that movement); an edge with no crossing within ``max_latency`` [s] counts as *no onset*.
The default v_th = 20 mm/s is well above sensor noise of a held wrist and well below the circle
task's cruise speed (~94 mm/s for a 24 cm circle in 8 s).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput

DEFAULT_THRESHOLD = 0.02    # [m/s]
DEFAULT_MAX_LATENCY = 2.0   # [s]


@dataclass(frozen=True, kw_only=True)
class OnsetLatencies:
    """Per edge that started a movement, its latency [s]; how many edges found the wrist already
    moving, and how many saw no movement within the window."""
    latencies: tuple[float, ...]
    already_moving: int
    no_onset: int

    @property
    def edges(self) -> int:
        return len(self.latencies) + self.already_moving + self.no_onset


def onset_latencies(edge_times, t, speed, *, threshold: float = DEFAULT_THRESHOLD,
                    max_latency: float = DEFAULT_MAX_LATENCY) -> OnsetLatencies:
    """Onset latencies [s] of ``edge_times`` [s] against a speed profile ``speed`` [m/s] at times ``t`` [s].

    Edges outside the speed record are not judged (neither counted nor measured).
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(speed, dtype=float)
    edges = np.asarray(edge_times, dtype=float)
    if t.ndim != 1 or v.shape != t.shape or len(t) < 2:
        raise InvalidInput('speed', (t.shape, v.shape), 'times and speeds must be 1-D of the same length ≥ 2')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v)) and np.all(np.isfinite(edges))):
        raise InvalidInput('speed', 'non-finite values', 'times, speeds and edge times must be finite')
    if not np.all(np.diff(t) > 0.0):
        raise InvalidInput('t', 'not increasing', 'sample times must be strictly increasing [s]')
    if not threshold > 0.0:
        raise InvalidInput('threshold', threshold, 'must be > 0 m/s')
    if not max_latency > 0.0:
        raise InvalidInput('max_latency', max_latency, 'must be > 0 s')
    latencies: list[float] = []
    moving = none = 0
    # upward crossings of the threshold between samples k and k+1, at their interpolated times
    k = np.nonzero((v[:-1] < threshold) & (v[1:] >= threshold))[0]
    crossings = t[k] + (threshold - v[k]) / (v[k + 1] - v[k]) * (t[k + 1] - t[k])
    for te in edges:
        if not t[0] <= te <= t[-1]:
            continue
        if np.interp(te, t, v) >= threshold:
            moving += 1
            continue
        later = crossings[crossings >= te]
        if len(later) and later[0] - te <= max_latency:
            latencies.append(float(later[0] - te))
        else:
            none += 1
    return OnsetLatencies(latencies=tuple(latencies), already_moving=moving, no_onset=none)
