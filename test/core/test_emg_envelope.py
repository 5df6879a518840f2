"""Streaming RMS envelope over a sliding window T (eq. 21)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rehab_robot.core.emg_envelope import RmsEnvelope, window_samples
from rehab_robot.core.errors import ConfigurationError

FS = 2000.0


def exact_rms(x, i, n):
    """Eq. 21 at sample i, summed exactly (samples before the stream start count as zero)."""
    return math.sqrt(math.fsum(v * v for v in x[max(0, i - n + 1):i + 1]) / n)


def in_blocks(env, x, sizes):
    cuts = np.cumsum([0] + list(sizes))
    return np.concatenate([env.process(x[a:b]) for a, b in zip(cuts[:-1], cuts[1:])])


def test_sine_envelope_is_amplitude_over_root_two():
    t = np.arange(4000) / FS
    x = np.column_stack([80.0 * np.sin(2 * math.pi * 50 * t), 3.0 * np.sin(2 * math.pi * 100 * t + 1)])
    e = RmsEnvelope(0.1, FS, 2).process(x)
    assert np.allclose(e[200:], [80.0 / math.sqrt(2), 3.0 / math.sqrt(2)], rtol=1e-12)


def test_envelope_ramps_up_over_the_first_window():
    x = np.full((300, 1), 10.0)
    e = RmsEnvelope(0.1, FS, 1).process(x)[:, 0]
    k = np.arange(1, 201)
    assert np.allclose(e[:200], 10.0 * np.sqrt(k / 200.0), rtol=1e-13)
    assert np.allclose(e[200:], 10.0, rtol=1e-13)


def test_matches_exact_sum_of_squares_for_random_blocks():
    rng = np.random.default_rng(4)
    x = rng.standard_normal((3000, 3)) * rng.uniform(1, 500, size=3)
    sizes = []
    while sum(sizes) < len(x):
        sizes.append(int(rng.integers(0, 450)))
    sizes[-1] -= sum(sizes) - len(x)
    e = in_blocks(RmsEnvelope(0.05, FS, 3), x, sizes)
    n = window_samples(0.05, FS)
    for i in rng.integers(0, len(x), 200):
        for c in range(3):
            assert e[i, c] == pytest.approx(exact_rms(x[:, c], i, n), rel=1e-12)


def test_no_drift_over_ten_minutes_with_loud_bursts():
    """10 min at 2 kHz: 1 µV rest with 2 mV bursts; precision must not depend on run length or on
    a burst that has just left the window."""
    rng = np.random.default_rng(5)
    n_samples = int(600 * FS)
    x = rng.standard_normal((n_samples, 2))
    amplitude = np.ones(n_samples)
    starts = np.arange(5000, n_samples - 5000, 60_000)
    for s in starts:
        amplitude[s:s + 3000] = 2000.0
    x *= amplitude[:, None]
    env = RmsEnvelope(0.1, FS, 2)
    e = in_blocks(env, x, [20] * (n_samples // 20))
    n = env.n_window
    checks = np.concatenate([rng.integers(0, n_samples, 300),          # anywhere
                             starts + 3000 + n - 1, starts + 3000 + n,  # just after a burst left
                             [n_samples - 1]])
    for i in checks:
        for c in range(2):
            assert e[i, c] == pytest.approx(exact_rms(x[:, c], i, n), rel=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.integers(min_value=0, max_value=700), min_size=1, max_size=12))
def test_output_is_independent_of_block_split(sizes):
    x = np.random.default_rng(6).standard_normal((sum(sizes), 2)) * 40
    whole = RmsEnvelope(0.1, FS, 2).process(x)
    parts = in_blocks(RmsEnvelope(0.1, FS, 2), x, sizes)
    assert np.abs(parts - whole).max(initial=0.0) <= 1e-12 * np.abs(whole).max(initial=1.0)


def test_reset_forgets_the_window():
    env = RmsEnvelope(0.1, FS, 1)
    env.process(np.full((150, 1), 1000.0))
    env.reset()
    assert env.process(np.zeros((5, 1))).max() == 0.0


@pytest.mark.parametrize('window', [0.0, -0.1, float('nan'), 1e-5, 11.0])
def test_bad_window_is_refused(window):
    with pytest.raises(ConfigurationError):
        RmsEnvelope(window, FS, 1)
