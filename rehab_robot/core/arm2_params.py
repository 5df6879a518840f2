"""Parameters of the 2-DOF arm of the FEL paper (Shahar et al.): upper arm and forearm as uniform rods.

Lengths and masses are inside the paper's Table 3.1 ranges (upper arm 0.250-0.290 m, 1.794-1.950 kg;
forearm 0.150-0.373 m, 0.930-1.354 kg). Both joints turn about the same horizontal axis (the
sagittal plane); angles are measured from the downward vertical (paper eqs. 3.1-3.4).
"""
from __future__ import annotations

from dataclasses import dataclass

from .errors import ConfigurationError

GRAVITY = 9.81  # [m/s²]


@dataclass(frozen=True, kw_only=True)
class Arm2Params:
    """Segment lengths [m], masses [kg], centre-of-mass distances from the proximal joint [m] and
    inertias about the centre of mass [kg·m²] (uniform rod: m·l²/12)."""
    l1: float = 0.27
    l2: float = 0.30
    m1: float = 1.85
    m2: float = 1.20
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        for name, lo, hi in (('l1', 0.250, 0.290), ('l2', 0.150, 0.373),
                             ('m1', 1.794, 1.950), ('m2', 0.930, 1.354)):
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise ConfigurationError(name, value, f'outside the FEL paper Table 3.1 range [{lo}, {hi}]')

    @property
    def c1(self) -> float:
        return self.l1 / 2

    @property
    def c2(self) -> float:
        return self.l2 / 2

    @property
    def i1(self) -> float:
        return self.m1 * self.l1 ** 2 / 12

    @property
    def i2(self) -> float:
        return self.m2 * self.l2 ** 2 / 12
