"""The FEL paper's PD law FB = P·e + D·ė (eq. 3.24)."""
from __future__ import annotations

import math

import pytest

from rehab_robot.core.errors import ConfigurationError
from rehab_robot.core.pd_control import PDGains, pd_torque


def test_pd_torque_is_proportional_plus_derivative_per_joint():
    gains = PDGains(kp=(10.0, 4.0), kd=(2.0, 0.5))
    assert pd_torque(gains, (0.1, -0.2), (1.0, 2.0)) == pytest.approx((10 * 0.1 + 2 * 1.0, 4 * -0.2 + 0.5 * 2.0))


def test_zero_error_gives_zero_torque():
    assert pd_torque(PDGains(kp=(10.0, 4.0), kd=(2.0, 0.5)), (0.0, 0.0), (0.0, 0.0)) == (0.0, 0.0)


@pytest.mark.parametrize('kp, kd', [((-1.0, 1.0), (1.0, 1.0)), ((math.nan, 1.0), (1.0, 1.0)),
                                    ((1.0, 1.0), (1.0, math.inf)), ((1.0,), (1.0, 1.0))])
def test_bad_gains_are_rejected(kp, kd):
    with pytest.raises(ConfigurationError):
        PDGains(kp=kp, kd=kd)
