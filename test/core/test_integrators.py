"""Fixed-step integrators: accuracy order on problems with known solutions, bad step sizes."""
from __future__ import annotations

import math

import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.integrators import euler_step, integrate, rk4_step


def _oscillator(_t, x):
    return (x[1], -x[0])


def _final_error(step, h: float) -> float:
    """Error at t = 1 s of the harmonic oscillator x'' = −x from (1, 0); exact x = cos t."""
    n = round(1.0 / h)
    x = integrate(_oscillator, (1.0, 0.0), 0.0, h, n, step)[-1]
    return math.hypot(x[0] - math.cos(1.0), x[1] + math.sin(1.0))


def test_rk4_is_fourth_order():
    ratio = _final_error(rk4_step, 0.02) / _final_error(rk4_step, 0.01)
    assert 14 < ratio < 18  # 2⁴ = 16


def test_euler_is_first_order():
    ratio = _final_error(euler_step, 0.002) / _final_error(euler_step, 0.001)
    assert 1.8 < ratio < 2.2


def test_rk4_handles_time_dependent_derivative():
    # x' = cos t from 0: exact x = sin t
    x = integrate(lambda t, x: (math.cos(t),), (0.0,), 0.0, 0.01, 300, rk4_step)
    assert x[-1][0] == pytest.approx(math.sin(3.0), abs=1e-9)


def test_integrate_returns_every_state_including_the_start():
    xs = integrate(_oscillator, (1.0, 0.0), 0.0, 0.1, 5)
    assert len(xs) == 6 and xs[0] == (1.0, 0.0)


@pytest.mark.parametrize('h', [0.0, -0.1, math.nan, math.inf])
def test_bad_step_size_is_rejected(h):
    with pytest.raises(InvalidInput, match='step'):
        integrate(_oscillator, (1.0, 0.0), 0.0, h, 10)


def test_negative_step_count_is_rejected():
    with pytest.raises(InvalidInput, match='steps'):
        integrate(_oscillator, (1.0, 0.0), 0.0, 0.1, -1)
