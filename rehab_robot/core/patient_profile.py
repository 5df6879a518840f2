"""The patient profile: who is strapped in, and where (a typed record; files are read in config.py)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import ConfigurationError

UPPER_ARM_RANGE = (0.20, 0.40)  # [m] plausible adult upper arm (shoulder to elbow centre)
FOREARM_RANGE = (0.15, 0.373)   # [m] FEL paper Table 3.1 (elbow to wrist centre)


@dataclass(frozen=True, kw_only=True)
class PatientProfile:
    """Arm lengths [m], masses [kg], where the shoulder sits in `world` [m], impairment, thresholds.

    ``strength`` in [0, 1] is how much of the target motion the patient produces voluntarily
    (0 = relaxed / plegic, 1 = healthy); ``spasticity`` [0, 1] and ``tremor_amplitude`` [rad] shape
    the simulated patient. ``emg_thresholds`` [µV], when known, skips rest calibration.
    """
    name: str = 'default'
    side: str = 'right'
    upper_arm_length: float = 0.30
    forearm_length: float = 0.26
    upper_arm_mass: float = 1.90
    forearm_mass: float = 1.30        # forearm and hand
    shoulder_position: tuple[float, float, float] = (-0.30, 0.30, 1.10)
    strength: float = 0.8
    spasticity: float = 0.0
    tremor_amplitude: float = 0.0
    emg_thresholds: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.side != 'right':
            raise ConfigurationError('side', self.side, "only 'right' arms are modelled by this exoskeleton")
        lo, hi = UPPER_ARM_RANGE
        if not lo <= self.upper_arm_length <= hi:
            raise ConfigurationError('upper_arm_length', self.upper_arm_length, f'must be within [{lo}, {hi}] m')
        lo, hi = FOREARM_RANGE
        if not lo <= self.forearm_length <= hi:
            raise ConfigurationError('forearm_length', self.forearm_length, f'must be within [{lo}, {hi}] m')
        for name in ('upper_arm_mass', 'forearm_mass'):
            if not 0.2 <= getattr(self, name) <= 10.0:
                raise ConfigurationError(name, getattr(self, name), 'must be within [0.2, 10] kg')
        if len(self.shoulder_position) != 3 or not all(math.isfinite(v) for v in self.shoulder_position):
            raise ConfigurationError('shoulder_position', self.shoulder_position, 'must be three finite numbers [m]')
        for name in ('strength', 'spasticity'):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ConfigurationError(name, getattr(self, name), 'must be within [0, 1]')
        if not 0.0 <= self.tremor_amplitude <= 0.2:
            raise ConfigurationError('tremor_amplitude', self.tremor_amplitude, 'must be within [0, 0.2] rad')
        for ch, thr in self.emg_thresholds.items():
            if not 0.0 < thr < 1e4:
                raise ConfigurationError(f'emg_thresholds.{ch}', thr, 'must be within (0, 10000) µV')
