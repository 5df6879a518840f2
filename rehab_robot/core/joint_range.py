"""Where the joints may be: the robot's joint limits and, optionally, the patient's range of motion."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .dh import DEFAULT_LIMITS, JOINT_NAMES, JointLimit
from .errors import ConfigurationError


@dataclass(frozen=True, kw_only=True)
class JointRange:
    """Joint limits [m | rad] of the robot and the patient's range of motion (ROM) in joint space.

    ``patient_rom`` maps joint names to (lower, upper) for the joints a therapist has restricted;
    the others are limited by the robot only. Every ROM must overlap the robot's limits.
    """
    limits: Mapping[str, JointLimit] = field(default_factory=lambda: dict(DEFAULT_LIMITS))
    patient_rom: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = [name for name in JOINT_NAMES if name not in self.limits]
        if missing:
            raise ConfigurationError('limits', missing, 'every joint needs limits')
        for name, rom in self.patient_rom.items():
            if name not in JOINT_NAMES:
                raise ConfigurationError(f'patient_rom.{name}', rom, f'unknown joint (known: {", ".join(JOINT_NAMES)})')
            if len(rom) != 2 or not rom[0] < rom[1]:
                raise ConfigurationError(f'patient_rom.{name}', rom, 'must be (lower, upper) with lower < upper')
            lim = self.limits[name]
            if not (max(lim.lower, rom[0]) < min(lim.upper, rom[1])):
                raise ConfigurationError(f'patient_rom.{name}', rom,
                                         f'does not overlap the joint limits ({lim.lower}, {lim.upper})')

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of the robot's joints."""
        return (np.array([self.limits[n].lower for n in JOINT_NAMES]),
                np.array([self.limits[n].upper for n in JOINT_NAMES]))

    def rom(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of the patient's ROM (±inf for unrestricted joints)."""
        lower = np.array([self.patient_rom.get(n, (-np.inf, np.inf))[0] for n in JOINT_NAMES], dtype=float)
        upper = np.array([self.patient_rom.get(n, (-np.inf, np.inf))[1] for n in JOINT_NAMES], dtype=float)
        return lower, upper

    def allowed(self, margin=0.0) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) where the joints may go: limits ∩ ROM, shrunk by ``margin`` [m | rad] per side.

        The margin is capped at a quarter of each interval so the result is never empty.
        """
        jl, ju = self.joint_limits()
        rl, ru = self.rom()
        lower, upper = np.maximum(jl, rl), np.minimum(ju, ru)
        m = np.minimum(np.broadcast_to(np.asarray(margin, dtype=float), lower.shape), (upper - lower) / 4.0)
        return lower + m, upper - m
