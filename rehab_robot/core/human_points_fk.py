"""Where the patient's elbow and wrist are, from the robot's joint positions (parallel-motion principle).

Tsai et al. eq. 2 puts the robot elbow pivot at O6 = E + l_hr·n̂ and the robot wrist pivot at
O7 = W + l_hr·n̂ (robot forearm parallel to the human's), and the elbow frame's z axis is z6 = −n̂
(core.ik, core.cuffs). So the human points are E = O6 + l_hr·z6 and W = O7 + l_hr·z6, with O6, O7
the origins of the URDF frames ``elbow_pivot`` and ``wrist_pivot`` and z6 the z axis of
``elbow_pivot``. This is where the straps would hold the arm if they were rigid: with compliant
straps it is the robot's idea of the arm, not the arm itself (use the simulator's ground truth when
there is one).
"""
from __future__ import annotations

import numpy as np

from .errors import InvalidInput
from .exo_model import ExoModel

ELBOW_FRAME = 'elbow_pivot'
WRIST_FRAME = 'wrist_pivot'


def human_elbow_wrist(model: ExoModel, q, l_hr: float) -> tuple[np.ndarray, np.ndarray]:
    """(E, W) [m] (each N×3, world) for N robot configurations ``q`` (N×9 [m | rad]) and the
    human-robot parallel distance ``l_hr`` [m]."""
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != model.n:
        raise InvalidInput('q', q.shape, f'must be N×{model.n} joint positions')
    if not 0.0 <= l_hr <= 0.5:
        raise InvalidInput('l_hr', l_hr, 'must be within [0, 0.5] m')
    E = np.empty((len(q), 3))
    W = np.empty((len(q), 3))
    for i, qi in enumerate(q):
        poses = model.frame_poses(qi, (ELBOW_FRAME, WRIST_FRAME))
        z6 = poses[ELBOW_FRAME][:3, 2]
        E[i] = poses[ELBOW_FRAME][:3, 3] + l_hr * z6
        W[i] = poses[WRIST_FRAME][:3, 3] + l_hr * z6
    return E, W
