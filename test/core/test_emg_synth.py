"""Synthetic sEMG: band-limited noise following an RMS profile, seeded, over a rest floor."""
import math

import numpy as np
import pytest
from scipy import signal

from rehab_robot.core.emg_synth import EmgSynthesizer, activation_to_rms
from rehab_robot.core.errors import InvalidInput

FS = 2000.0


def test_rms_follows_the_profile():
    profile = np.repeat([[5.0, 50.0], [200.0, 5.0]], 20000, axis=0)
    x = EmgSynthesizer(n_channels=2, seed=1).generate(profile)
    assert x[:20000].std(axis=0) == pytest.approx([5.0, 50.0], rel=0.05)
    assert x[20000:].std(axis=0) == pytest.approx([200.0, 5.0], rel=0.05)


def test_power_lies_in_the_emg_band():
    x = EmgSynthesizer(n_channels=1, seed=2).generate(np.full((40000, 1), 10.0))[:, 0]
    f, p = signal.welch(x, fs=FS, nperseg=1024)
    assert p[(f >= 20) & (f <= 450)].sum() / p.sum() > 0.9      # Butterworth skirts hold the rest
    assert p[f < 10].sum() / p.sum() < 0.01
    assert p[f > 600].sum() / p.sum() < 0.01


def test_hum_adds_a_mains_sinusoid_of_the_given_amplitude():
    quiet = EmgSynthesizer(n_channels=1, seed=3).generate(np.zeros((4000, 1)))
    hum = EmgSynthesizer(n_channels=1, seed=3, hum_amplitude=30.0, mains_hz=60.0).generate(np.zeros((4000, 1)))
    assert np.abs(quiet).max() == 0.0
    assert hum.std() == pytest.approx(30.0 / math.sqrt(2), rel=1e-3)
    f, p = signal.periodogram(hum[:, 0], fs=FS)
    assert f[np.argmax(p)] == pytest.approx(60.0, abs=0.5)


def test_same_seed_same_signal_and_blocks_equal_whole():
    profile = np.full((3000, 3), 8.0)
    whole = EmgSynthesizer(n_channels=3, seed=7, hum_amplitude=5.0).generate(profile)
    gen = EmgSynthesizer(n_channels=3, seed=7, hum_amplitude=5.0)
    parts = np.concatenate([gen.generate(profile[a:a + 170]) for a in range(0, 3000, 170)])
    assert np.allclose(parts, whole, rtol=0, atol=1e-9)
    other = EmgSynthesizer(n_channels=3, seed=8, hum_amplitude=5.0).generate(profile)
    assert not np.allclose(other, whole)


def test_activation_maps_to_rms_over_the_rest_floor():
    assert activation_to_rms([0.0, 1.0, 0.5], 5.0, 100.0) == pytest.approx(
        [5.0, math.hypot(5.0, 100.0), math.hypot(5.0, 50.0)])
    with pytest.raises(InvalidInput):
        activation_to_rms([1.5], 5.0, 100.0)


def test_bad_profile_is_refused():
    gen = EmgSynthesizer(n_channels=2)
    with pytest.raises(InvalidInput):
        gen.generate(np.ones((10, 3)))
    with pytest.raises(InvalidInput):
        gen.generate(np.full((10, 2), -1.0))
