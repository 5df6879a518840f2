"""Electrode faults: flat line, pinned at a rail, mains hum — per channel, per analysis window."""
import numpy as np
import pytest

from rehab_robot.core.emg_faults import ChannelFault, FaultConfig, FaultMonitor
from rehab_robot.core.emg_synth import EmgSynthesizer
from rehab_robot.core.errors import ConfigurationError

FS = 2000.0
CFG = FaultConfig(full_scale=5000.0)


def rest(n, channels, seed=0, **kwargs):
    return EmgSynthesizer(n_channels=channels, sample_rate=FS, seed=seed, **kwargs).generate(np.full((n, channels), 5.0))


def final_faults(x, config=CFG):
    monitor = FaultMonitor(config, FS, x.shape[1])
    for i in range(0, len(x), 20):
        monitor.process(x[i:i + 20])
    return monitor.faults


def test_healthy_rest_and_contraction_are_ok():
    x = rest(4000, 3)
    x[2000:, 1] *= 40.0                         # a strong contraction, 200 µV RMS
    assert final_faults(x) == (ChannelFault.OK,) * 3


def test_flat_channel_is_flagged_even_with_a_dc_offset():
    x = rest(1000, 3)
    x[:, 1] = 312.0
    assert final_faults(x) == (ChannelFault.OK, ChannelFault.FLAT, ChannelFault.OK)


@pytest.mark.parametrize('rail', [5000.0, -5000.0])
def test_channel_pinned_at_a_rail_is_flagged_as_rail(rail):
    x = rest(1000, 2)
    x[:, 0] = rail
    assert final_faults(x)[0] is ChannelFault.RAIL


def test_occasional_clipping_of_a_strong_burst_is_not_a_rail_fault():
    x = rest(1000, 1) * 500.0                      # ≈ 2.5 mV RMS: ≈ 5 % of the samples clip
    x = np.clip(x, -5000.0, 5000.0)
    assert 0.0 < np.mean(np.abs(x) >= 4950.0) < CFG.rail_fraction
    assert final_faults(x) == (ChannelFault.OK,)


def test_heavy_mains_hum_is_flagged_and_moderate_hum_is_not():
    heavy = rest(1000, 1, hum_amplitude=100.0)     # hum power 5000 µV² vs 25 µV² of EMG
    moderate = rest(1000, 1, hum_amplitude=10.0)   # hum power 50 µV² vs 25
    assert final_faults(heavy) == (ChannelFault.MAINS_HUM,)
    assert final_faults(moderate) == (ChannelFault.OK,)


def test_60_hz_hum_needs_the_60_hz_detector():
    x = rest(1000, 1, hum_amplitude=100.0, mains_hz=60.0)
    assert final_faults(x, FaultConfig(mains_hz=60.0)) == (ChannelFault.MAINS_HUM,)
    assert final_faults(x, FaultConfig(mains_hz=50.0)) == (ChannelFault.OK,)


def test_fault_applies_from_the_sample_after_its_window_and_clears_after_clean_windows():
    cfg = FaultConfig(clear_windows=3)
    x = rest(2000, 1)
    x[:200, 0] = 0.0                               # first window flat, then healthy
    codes = FaultMonitor(cfg, FS, 1).process(x)[:, 0]
    assert (codes[:200] == ChannelFault.OK).all()
    assert (codes[200:800] == ChannelFault.FLAT).all()   # windows 2-4 clean: cleared after the 4th
    assert (codes[800:] == ChannelFault.OK).all()


def test_per_sample_faults_are_independent_of_block_split():
    x = rest(3000, 2)
    x[700:1300, 0] = 5000.0
    x[1900:2300, 1] = 0.0
    whole = FaultMonitor(CFG, FS, 2).process(x)
    monitor = FaultMonitor(CFG, FS, 2)
    cuts = np.cumsum([0, 1, 0, 333, 17, 250, 1000, 1399])
    parts = np.concatenate([monitor.process(x[a:b]) for a, b in zip(cuts[:-1], cuts[1:])])
    assert np.array_equal(parts, whole)
    assert set(np.unique(whole)) == {ChannelFault.OK, ChannelFault.RAIL, ChannelFault.FLAT}


@pytest.mark.parametrize('kwargs', [{'window': 0.0}, {'flat_std': -1.0}, {'full_scale': float('nan')},
                                    {'rail_fraction': 0.0}, {'clear_windows': 0}, {'mains_hz': float('nan')}])
def test_bad_fault_configuration_is_refused(kwargs):
    with pytest.raises(ConfigurationError):
        FaultConfig(**kwargs)
