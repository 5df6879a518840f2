"""The EMG pipeline: raw blocks → envelopes, triggers, faults; calibration; block-split invariance."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rehab_robot.core.emg_calibration import CalibrationError
from rehab_robot.core.emg_faults import ChannelFault, FaultConfig
from rehab_robot.core.emg_filter import EmgFilterConfig
from rehab_robot.core.emg_pipeline import EmgPipeline, EmgPipelineConfig
from rehab_robot.core.emg_synth import EmgSynthesizer
from rehab_robot.core.emg_trigger import EmgMuscleMap, Movement
from rehab_robot.core.errors import ConfigurationError, InvalidInput

FS = 2000.0
REST = 5.0  # [µV] rest RMS
CHANNELS = ('deltoid_anterior', 'deltoid_middle', 'deltoid_posterior', 'biceps', 'triceps',
            'pectoralis_major', 'latissimus_dorsi', 'brachioradialis')
MAP = EmgMuscleMap(channels=CHANNELS, movements=(
    Movement(name='shoulder_flexion', channels=('deltoid_anterior',)),
    Movement(name='shoulder_abduction', channels=('deltoid_middle',)),
    Movement(name='horizontal_adduction', channels=('pectoralis_major', 'deltoid_anterior')),
    Movement(name='elbow_flexion', channels=('biceps', 'brachioradialis')),
))
FLEX, ABD, HADD, ELB = range(4)
DA, DM, PEC = 0, 1, 5


def pipeline(notch=50.0):
    return EmgPipeline(EmgPipelineConfig(muscle_map=MAP, filter=EmgFilterConfig(notch_hz=notch),
                                         faults=FaultConfig(mains_hz=50.0)))


def synth(profile, seed=0, **kwargs):
    return EmgSynthesizer(n_channels=8, sample_rate=FS, seed=seed, dc_offset=150.0, **kwargs).generate(profile)


def rest_profile(seconds):
    return np.full((int(seconds * FS), 8), REST)


def calibrated(notch=50.0, seed=100, **kwargs):
    p = pipeline(notch)
    p.calibrate(synth(rest_profile(2.0), seed=seed, **kwargs))
    return p


def run(p, x, block=20):
    results = [p.process(x[i:i + block]) for i in range(0, len(x), block)]
    return (np.concatenate([r.envelope for r in results]), np.concatenate([r.trigger for r in results]),
            np.concatenate([r.blocked for r in results]), results[-1].faults)


def burst_train(n_bursts, channels, ratio=5.0, on=0.5, off=1.5):
    """Rest, then bursts of ``ratio``× rest RMS on ``channels``; returns profile and burst starts [samples]."""
    period = int((on + off) * FS)
    profile = rest_profile(1.0 + n_bursts * (on + off))
    starts = int(1.0 * FS) + period * np.arange(n_bursts)
    for s in starts:
        profile[s:s + int(on * FS), channels] = ratio * REST
    return profile, starts


def test_burst_at_five_times_rest_triggers_within_30_ms_median():
    profile, starts = burst_train(20, [DA])
    p = calibrated()
    _, trig, _, _ = run(p, synth(profile, seed=1))
    latency = []
    for s in starts:
        onset = np.flatnonzero(trig[s:s + 1000, FLEX])
        assert onset.size, f'burst at sample {s} missed'
        latency.append(onset[0] / FS)
    assert np.median(latency) <= 0.030
    # Off between bursts: 0.3 s after each burst ends until the next begins.
    for s in starts:
        assert not trig[s + 1600:s + 4000, FLEX].any()
    assert not trig[:, ABD].any() and not trig[:, ELB].any()


def test_movement_needs_all_of_its_muscles():
    profile, starts = burst_train(4, [DA])
    profile[starts[2]:starts[2] + 1000, PEC] = 5 * REST         # third burst: pectoralis too
    _, trig, _, _ = run(calibrated(), synth(profile, seed=2))
    hadd_bursts = [trig[s:s + 1000, HADD].any() for s in starts]
    assert hadd_bursts == [False, False, True, False]
    assert all(trig[s:s + 1000, FLEX].any() for s in starts)


def hum_wandering(n, seed):
    """Mains hum whose amplitude wanders between 5 and 15 µV (a cable moving near the mains)."""
    t = np.arange(n) / FS
    amplitude = 10.0 - 5.0 * np.cos(2 * math.pi * t / 7.0)
    phase = np.random.default_rng(seed).uniform(0, 2 * math.pi, 8)
    return amplitude[:, None] * np.sin(2 * math.pi * 50.0 * t[:, None] + phase)


def test_no_false_trigger_over_60_s_of_rest_with_hum_when_notched():
    rest_x = synth(rest_profile(2.0), seed=3) + 0.5 * hum_wandering(4000, 3)   # 2.5 µV hum at calibration
    x = synth(rest_profile(60.0), seed=4) + hum_wandering(120_000, 4)
    notched = pipeline(notch=50.0)
    notched.calibrate(rest_x)
    _, trig, blocked, faults = run(notched, x, block=200)
    assert not trig.any()
    assert not blocked.any() and faults == (ChannelFault.OK,) * 8   # hum here is no electrode fault
    # The same recording without the notch does trigger: the test is about the notch.
    plain = pipeline(notch=None)
    plain.calibrate(rest_x)
    assert run(plain, x, block=200)[1].any()


def test_faulty_channel_cannot_trigger_and_is_reported():
    profile, starts = burst_train(3, [DA, PEC, DM])
    x = synth(profile, seed=5)
    x[:, DA] = 0.0                                    # deltoid anterior electrode off: flat
    x[:, DM] = 5000.0                                 # deltoid middle pinned at the rail
    p = calibrated()
    _, trig, blocked, faults = run(p, x)
    assert faults[DA] is ChannelFault.FLAT and faults[DM] is ChannelFault.RAIL
    assert all(f is ChannelFault.OK for i, f in enumerate(faults) if i not in (DA, DM))
    assert not trig[:, [FLEX, ABD, HADD]].any()
    assert blocked[200:, [FLEX, ABD, HADD]].all() and not blocked[:, ELB].any()


def test_fault_during_a_trigger_turns_it_off():
    profile, starts = burst_train(1, [DA], on=1.0)
    x = synth(profile, seed=6)
    cut = starts[0] + 600
    x[cut:, DA] = 5000.0                              # electrode pulled mid-burst
    _, trig, blocked, faults = run(calibrated(), x)
    assert trig[starts[0] + 100:cut, FLEX].all()
    after = cut + 400                                  # the window holding the fault has been judged
    assert blocked[after:, FLEX].all() and not trig[after:, FLEX].any()
    assert faults[DA] is ChannelFault.RAIL


@settings(max_examples=15, deadline=None)
@given(sizes=st.lists(st.integers(min_value=0, max_value=400), min_size=1, max_size=40))
def test_any_block_split_gives_the_same_output(sizes):
    profile, _ = burst_train(2, [DA, PEC], on=0.4, off=0.4)
    x = synth(profile[:3600], seed=7, hum_amplitude=20.0)
    x[2500:3000, 3] = 0.0                               # a flat stretch on biceps
    x = x[:sum(sizes)] if sum(sizes) < len(x) else x
    sizes = sizes + [max(0, len(x) - sum(sizes))]
    whole_p = calibrated()
    whole = whole_p.process(x)
    p = calibrated()
    cuts = np.minimum(np.cumsum([0] + sizes), len(x))
    parts = [p.process(x[a:b]) for a, b in zip(cuts[:-1], cuts[1:])]
    env = np.concatenate([r.envelope for r in parts])
    assert np.abs(env - whole.envelope).max(initial=0.0) <= 1e-12 * np.abs(whole.envelope).max(initial=1.0)
    assert np.array_equal(np.concatenate([r.trigger for r in parts]), whole.trigger)
    assert np.array_equal(np.concatenate([r.blocked for r in parts]), whole.blocked)
    assert parts[-1].faults == whole.faults
    assert [r.start_sample for r in parts] == list(cuts[:-1])


def test_thresholds_can_be_changed_at_run_time():
    profile, starts = burst_train(2, [DA])
    x = synth(profile, seed=8)
    p = calibrated()
    half = starts[1] - 500
    _, first, _, _ = run(p, x[:half])
    p.set_thresholds({c: 1e3 for c in CHANNELS})       # far above any burst
    _, second, _, _ = run(p, x[half:])
    assert first[:, FLEX].any() and not second.any()
    p.set_thresholds(None)
    assert p.thresholds is None and not p.process(x[:400] * 100).trigger.any()


def test_uncalibrated_pipeline_triggers_nothing():
    profile, _ = burst_train(2, [DA, DM])
    result = pipeline().process(synth(profile, seed=9))
    assert not result.calibrated and not result.trigger.any()
    assert result.envelope[:, DA].max() > 3 * REST


def test_calibration_leaves_the_stream_alone():
    x = synth(burst_train(2, [DA])[0], seed=10)
    rest_x = synth(rest_profile(2.0), seed=11)
    a, b = pipeline(), pipeline()
    a.calibrate(rest_x)
    b.set_thresholds(a.thresholds)
    first_a = a.process(x[:3000])
    b.process(x[:3000])
    a.calibrate(rest_x)                                # mid-stream, same recording
    assert np.array_equal(a.process(x[3000:]).envelope, b.process(x[3000:]).envelope)
    assert first_a.calibrated


def test_calibration_errors_name_the_problem():
    p = pipeline()
    with pytest.raises(CalibrationError, match='too short'):
        p.calibrate(synth(rest_profile(0.5)))
    moving = rest_profile(2.0)
    moving[2500:, 4] = 8 * REST                          # triceps contracts during "rest"
    with pytest.raises(CalibrationError, match='not at rest') as err:
        p.calibrate(synth(moving))
    assert err.value.channel == 'triceps'
    assert p.thresholds is None


def test_bad_blocks_and_thresholds_are_refused_without_harm():
    p = calibrated()
    x = synth(rest_profile(0.5), seed=12)
    expected = calibrated().process(x).envelope
    p.process(x[:500])
    bad = x[500:520].copy()
    bad[0, 2] = np.inf
    with pytest.raises(InvalidInput):
        p.process(bad)
    with pytest.raises(InvalidInput):
        p.process(x[500:520, :7])
    with pytest.raises(InvalidInput, match='missing'):
        p.set_thresholds({'biceps': 10.0})
    assert np.allclose(p.process(x[500:]).envelope, expected[500:], rtol=1e-12, atol=0)


def test_notch_and_hum_detector_must_agree_on_the_mains_frequency():
    with pytest.raises(ConfigurationError, match='mains'):
        EmgPipelineConfig(muscle_map=MAP, filter=EmgFilterConfig(notch_hz=60.0), faults=FaultConfig(mains_hz=50.0))
