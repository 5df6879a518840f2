"""step_signal: edges, on-intervals and durations of piecewise-constant recorded states."""
from __future__ import annotations

import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.step_signal import durations_by_value, entries_into, on_intervals, rising_edges, time_on

T = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
ON = [False, True, True, False, True, False]


def test_rising_edges_are_the_off_to_on_samples():
    assert rising_edges(T, ON).tolist() == [1.0, 4.0]


def test_a_signal_that_starts_on_counts_one_edge_at_its_first_sample():
    assert rising_edges([0.5, 1.0, 2.0], [True, True, False]).tolist() == [0.5]


def test_on_intervals_hold_each_sample_until_the_next_and_the_last_until_end():
    assert on_intervals(T, ON, 6.0) == [(1.0, 3.0), (4.0, 5.0)]
    assert on_intervals([0.0, 1.0], [False, True], 2.5) == [(1.0, 2.5)]


def test_time_on_sums_the_intervals():
    assert time_on(T, ON, 6.0) == pytest.approx(3.0)
    assert time_on([], [], 1.0) == 0.0


def test_durations_by_value_cover_first_sample_to_end():
    d = durations_by_value([0.0, 2.0, 2.5, 7.0], ['hold', 'passive', 'active', 'passive'], 10.0)
    assert d == pytest.approx({'hold': 2.0, 'passive': 0.5 + 3.0, 'active': 4.5})
    assert sum(d.values()) == pytest.approx(10.0)


def test_entries_into_a_value_skip_repeats():
    assert entries_into([0, 1, 2, 3, 4], [0, 2, 2, 0, 2], 2) == [1, 4]
    assert entries_into([0, 1], [2, 2], 2) == [0]


def test_bad_times_are_refused():
    with pytest.raises(InvalidInput, match='non-decreasing'):
        rising_edges([0.0, 2.0, 1.0], [True, False, True])
    with pytest.raises(InvalidInput, match='finite'):
        rising_edges([0.0, float('nan')], [True, False])
    with pytest.raises(InvalidInput, match='end'):
        time_on(T, ON, 4.0)
    with pytest.raises(InvalidInput, match='1-D array of 3'):
        rising_edges(np.zeros(2), [True, False, True])
