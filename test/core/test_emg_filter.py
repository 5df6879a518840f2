"""Streaming band-pass 20-450 Hz (+ mains notch) of raw sEMG."""
import math

import numpy as np
import pytest
from scipy import signal

from rehab_robot.core.emg_filter import EmgBandpass, EmgFilterConfig, design_sos, passband_gain
from rehab_robot.core.errors import ConfigurationError, InvalidInput

FS = 2000.0


def tone(freq, seconds=1.0, amplitude=100.0):
    t = np.arange(int(seconds * FS)) / FS
    return amplitude * np.sin(2 * math.pi * freq * t)[:, None]


def steady_gain(config, freq):
    """Measured RMS gain of the streaming filter on a tone, after the transient."""
    x = tone(freq, seconds=2.0)
    f = EmgBandpass(config, 1)
    y = np.concatenate([f.process(x[i:i + 20]) for i in range(0, len(x), 20)])
    return y[len(y) // 2:].std() / x[len(x) // 2:].std()


@pytest.mark.parametrize('freq', [60.0, 100.0, 250.0, 350.0])
def test_passes_the_emg_band(freq):
    assert 0.9 < steady_gain(EmgFilterConfig(), freq) < 1.02


@pytest.mark.parametrize('freq', [2.0, 5.0, 800.0, 950.0])
def test_rejects_motion_artefact_and_high_frequencies(freq):
    assert steady_gain(EmgFilterConfig(), freq) < 0.1


def test_measured_gain_agrees_with_design():
    cfg = EmgFilterConfig(notch_hz=50.0)
    for freq in (10.0, 35.0, 120.0, 470.0):
        assert steady_gain(cfg, freq) == pytest.approx(passband_gain(cfg, freq), rel=0.03, abs=0.003)


def test_notch_removes_mains_and_its_harmonics_only_when_asked():
    one = EmgFilterConfig(notch_hz=50.0)
    three = EmgFilterConfig(notch_hz=50.0, notch_harmonics=3)
    assert steady_gain(EmgFilterConfig(), 50.0) > 0.9
    assert steady_gain(one, 50.0) < 0.03          # > 30 dB down
    assert steady_gain(one, 150.0) > 0.9
    assert steady_gain(three, 150.0) < 0.03
    assert steady_gain(three, 100.0) < 0.03
    assert steady_gain(three, 125.0) > 0.8        # between the notches the band stays open


def test_60_hz_notch_for_60_hz_mains():
    cfg = EmgFilterConfig(notch_hz=60.0)
    assert steady_gain(cfg, 60.0) < 0.03
    assert steady_gain(cfg, 50.0) > 0.7


def test_dc_offset_gives_no_start_up_transient():
    f = EmgBandpass(EmgFilterConfig(notch_hz=50.0), 2)
    y = f.process(np.full((400, 2), [800.0, -300.0]))
    assert np.abs(y).max() < 1e-6


def test_matches_scipy_sosfilt_from_the_same_initial_state():
    cfg = EmgFilterConfig(notch_hz=60.0, notch_harmonics=2)
    x = np.random.default_rng(0).standard_normal((3000, 4)) * 30 + 200
    f = EmgBandpass(cfg, 4)
    got = np.concatenate([f.process(x[i:i + 37]) for i in range(0, len(x), 37)])
    sos = design_sos(cfg)
    expected, _ = signal.sosfilt(sos, x, axis=0, zi=signal.sosfilt_zi(sos)[:, :, None] * x[0])
    assert np.abs(got - expected).max() <= 1e-12 * np.abs(x).max()


def test_empty_block_gives_empty_output():
    f = EmgBandpass(EmgFilterConfig(), 3)
    assert f.process(np.empty((0, 3))).shape == (0, 3)


def test_rejected_block_leaves_the_stream_untouched():
    x = np.random.default_rng(1).standard_normal((200, 2))
    clean = EmgBandpass(EmgFilterConfig(), 2)
    expected = np.concatenate([clean.process(x[:100]), clean.process(x[100:])])
    f = EmgBandpass(EmgFilterConfig(), 2)
    first = f.process(x[:100])
    bad = x[100:120].copy()
    bad[3, 1] = np.nan
    with pytest.raises(InvalidInput, match=r'\[3, 1\]'):
        f.process(bad)
    with pytest.raises(InvalidInput, match='shape'):
        f.process(np.zeros((10, 3)))
    assert np.array_equal(np.concatenate([first, f.process(x[100:])]), expected)


@pytest.mark.parametrize('kwargs', [
    {'band': (20.0, 1000.0)}, {'band': (450.0, 20.0)}, {'band': (float('nan'), 450.0)},
    {'sample_rate': 0.0}, {'order': 0}, {'order': 2.5}, {'notch_hz': float('nan')},
    {'notch_hz': 50.0, 'notch_harmonics': 20}, {'notch_hz': 50.0, 'notch_q': 0.1},
])
def test_bad_configuration_is_refused(kwargs):
    with pytest.raises(ConfigurationError):
        EmgFilterConfig(**kwargs)
