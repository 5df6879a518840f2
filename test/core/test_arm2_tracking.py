"""One closed-loop trial of the 2-DOF arm: PD + feed-forward on the RK4-integrated plant, noisy sensors."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rehab_robot.core import arm2_dynamics as dyn
from rehab_robot.core.arm2_params import Arm2Params
from rehab_robot.core.arm2_tracking import (SensorNoise, TrackingDiverged, minimum_jerk_motion,
                                            simulate_trial)
from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.pd_control import PDGains

P = Arm2Params()
GAINS = PDGains(kp=(200.0, 60.0), kd=(15.0, 3.0))
MOTION = minimum_jerk_motion((0.0, 0.0), (math.pi / 4, math.pi / 2), 1.0, 1e-3)
QUIET = SensorNoise(angle_std=0.0, velocity_std=0.0)


def _inverse_dynamics_feedforward(motion):
    tau = [tuple(dyn.inverse_dynamics(P, q, v, a)) for q, v, a in
           zip(motion.position, motion.velocity, motion.acceleration)]
    return tau.__getitem__


def test_exact_inverse_dynamics_feedforward_tracks_far_better_than_pd_alone():
    rng = np.random.default_rng(0)
    pd = simulate_trial(P, MOTION, GAINS, noise=QUIET, rng=rng).mean_absolute_error()
    ff = simulate_trial(P, MOTION, GAINS, noise=QUIET, rng=rng,
                        feedforward=_inverse_dynamics_feedforward(MOTION)).mean_absolute_error()
    assert np.all(pd > 1e-3)
    assert np.all(ff < 1e-2 * pd)  # not 0: the torque is held over each 1 ms step (zero-order hold)


def test_error_is_judged_on_true_angles_not_the_noisy_measurement():
    noisy = SensorNoise(angle_std=0.05, velocity_std=0.0)
    trial = simulate_trial(P, MOTION, GAINS, noise=noisy, rng=np.random.default_rng(1),
                           feedforward=_inverse_dynamics_feedforward(MOTION))
    # the measurement's own mean |error| would be ≈ 0.8·0.05 = 0.04 rad; the arm filters the noise
    assert np.all(trial.mean_absolute_error() < 0.01)


def test_same_seed_gives_the_same_trial():
    a = simulate_trial(P, MOTION, GAINS, noise=SensorNoise(), rng=np.random.default_rng(5))
    b = simulate_trial(P, MOTION, GAINS, noise=SensorNoise(), rng=np.random.default_rng(5))
    np.testing.assert_array_equal(a.position, b.position)


def test_record_shapes_follow_the_time_grid():
    trial = simulate_trial(P, MOTION, GAINS, noise=QUIET, rng=np.random.default_rng(0))
    assert trial.position.shape == (1001, 2)
    assert trial.feedback.shape == trial.feedforward.shape == (1000, 2)


def test_feedback_observer_sees_every_applied_feedback_torque():
    seen = []
    trial = simulate_trial(P, MOTION, GAINS, noise=QUIET, rng=np.random.default_rng(0),
                           on_feedback=lambda k, fb: seen.append(fb))
    np.testing.assert_array_equal(np.array(seen), trial.feedback)


def test_runaway_torque_raises_tracking_diverged():
    with pytest.raises(TrackingDiverged, match='diverged'):
        simulate_trial(P, MOTION, GAINS, noise=QUIET, rng=np.random.default_rng(0),
                       feedforward=lambda k: (1e6, -1e6))


def test_minimum_jerk_motion_starts_and_ends_at_rest():
    np.testing.assert_allclose(MOTION.position[[0, -1]], [[0, 0], [math.pi / 4, math.pi / 2]])
    np.testing.assert_allclose(MOTION.velocity[[0, -1]], 0, atol=1e-12)


@pytest.mark.parametrize('duration, dt', [(1.0005, 1e-3), (math.nan, 1e-3), (1.0, 0.0), (1.0, 2.0)])
def test_bad_trial_timing_is_rejected(duration, dt):
    with pytest.raises(InvalidInput):
        minimum_jerk_motion((0.0, 0.0), (1.0, 1.0), duration, dt)


@pytest.mark.parametrize('std', [-1e-3, math.nan])
def test_bad_noise_levels_are_rejected(std):
    with pytest.raises(ConfigurationError):
        SensorNoise(angle_std=std)
