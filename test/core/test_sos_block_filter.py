"""The block-matrix SOS cascade must be sosfilt with kept state, for any block split."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import signal

from rehab_robot.core.sos_block_filter import SosBlockFilter

FILTERS = {
    'bandpass': signal.butter(4, [20, 450], btype='bandpass', fs=2000, output='sos'),
    'lowpass_sharp': signal.butter(6, 30, fs=2000, output='sos'),
    'notch': signal.tf2sos(*signal.iirnotch(50, 30, fs=2000)),
}


@pytest.mark.parametrize('name', sorted(FILTERS))
def test_matches_sosfilt_with_initial_state_across_chunks(name):
    sos = FILTERS[name]
    rng = np.random.default_rng(1)
    x = rng.standard_normal((1000, 3)) * 20 + 100
    zi = rng.standard_normal((sos.shape[0], 2, 3))
    expected, zf = signal.sosfilt(sos, x, axis=0, zi=zi)
    f = SosBlockFilter(sos, 3, max_chunk=64)
    f.set_state(zi)
    got = f.process(x)           # 1000 > max_chunk: exercises the internal chunking
    scale = np.abs(expected).max()
    assert np.abs(got - expected).max() <= 1e-11 * scale
    assert np.allclose(f.state.reshape(zi.shape), zf, rtol=1e-10, atol=1e-10 * scale)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(min_value=0, max_value=150), min_size=1, max_size=30))
def test_output_is_independent_of_block_split(sizes):
    sos = FILTERS['bandpass']
    x = np.random.default_rng(2).standard_normal((sum(sizes), 2))
    whole = SosBlockFilter(sos, 2).process(x)
    f = SosBlockFilter(sos, 2, cache_size=4)
    cuts = np.cumsum([0] + sizes)
    parts = [f.process(x[a:b]) for a, b in zip(cuts[:-1], cuts[1:])]
    assert np.abs(np.concatenate(parts) - whole).max(initial=0.0) <= 1e-12 * np.abs(whole).max(initial=1.0)


def test_empty_block_keeps_state():
    f = SosBlockFilter(FILTERS['bandpass'], 2)
    f.process(np.ones((10, 2)))
    before = f.state.copy()
    assert f.process(np.empty((0, 2))).shape == (0, 2)
    assert np.array_equal(f.state, before)
