"""How well IK solutions do what eqs. 1-3 ask, measured by a model's forward kinematics.

For each solved pose: the distance [m] between the FK pivots O4, O6, O7 and where eqs. 2-3 put them,
and the angles [rad] between the robot's upper arm z5, forearm x7, elbow axis z6 and the human's
upper arm u, forearm f, elbow normal −n̂ (eq. 1).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FRAMES = ('shoulder_pivot', 'elbow_pivot', 'wrist_pivot', 'dh5', 'dh6', 'dh7')


@dataclass(frozen=True, kw_only=True)
class IkResiduals:
    """Largest residuals over the poses checked: pivot distances [m] and axis angles [rad]."""
    poses: int
    o4: float
    o6: float
    o7: float
    upper_arm: float
    forearm: float
    elbow_axis: float


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum('ij,ij->i', a, b))


def ik_residuals(model, geometry, S, E, W, q) -> IkResiduals:
    """Residuals of joint solutions ``q`` (N×9) for poses S, E, W (N×3 [m]) on ``model`` (an ExoModel
    of ``geometry``)."""
    S, E, W, q = (np.asarray(a, float) for a in (S, E, W, q))
    fk = {name: np.empty((len(q), 4, 4)) for name in FRAMES}
    for i, qi in enumerate(q):
        for name, T in model.frame_poses(qi, FRAMES).items():
            fk[name][i] = T
    u, f = _unit(E - S), _unit(W - E)
    n = _unit(np.cross(W - E, S - E))                    # eq. 1
    O6 = E + geometry.l_hr * n                           # eq. 2
    O4 = O6 - geometry.d6 * u                            # eq. 3
    O7 = O6 + geometry.a7 * f
    dist = lambda frame, p: float(np.max(np.linalg.norm(fk[frame][:, :3, 3] - p, axis=1), initial=0.0))  # noqa: E731
    return IkResiduals(poses=len(q), o4=dist('shoulder_pivot', O4), o6=dist('elbow_pivot', O6),
                       o7=dist('wrist_pivot', O7),
                       upper_arm=float(np.max(_angle(fk['dh5'][:, :3, 2], u), initial=0.0)),
                       forearm=float(np.max(_angle(fk['dh7'][:, :3, 0], f), initial=0.0)),
                       elbow_axis=float(np.max(_angle(fk['dh6'][:, :3, 2], -n), initial=0.0)))
