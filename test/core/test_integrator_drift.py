"""Energy conservation of the free 2-DOF arm: RK4 against the paper's explicit Euler (10 s at 1 kHz)."""
from __future__ import annotations

import math

import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.integrator_drift import relative_energy_drift
from rehab_robot.core.integrators import euler_step, rk4_step


@pytest.fixture(scope='module')
def drifts():
    return {s.__name__: relative_energy_drift(s, duration=10.0, dt=1e-3) for s in (rk4_step, euler_step)}


def test_rk4_conserves_energy_of_the_free_arm(drifts):
    assert drifts['rk4_step'] < 1e-7


def test_rk4_drifts_far_less_than_explicit_euler(drifts):
    assert drifts['euler_step'] > 1e-2
    assert drifts['euler_step'] > 1e5 * drifts['rk4_step']


def test_rk4_drift_shrinks_with_the_step():
    coarse = relative_energy_drift(rk4_step, duration=2.0, dt=4e-3)
    fine = relative_energy_drift(rk4_step, duration=2.0, dt=2e-3)
    assert fine < coarse / 8


def test_resting_arm_has_no_energy_to_measure_drift_against():
    with pytest.raises(InvalidInput, match='positive energy'):
        relative_energy_drift(rk4_step, x0=(0.0, 0.0, 0.0, 0.0), duration=0.1)


@pytest.mark.parametrize('dt', [0.0, -1e-3, math.nan, 20.0])
def test_bad_step_is_rejected(dt):
    with pytest.raises(InvalidInput):
        relative_energy_drift(rk4_step, dt=dt, duration=10.0)
