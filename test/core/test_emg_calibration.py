"""Rest calibration of the per-channel thresholds."""
import numpy as np
import pytest

from rehab_robot.core.emg_calibration import CalibrationConfig, CalibrationError, rest_thresholds
from rehab_robot.core.errors import ConfigurationError

FS = 2000.0
CHANNELS = ('a', 'b')


def settled_rest(seconds=2.0, levels=(5.0, 12.0), spread=0.08, seed=0):
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    return np.asarray(levels) * (1.0 + spread * rng.standard_normal((n, 2)))


def test_threshold_is_mean_plus_k_std_of_the_rest_envelope():
    env = settled_rest()
    cfg = CalibrationConfig(k=5.0, min_ratio=1.0)
    assert np.allclose(rest_thresholds(env, FS, CHANNELS, cfg), env.mean(0) + 5.0 * env.std(0))


def test_threshold_never_below_min_ratio_times_the_rest_level():
    env = settled_rest(spread=0.001)               # so smooth that mean + k·std ≈ mean
    got = rest_thresholds(env, FS, CHANNELS, CalibrationConfig(k=5.0, min_ratio=1.25))
    assert np.allclose(got, 1.25 * env.mean(0))


def test_too_short_rest_is_refused_with_the_durations():
    with pytest.raises(CalibrationError, match='too short') as err:
        rest_thresholds(settled_rest(seconds=0.5), FS, CHANNELS, CalibrationConfig(min_rest_seconds=1.0))
    assert err.value.values['usable_seconds'] == pytest.approx(0.5)


def test_flat_channel_is_refused_by_name():
    env = settled_rest()
    env[:, 1] = 0.01
    with pytest.raises(CalibrationError, match='flat') as err:
        rest_thresholds(env, FS, CHANNELS)
    assert err.value.channel == 'b'


def test_contraction_during_rest_is_refused_by_name():
    env = settled_rest()
    env[3000:, 0] *= 4.0                            # the last quarter was a contraction
    with pytest.raises(CalibrationError, match='not at rest') as err:
        rest_thresholds(env, FS, CHANNELS)
    assert err.value.channel == 'a'


def test_wrong_shape_and_non_finite_are_refused():
    with pytest.raises(CalibrationError, match='shape'):
        rest_thresholds(np.ones((4000, 3)), FS, CHANNELS)
    env = settled_rest()
    env[10, 0] = np.nan
    with pytest.raises(CalibrationError, match='finite'):
        rest_thresholds(env, FS, CHANNELS)


@pytest.mark.parametrize('kwargs', [{'k': -1.0}, {'k': float('nan')}, {'min_ratio': 0.5},
                                    {'n_segments': 1}, {'max_segment_ratio': 1.0}])
def test_bad_calibration_configuration_is_refused(kwargs):
    with pytest.raises(ConfigurationError):
        CalibrationConfig(**kwargs)
