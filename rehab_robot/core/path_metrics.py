"""How well a wrist path follows the target circle: path error, per-lap error, circularity.

All positions in metres (``world`` frame), errors returned in metres (callers print mm).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput


@dataclass(frozen=True, kw_only=True)
class Circle:
    """A circle in 3-D: centre [m], unit normal of its plane, radius [m]."""
    centre: tuple[float, float, float]
    normal: tuple[float, float, float] = (0.0, 1.0, 0.0)
    radius: float = 0.12

    def __post_init__(self) -> None:
        n = np.asarray(self.normal, dtype=float)
        if not (np.all(np.isfinite(self.centre)) and np.all(np.isfinite(n)) and 0.0 < self.radius < 10.0):
            raise InvalidInput('circle', self, 'centre and normal must be finite and radius in (0, 10) m')
        if not abs(np.linalg.norm(n) - 1.0) < 1e-9:
            raise InvalidInput('circle.normal', self.normal, 'must be a unit vector')


@dataclass(frozen=True, kw_only=True)
class PathError:
    """Distances of a path from its target circle [m]."""
    rms: float
    max: float
    per_lap_rms: tuple[float, ...]
    laps: int


def _points(path) -> np.ndarray:
    p = np.asarray(path, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0:
        raise InvalidInput('path', p.shape, 'must be an (N, 3) array of positions with N ≥ 1')
    if not np.all(np.isfinite(p)):
        raise InvalidInput('path', 'non-finite values', 'positions must be finite')
    return p


def _plane_basis(circle: Circle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = np.asarray(circle.normal, dtype=float)
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(helper, n)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    return e1, e2, n


def distance_to_circle(path, circle: Circle) -> np.ndarray:
    """Euclidean distance [m] of each point of ``path`` (N×3) from the circle."""
    d = _points(path) - np.asarray(circle.centre, dtype=float)
    n = np.asarray(circle.normal, dtype=float)
    h = d @ n
    rho = np.linalg.norm(d - np.outer(h, n), axis=1)
    return np.hypot(h, rho - circle.radius)


def phase_along_circle(path, circle: Circle) -> np.ndarray:
    """Unwrapped angle [rad] of each point about the circle's centre, in its plane (from 0 at the start)."""
    d = _points(path) - np.asarray(circle.centre, dtype=float)
    e1, e2, _ = _plane_basis(circle)
    angle = np.unwrap(np.arctan2(d @ e2, d @ e1))
    return angle - angle[0]


#: How short of a full turn [rad] a tracked wrist's lap may end and still count as done: the wrist
#: approaches the end of its last lap from behind and never quite reaches it (the target stops there).
TRACKED_LAP_TOLERANCE = math.radians(5.0)


def lap_index(path, circle: Circle, *, tolerance: float = 0.0) -> np.ndarray:
    """Which lap (0, 1, …) each point belongs to: a lap is a full turn of 2π in either direction,
    less ``tolerance`` [rad]. A tracked wrist approaches the end of its last lap from behind and
    never quite reaches it (the target stops there), so counting completed laps needs a tolerance."""
    if not 0.0 <= tolerance < math.pi:
        raise InvalidInput('lap tolerance [rad]', tolerance, 'must be within [0, π)')
    return np.floor((np.abs(phase_along_circle(path, circle)) + tolerance) / (2 * math.pi)).astype(int)


def path_error(path, circle: Circle, *, lap_tolerance: float = 0.0) -> PathError:
    """RMS and maximum distance [m] of the path from the circle, and the RMS of each completed lap
    (a lap is complete within ``lap_tolerance`` [rad] of a full turn, :func:`lap_index`)."""
    dist = distance_to_circle(path, circle)
    laps = lap_index(path, circle, tolerance=lap_tolerance)
    n_laps = int(laps[-1])
    per_lap = tuple(float(math.sqrt(np.mean(dist[laps == k] ** 2))) for k in range(n_laps) if np.any(laps == k))
    return PathError(rms=float(math.sqrt(np.mean(dist ** 2))), max=float(dist.max()),
                     per_lap_rms=per_lap, laps=n_laps)


def circularity(path, circle: Circle) -> float:
    """Isoperimetric quotient 4πA/P² of the path projected on the circle's plane: 1 for a circle, < 1 otherwise.

    The path is closed by joining its last point to its first, so pass one lap (or whole laps).
    """
    d = _points(path) - np.asarray(circle.centre, dtype=float)
    if len(d) < 3:
        raise InvalidInput('path', len(d), 'circularity needs at least 3 points')
    e1, e2, _ = _plane_basis(circle)
    x, y = d @ e1, d @ e2
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    perimeter = float(np.sum(np.hypot(np.diff(x, append=x[0]), np.diff(y, append=y[0]))))
    if not perimeter > 0.0:
        raise InvalidInput('path', perimeter, 'the path does not move: circularity is undefined')
    return float(4 * math.pi * area / perimeter ** 2)
