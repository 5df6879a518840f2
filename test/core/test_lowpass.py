"""Streaming Butterworth low-pass: matches scipy's design, unity DC gain, step response, delay."""
import math

import numpy as np
import pytest
from scipy import signal

from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.lowpass import LowPass, butterworth2

FS, FC = 500.0, 20.0


def test_coefficients_match_scipy_butter():
    c = butterworth2(FC, FS)
    b, a = signal.butter(2, FC, fs=FS)
    np.testing.assert_allclose([c.b0, c.b1, c.b2], b, rtol=1e-12)
    np.testing.assert_allclose([1.0, c.a1, c.a2], a, rtol=1e-12)


def test_streaming_equals_block_filtering_across_calls():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(400, 3))
    f = LowPass(FC, FS, channels=3)
    first, second = f.run(x[:150]), np.array([f.step(s) for s in x[150:]])
    b, a = signal.butter(2, FC, fs=FS)
    np.testing.assert_allclose(np.vstack([first, second]), signal.lfilter(b, a, x, axis=0), atol=1e-12)


def test_step_response_settles_to_one_with_butterworth_overshoot_and_delay():
    f = LowPass(FC, FS)
    y = f.run(np.ones((250, 1)))[:, 0]
    assert y[-1] == pytest.approx(1.0, abs=1e-9)
    assert 0.03 < y.max() - 1.0 < 0.05          # 2nd-order Butterworth: 4.3 % overshoot
    t_half = np.argmax(y >= 0.5) / FS
    assert 0.005 < t_half < 0.020                # about 1/(2π fc)·1.6 ≈ 13 ms


def test_low_frequency_delay_is_the_butterworth_group_delay():
    f = LowPass(FC, FS)
    t = np.arange(2000) / FS
    freq = 1.0
    y = f.run(np.sin(2 * np.pi * freq * t)[:, None])[:, 0]
    # phase lag of the settled output (last second) by projection on sin / cos
    tail = slice(1500, None)
    s, c = np.sin(2 * np.pi * freq * t[tail]), np.cos(2 * np.pi * freq * t[tail])
    lag = -math.atan2(y[tail] @ c, y[tail] @ s) / (2 * np.pi * freq)
    assert lag == pytest.approx(math.sqrt(2) / (2 * math.pi * FC), rel=0.05)


def test_attenuates_well_above_the_cutoff():
    w, h = signal.freqz(*_ba(), worN=[FC, 100.0], fs=FS)
    assert abs(h[0]) == pytest.approx(1 / math.sqrt(2), rel=1e-9)   # −3 dB exactly at the cut-off
    f = LowPass(FC, FS)
    t = np.arange(1000) / FS
    y = f.run(np.sin(2 * np.pi * 100.0 * t)[:, None])[500:, 0]
    assert np.abs(y).max() < 0.05


def _ba():
    c = butterworth2(FC, FS)
    return [c.b0, c.b1, c.b2], [1.0, c.a1, c.a2]


def test_reset_starts_at_rest_at_a_value():
    f = LowPass(FC, FS, channels=2)
    f.reset([3.0, -1.0])
    np.testing.assert_allclose(f.run(np.tile([3.0, -1.0], (20, 1))), np.tile([3.0, -1.0], (20, 1)),
                               atol=1e-12)


@pytest.mark.parametrize('cutoff, rate', [(0.0, 500.0), (250.0, 500.0), (float('nan'), 500.0), (20.0, -1.0)])
def test_bad_design_raises(cutoff, rate):
    with pytest.raises(ConfigurationError):
        LowPass(cutoff, rate)


def test_bad_samples_raise_and_leave_the_state_alone():
    f = LowPass(FC, FS, channels=2)
    f.step([1.0, 1.0])
    f.step([1.0, 1.0])
    with pytest.raises(InvalidInput):
        f.step([np.nan, 1.0])
    with pytest.raises(InvalidInput):
        f.step([1.0, 1.0, 1.0])
    g = LowPass(FC, FS, channels=2)
    g.step([1.0, 1.0])
    g.step([1.0, 1.0])
    np.testing.assert_array_equal(f.step([1.0, 1.0]), g.step([1.0, 1.0]))
