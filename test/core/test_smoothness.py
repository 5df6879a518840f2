"""Smoothness metrics rank movements correctly (core/smoothness.py)."""
import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.smoothness import log_dimensionless_jerk, sparc, speed_profile

FS = 100.0


def _reach(tremor=0.0):
    t = np.arange(0, 1.5 + 1 / FS, 1 / FS)
    s = t / t[-1]
    x = 0.3 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    y = tremor * np.sin(2 * np.pi * 6.0 * t) * np.sin(np.pi * s)
    return np.column_stack([x, y, np.zeros_like(x)])


def test_minimum_jerk_reach_is_smoother_than_the_same_reach_with_tremor_by_sparc():
    smooth = sparc(speed_profile(_reach(), 1 / FS), FS)
    shaky = sparc(speed_profile(_reach(0.01), 1 / FS), FS)
    assert shaky < smooth <= 0.0


def test_minimum_jerk_reach_is_smoother_than_the_same_reach_with_tremor_by_jerk():
    assert log_dimensionless_jerk(_reach(0.01), 1 / FS) < log_dimensionless_jerk(_reach(), 1 / FS)


def test_sparc_of_a_bell_shaped_speed_is_near_its_known_value():
    # A single minimum-jerk speed profile has SPARC ≈ -1.4 to -1.6 (Balasubramanian 2015, Fig. 3).
    value = sparc(speed_profile(_reach(), 1 / FS), FS)
    assert -1.8 < value < -1.3


def test_still_or_broken_input_is_refused():
    with pytest.raises(InvalidInput):
        sparc(np.zeros(50), FS)
    with pytest.raises(InvalidInput):
        speed_profile(np.zeros((10, 3)), 0.0)
