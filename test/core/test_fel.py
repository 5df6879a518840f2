"""Trial-based FEL (the paper's experiment) with sensor noise on: ≥ 95 % error drop in 30 trials."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rehab_robot.core import arm2_dynamics as dyn
from rehab_robot.core.arm2_params import Arm2Params
from rehab_robot.core.arm2_tracking import minimum_jerk_motion
from rehab_robot.core.errors import ConfigurationError
from rehab_robot.core.fel import FelConfig, low_pass, run_fel

P = Arm2Params()


@pytest.fixture(scope='module')
def fel_run():
    return run_fel(P, FelConfig())


@pytest.fixture(scope='module')
def pd_run():
    return run_fel(P, FelConfig(), learn=False)


def test_fel_cuts_the_error_by_95_percent_on_both_joints_in_30_trials(fel_run):
    assert fel_run.mean_abs_error.shape == (30, 2)
    assert np.all(fel_run.reduction() >= 0.95)


def test_fel_error_never_exceeds_the_first_trial_and_stays_down(fel_run):
    errors = fel_run.mean_abs_error
    assert np.all(errors[1:] < errors[0])
    assert np.all(errors[10:].max(axis=0) < 0.05 * errors[0])  # no late blow-up


def test_pd_alone_does_not_learn(pd_run):
    errors = pd_run.mean_abs_error
    np.testing.assert_allclose(errors, np.broadcast_to(errors[0], errors.shape), rtol=0.05)


def test_first_fel_trial_is_pd_alone(fel_run, pd_run):
    np.testing.assert_array_equal(fel_run.mean_abs_error[0], pd_run.mean_abs_error[0])


def test_learned_feedforward_approaches_the_inverse_dynamics_torque(fel_run):
    m = minimum_jerk_motion(FelConfig().start, FelConfig().goal, FelConfig().duration, FelConfig().dt)
    tau = np.array([dyn.inverse_dynamics(P, q, v, a)
                    for q, v, a in zip(m.position[:-1], m.velocity[:-1], m.acceleration[:-1])])
    assert np.median(np.abs(fel_run.feedforward - tau)) < 0.02 * np.abs(tau).max()


def test_low_pass_before_learning_keeps_sensor_noise_out_of_the_feedforward(fel_run):
    unfiltered = run_fel(P, FelConfig(fb_cutoff=None))
    floor_filtered = fel_run.mean_abs_error[-10:].mean(axis=0)
    floor_unfiltered = unfiltered.mean_abs_error[-10:].mean(axis=0)
    assert np.all(floor_unfiltered > 2 * floor_filtered)


def test_low_pass_passes_slow_torque_and_removes_fast_noise():
    dt = 1e-3
    t = np.arange(2000) * dt
    slow = np.sin(2 * np.pi * 0.5 * t)[:, None]
    noise = np.random.default_rng(0).standard_normal((2000, 1))
    out = low_pass(slow + noise, 5.0, dt)
    assert np.std(out - slow) < 0.15 * np.std(noise)


@pytest.mark.parametrize('field, value', [('trials', 0), ('alpha', math.nan), ('alpha', 2.5),
                                          ('fb_cutoff', 600.0), ('fb_cutoff', -1.0), ('duration', math.nan)])
def test_bad_experiment_settings_are_rejected(field, value):
    with pytest.raises(ConfigurationError, match=field):
        FelConfig(**{field: value})
