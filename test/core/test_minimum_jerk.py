"""Tests of rehab_robot.core.minimum_jerk: eq. 3.21, its derivatives, and bad inputs."""
import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.minimum_jerk import minimum_jerk, scaling, scaling_integral


def test_endpoints_are_reached_at_rest():
    start, end = np.array([0.1, -0.4]), np.array([1.2, 0.3])
    out = minimum_jerk(start, end, 2.0, np.array([0.0, 2.0]))
    np.testing.assert_allclose(out.position[0], start, atol=1e-15)
    np.testing.assert_allclose(out.position[1], end, atol=1e-15)
    np.testing.assert_allclose(out.velocity, 0.0, atol=1e-15)
    np.testing.assert_allclose(out.acceleration, 0.0, atol=1e-15)


def test_position_follows_the_quintic_of_eq_3_21():
    t = np.linspace(0.0, 1.5, 31)
    out = minimum_jerk(0.2, 1.0, 1.5, t)
    s = t / 1.5
    np.testing.assert_allclose(out.position, 0.2 + 0.8 * (10 * s**3 - 15 * s**4 + 6 * s**5), atol=1e-14)


def test_velocity_and_acceleration_are_the_derivatives_of_position():
    t = np.linspace(0.01, 0.99, 50)
    h = 1e-6
    p = lambda tt: minimum_jerk(-0.5, 0.7, 1.0, tt)  # noqa: E731
    out = p(t)
    np.testing.assert_allclose(out.velocity, (p(t + h).position - p(t - h).position) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(out.acceleration, (p(t + h).velocity - p(t - h).velocity) / (2 * h), atol=1e-6)


def test_peak_velocity_is_at_mid_time_and_equals_15_over_8_of_mean():
    t = np.linspace(0.0, 1.0, 1001)
    out = minimum_jerk(0.0, 1.0, 1.0, t)
    assert np.argmax(out.velocity) == 500
    assert out.velocity[500] == pytest.approx(1.875)


def test_shapes_broadcast_time_first():
    out = minimum_jerk(np.zeros((2, 3)), np.ones((2, 3)), 1.0, np.linspace(0, 1, 5))
    assert out.position.shape == (5, 2, 3)
    assert out.velocity.shape == (5, 2, 3)


def test_scaling_integral_matches_numerical_quadrature():
    s = np.linspace(0.0, 1.0, 20001)
    sigma = scaling(s)[0]
    numeric = np.concatenate([[0.0], np.cumsum((sigma[1:] + sigma[:-1]) / 2 * np.diff(s))])
    np.testing.assert_allclose(scaling_integral(s), numeric, atol=1e-9)
    assert scaling_integral(1.0) == pytest.approx(0.5)


@pytest.mark.parametrize('kwargs', [
    dict(start=0.0, end=1.0, duration=0.0, t=0.0),
    dict(start=0.0, end=1.0, duration=float('nan'), t=0.0),
    dict(start=float('nan'), end=1.0, duration=1.0, t=0.0),
    dict(start=0.0, end=1.0, duration=1.0, t=[0.5, float('inf')]),
    dict(start=0.0, end=1.0, duration=1.0, t=1.01),
    dict(start=[0.0, 1.0], end=[1.0], duration=1.0, t=0.5),
])
def test_bad_inputs_raise_invalid_input(kwargs):
    with pytest.raises(InvalidInput):
        minimum_jerk(**kwargs)
