"""uniform_resample: jittered stamps onto a uniform grid; long gaps refused."""
from __future__ import annotations

import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.uniform_resample import resample_uniform


def test_a_linear_series_is_reproduced_exactly_on_the_grid():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 2.0, 300))
    x = np.column_stack([2.0 * t + 1.0, -t])
    tu, xu = resample_uniform(t, x, 50.0)
    assert np.allclose(np.diff(tu), 0.02) and tu[0] == t[0] and tu[-1] <= t[-1]
    assert np.allclose(xu, np.column_stack([2.0 * tu + 1.0, -tu]))


def test_one_dimensional_values_stay_one_dimensional():
    tu, xu = resample_uniform([0.0, 0.05, 0.1], [0.0, 1.0, 2.0], 100.0)
    assert xu.shape == (11,) and xu[5] == pytest.approx(1.0)


def test_a_gap_longer_than_max_gap_is_refused():
    with pytest.raises(InvalidInput, match='gap of 0.500'):
        resample_uniform([0.0, 0.01, 0.51], [0.0, 0.0, 1.0], 100.0, max_gap=0.1)


def test_bad_input_is_refused():
    with pytest.raises(InvalidInput, match='increasing'):
        resample_uniform([0.0, 0.0], [1.0, 2.0], 10.0)
    with pytest.raises(InvalidInput, match='fs'):
        resample_uniform([0.0, 0.1], [1.0, 2.0], float('nan'))
