"""The range of motion a recorded arm moved through: joint angles over time from S, E, W, and their extent.

Angles follow core.human_arm (``angles_of``): plane of elevation, elevation, humeral rotation, elbow
flexion [rad]. The plane and the rotation are unwrapped over time so that a pass through ±π does
not read as a 360° span; near the hanging-arm gimbal lock (elevation → 0) plane and rotation are
not separable, so their spans there say little (elevation and flexion always do).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput
from .human_arm import ArmPose, angles_of

ANGLE_NAMES = ('plane', 'elevation', 'rotation', 'flexion')
_UNWRAPPED = ('plane', 'rotation')


@dataclass(frozen=True, kw_only=True)
class AngleRange:
    """Smallest and largest value of an angle and their difference [rad]."""
    min: float
    max: float
    span: float


def arm_angle_series(shoulder, elbow, wrist) -> dict[str, np.ndarray]:
    """Joint angles [rad] (``ANGLE_NAMES`` → N values) of N poses (each point N×3 [m], world)."""
    S, E, W = (np.asarray(p, dtype=float) for p in (shoulder, elbow, wrist))
    if not (S.ndim == 2 and S.shape[1] == 3 and S.shape == E.shape == W.shape and len(S)):
        raise InvalidInput('arm points', (S.shape, E.shape, W.shape), 'must be three N×3 arrays [m], N ≥ 1')
    if not (np.all(np.isfinite(S)) and np.all(np.isfinite(E)) and np.all(np.isfinite(W))):
        raise InvalidInput('arm points', 'non-finite values', 'positions must be finite [m]')
    seg = np.minimum(np.linalg.norm(E - S, axis=1), np.linalg.norm(W - E, axis=1))
    if not np.all(seg > 1e-6):
        raise InvalidInput('arm points', float(seg.min()), 'upper arm and forearm must have non-zero length')
    out = {name: np.empty(len(S)) for name in ANGLE_NAMES}
    for i in range(len(S)):
        a = angles_of(ArmPose(shoulder=tuple(S[i]), elbow=tuple(E[i]), wrist=tuple(W[i])))
        for name in ANGLE_NAMES:
            out[name][i] = getattr(a, name)
    for name in _UNWRAPPED:
        out[name] = np.unwrap(out[name])
    return out


def angle_range(values) -> AngleRange:
    """The extent of one angle's samples [rad]."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or not len(v) or not np.all(np.isfinite(v)):
        raise InvalidInput('angles', v.shape, 'must be a non-empty 1-D array of finite angles [rad]')
    return AngleRange(min=float(v.min()), max=float(v.max()), span=float(v.max() - v.min()))
