"""How far each movement is above its trigger: the margin min over its channels of E_ch / T_ch.

Eq. 22 triggers a movement when every channel of its set is above its threshold T_ch, i.e. when
this margin exceeds 1; the trigger's hysteresis turns it off below ``off_fraction``. The margin is
what a display or a graded assistance law needs beyond the on/off state.
"""
from __future__ import annotations

import numpy as np


def movement_margins(envelope, thresholds, mask: np.ndarray) -> np.ndarray:
    """Margin [1] per movement, shape (n_movements,), from one envelope sample [µV] (n_channels,),
    the thresholds T_ch [µV] (n_channels,) or None (not calibrated: all margins 0), and the
    (n_channels, n_movements) 0/1 membership ``mask`` (EmgMuscleMap.mask()) (eq. 22)."""
    mask = np.asarray(mask) > 0.0
    if thresholds is None:
        return np.zeros(mask.shape[1])
    ratio = np.asarray(envelope, dtype=float) / np.asarray(thresholds, dtype=float)
    return np.where(mask, ratio[:, None], np.inf).min(axis=0)
