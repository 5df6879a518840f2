"""The FEL paper's PD feedback law (eq. 3.24), FB = P·e + D·ė, per joint of the 2-DOF arm.

Deliberately tiny: the exoskeleton's general PID (integral, anti-windup) lives elsewhere; FEL needs
only this, and it runs once per simulated millisecond, so it works on plain floats.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ConfigurationError


@dataclass(frozen=True, kw_only=True)
class PDGains:
    """Per-joint (shoulder, elbow) gains: kp [N·m/rad], kd [N·m·s/rad]."""
    kp: tuple[float, float]
    kd: tuple[float, float]

    def __post_init__(self) -> None:
        for name in ('kp', 'kd'):
            values = getattr(self, name)
            if len(values) != 2:
                raise ConfigurationError(name, values, 'needs 2 gains (shoulder, elbow)')
            for v in values:
                if not (0 <= v < math.inf):
                    raise ConfigurationError(name, values, 'gains must be finite and ≥ 0')


def pd_torque(gains: PDGains, error: tuple[float, float], error_rate: tuple[float, float]
              ) -> tuple[float, float]:
    """Feedback torque FB = P·e + D·ė [N·m] (eq. 3.24) from the position error e = q_d − q [rad] and
    its rate ė = q̇_d − q̇ [rad/s]. Not checked per call (hot loop): gains are checked in PDGains."""
    kp, kd = gains.kp, gains.kd
    return (kp[0] * error[0] + kd[0] * error_rate[0], kp[1] * error[1] + kd[1] * error_rate[1])
