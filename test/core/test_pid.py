"""Tests of the local joint PID (rehab_robot/core/pid.py)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rehab_robot.core import control_defaults as defaults
from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.pid import JointPid, PidGains, pole_placement_gains

DT = defaults.CONTROL_PERIOD
N = 9
finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
vec = arrays(float, N, elements=finite)


def test_pole_placement_puts_a_triple_pole_at_minus_bandwidth():
    J, w = np.array([0.5]), np.array([12.0])
    kp, ki, kd = pole_placement_gains(J, w)
    roots = np.roots([J[0], kd[0], kp[0], ki[0]])  # J s^3 + Kd s^2 + Kp s + Ki
    assert np.allclose(roots, -w[0], atol=1e-3 * w[0])


def test_setpoint_step_gives_no_derivative_kick():
    gains = PidGains()
    pid = JointPid(gains)
    pid.reset(np.zeros(N))
    out = pid.step(np.full(N, 1e-3), np.zeros(N), DT)
    expected = np.asarray(gains.kp) * 1e-3 + np.asarray(gains.ki) * 1e-3 * DT
    assert np.allclose(out.torque, expected)


def test_derivative_on_measurement_opposes_motion_and_settles_to_kd_times_speed():
    gains = PidGains()
    pid = JointPid(gains)
    y = np.zeros(N)
    pid.reset(y)
    speed = 1e-3
    outs = []
    for k in range(1, 200):
        y = np.full(N, speed * k * DT)
        pid.step(y, y, DT)  # setpoint follows the measurement: only D (and no I) acts
        outs.append(pid._v_filtered.copy())
    tf = gains.filter_time_constant()
    assert np.allclose(outs[-1], speed, rtol=1e-6)
    first = outs[0]
    assert np.all(first < speed) and np.allclose(first, speed * DT / (tf + DT))


def test_measured_velocity_replaces_differencing():
    pid = JointPid()
    pid.reset(np.zeros(N), velocity=np.full(N, 0.1))
    out = pid.step(np.zeros(N), np.zeros(N), DT, velocity=np.full(N, 0.1))
    assert np.allclose(out.torque, -np.asarray(PidGains().kd) * 0.1)


def test_feedforward_is_added_before_saturation():
    pid = JointPid()
    pid.reset(np.zeros(N))
    ff = 0.5 * np.asarray(defaults.EFFORT_LIMITS)
    out = pid.step(np.zeros(N), np.zeros(N), DT, feedforward=ff)
    assert np.allclose(out.torque, ff)
    out = pid.step(np.zeros(N), np.zeros(N), DT, feedforward=3 * ff)
    assert np.allclose(out.torque, defaults.EFFORT_LIMITS) and out.saturated.all()


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(vec, vec, vec), min_size=1, max_size=20),
       st.floats(min_value=1e-5, max_value=0.1))
def test_outputs_are_finite_and_within_effort_limits_for_any_finite_input(sequence, dt):
    pid = JointPid()
    limit = np.asarray(defaults.EFFORT_LIMITS)
    for r, y, ff in sequence:
        out = pid.step(r, y, dt, feedforward=ff)
        assert np.all(np.isfinite(out.torque))
        assert np.all(np.abs(out.torque) <= limit)


@settings(max_examples=60, deadline=None)
@given(st.lists(vec, min_size=1, max_size=50))
def test_integrator_stays_within_its_limit_for_any_error_sequence(errors):
    gains = PidGains(integrator_limit=tuple(0.3 * x for x in defaults.EFFORT_LIMITS))
    pid = JointPid(gains)
    for e in errors:
        pid.step(e, np.zeros(N), DT)
        assert np.all(np.abs(pid.integral) <= gains.integrator_bounds())


def test_anti_windup_freezes_integrator_while_saturated_so_recovery_is_immediate():
    pid = JointPid()
    pid.reset(np.zeros(N))
    big = np.full(N, 10.0)  # saturates every joint from the first step
    for _ in range(2000):
        out = pid.step(big, np.zeros(N), DT)
    assert out.saturated.all()
    assert np.allclose(pid.integral, 0.0)
    out = pid.step(np.zeros(N), np.zeros(N), DT)  # error gone: output leaves saturation at once
    assert not out.saturated.any()


def test_integrator_unwinds_while_saturated_when_the_error_pulls_back():
    limit = np.asarray(defaults.EFFORT_LIMITS)
    pid = JointPid()
    pid.reset(np.zeros(N), output=0.9 * limit)
    before = pid.integral.copy()
    out = pid.step(np.full(N, -1e-4), np.zeros(N), DT, feedforward=0.5 * limit)
    assert out.saturated.all()  # still saturated positive, but the error is negative
    assert np.all(pid.integral < before)


@settings(max_examples=60, deadline=None)
@given(arrays(float, N, elements=st.floats(-0.9, 0.9)), arrays(float, N, elements=st.floats(-0.01, 0.01)),
       arrays(float, N, elements=st.floats(-0.1, 0.1)))
def test_bumpless_reset_reproduces_the_applied_output(fraction, error, velocity):
    limit = np.asarray(defaults.EFFORT_LIMITS)
    u0 = fraction * limit * 0.5
    y = np.full(N, 0.3)
    pid = JointPid()
    pid.reset(y, setpoint=y + error, output=u0, velocity=velocity)
    out = pid.step(y + error, y, DT, velocity=velocity)
    ki_step = np.abs(np.asarray(PidGains().ki) * error * DT)
    assert np.all(np.abs(out.torque - u0) <= ki_step + 1e-9)


@pytest.mark.parametrize('dt', [0.0, -0.002, float('nan'), float('inf')])
def test_bad_dt_is_refused_without_changing_state(dt):
    pid = JointPid()
    pid.step(np.ones(N), np.zeros(N), DT)
    integral = pid.integral.copy()
    with pytest.raises(InvalidInput, match='dt'):
        pid.step(np.ones(N), np.zeros(N), dt)
    assert np.array_equal(pid.integral, integral)


@pytest.mark.parametrize('setpoint', [np.zeros(8), np.zeros(10), np.array([np.nan] + [0.0] * 8)])
def test_wrong_size_or_nan_setpoint_is_refused(setpoint):
    with pytest.raises(InvalidInput, match='setpoint'):
        JointPid().step(setpoint, np.zeros(N), DT)


def test_gains_must_be_non_negative_per_joint():
    with pytest.raises(ConfigurationError, match='kp'):
        PidGains(kp=(-1.0,) + PidGains().kp[1:])
    with pytest.raises(ConfigurationError, match='ki'):
        PidGains(ki=(1.0,) * 8)


def _simulate(pid, inertia, reference, disturbance, steps):
    """9 decoupled joints as double integrators J q'' = u + d (semi-implicit Euler at DT)."""
    q = np.zeros(N)
    v = np.zeros(N)
    pid.reset(q)
    errors = []
    for k in range(steps):
        r = reference(k * DT)
        u = pid.step(r, q, DT, velocity=v).torque
        v = v + DT * (u + disturbance) / inertia
        q = q + DT * v
        errors.append(r - q)
    return np.array(errors)


def test_closed_loop_step_response_converges_despite_a_constant_load():
    inertia = np.asarray(defaults.JOINT_INERTIA)
    load = -0.2 * np.asarray(defaults.EFFORT_LIMITS)  # like uncompensated gravity
    step = np.array([0.02] + [0.1] * 8)
    errors = _simulate(JointPid(), inertia, lambda t: step, load, steps=2000)  # 4 s
    assert np.all(np.abs(errors[-1]) < 1e-3 * np.abs(step))
    assert np.all(np.abs(errors[-50:]).max(axis=0) < 0.01 * np.abs(step))


def test_closed_loop_tracking_error_of_a_slow_sine_is_small_even_with_twice_the_inertia():
    inertia = 2.0 * np.asarray(defaults.JOINT_INERTIA)
    amp = np.array([0.02] + [0.2] * 8)
    errors = _simulate(JointPid(), inertia, lambda t: amp * np.sin(2 * np.pi * 0.2 * t), 0.0, steps=5000)
    assert np.all(np.abs(errors[2500:]).max(axis=0) < 0.1 * amp)


def test_faster_scales_the_pole_placement_with_the_bandwidth():
    from rehab_robot.core.pid import faster
    base = PidGains()
    f = faster(base, 2.0)
    np.testing.assert_allclose(f.kp, np.asarray(base.kp) * 4)
    np.testing.assert_allclose(f.ki, np.asarray(base.ki) * 8)
    np.testing.assert_allclose(f.kd, np.asarray(base.kd) * 2)
    with pytest.raises(ConfigurationError):
        faster(base, float('nan'))


def test_set_gains_keeps_the_integrator_so_the_output_does_not_jump_at_zero_error():
    from rehab_robot.core.pid import faster
    pid = JointPid()
    y = np.zeros(9)
    for _ in range(50):
        pid.step(np.full(9, 0.01), y, 0.002)
    held = pid.step(y, y, 0.002).torque        # zero error: the output is the integrator alone
    pid.set_gains(faster(PidGains(), 2.0))
    np.testing.assert_allclose(pid.step(y, y, 0.002).torque, held, rtol=1e-9, atol=1e-9)



def test_coupling_maps_the_feedback_and_not_the_feedforward():
    c = np.eye(N) + 0.1 * np.ones((N, N))
    plain, coupled = (JointPid(PidGains(output_limit=(1e9,) * N)) for _ in range(2))
    for pid in (plain, coupled):
        pid.reset(np.zeros(N))
    r, ff = np.full(N, 1e-3), np.arange(N, dtype=float)
    u = plain.step(r, np.zeros(N), DT).torque
    got = coupled.step(r, np.zeros(N), DT, feedforward=ff, coupling=c).torque
    np.testing.assert_allclose(got, c @ u + ff)


def test_bumpless_reset_with_coupling_returns_the_given_torque():
    c = np.eye(N) + 0.05 * np.ones((N, N))
    pid = JointPid(PidGains())
    q, u, ff = np.full(N, 0.2), np.linspace(-3.0, 3.0, N), np.full(N, 0.5)
    pid.reset(q, setpoint=q, output=u, feedforward=ff, coupling=c)
    out = pid.step(q, q, DT, feedforward=ff, coupling=c)
    np.testing.assert_allclose(out.torque, u, atol=1e-6)


@pytest.mark.parametrize('bad', [np.eye(3), np.full((N, N), np.nan)])
def test_a_malformed_coupling_is_refused_without_changing_the_state(bad):
    pid = JointPid(PidGains())
    pid.reset(np.zeros(N))
    before = pid.integral.copy()
    with pytest.raises(InvalidInput, match='coupling'):
        pid.step(np.full(N, 0.1), np.zeros(N), DT, coupling=bad)
    np.testing.assert_array_equal(pid.integral, before)
