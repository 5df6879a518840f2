"""Per-joint arrays: checked conversion of inputs to float vectors of one value per joint."""
from __future__ import annotations

import math

import numpy as np

from .dh import JOINT_NAMES
from .errors import InvalidInput

N_JOINTS = len(JOINT_NAMES)


def joint_vector(what: str, values, n: int = N_JOINTS) -> np.ndarray:
    """``values`` as a new float array of shape (n,); InvalidInput if the size is wrong or a value is not finite."""
    try:
        array = np.array(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(what, values, f'must be {n} numbers ({exc})') from exc
    if array.shape != (n,):
        raise InvalidInput(what, values, f'must hold {n} values (one per joint), got shape {array.shape}')
    if not np.isfinite(array).all():
        bad = [JOINT_NAMES[i] if n == N_JOINTS else str(i) for i in np.flatnonzero(~np.isfinite(array))]
        raise InvalidInput(what, values, f'must be finite (no NaN or infinity); bad at {", ".join(bad)}')
    return array


def check_dt(dt: float) -> float:
    """The time step [s] as a float; InvalidInput unless it is finite and > 0 (NaN fails)."""
    try:
        value = float(dt)
    except (TypeError, ValueError) as exc:
        raise InvalidInput('dt', dt, 'must be a number of seconds') from exc
    if not (math.isfinite(value) and value > 0.0):
        raise InvalidInput('dt', dt, 'time step must be finite and > 0 s')
    return value
