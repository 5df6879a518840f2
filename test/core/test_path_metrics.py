"""Path error and circularity against known answers (core/path_metrics.py)."""
import math

import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.path_metrics import Circle, circularity, distance_to_circle, path_error

TARGET = Circle(centre=(-0.3, 0.75, 1.1), normal=(0.0, 1.0, 0.0), radius=0.12)


def _circle_path(radius, laps=2, n=2000, depth=0.0):
    a = np.linspace(0, 2 * math.pi * laps, n, endpoint=False)
    c = np.asarray(TARGET.centre)
    return np.column_stack([c[0] + radius * np.cos(a), np.full(n, c[1] + depth), c[2] - radius * np.sin(a)])


def test_perfect_circle_has_zero_path_error():
    err = path_error(_circle_path(0.12), TARGET)
    assert err.rms < 1e-12 and err.max < 1e-12
    assert err.laps == 1 or err.laps == 2


def test_circle_one_centimetre_too_large_has_ten_millimetre_error():
    err = path_error(_circle_path(0.13), TARGET)
    assert err.rms == pytest.approx(0.010, abs=1e-12)
    assert err.max == pytest.approx(0.010, abs=1e-12)


def test_depth_offset_counts_as_error():
    assert distance_to_circle(_circle_path(0.12, depth=0.005), TARGET) == pytest.approx(0.005)


def test_laps_are_counted_and_scored_separately():
    p = np.vstack([_circle_path(0.12, laps=1), _circle_path(0.125, laps=1), _circle_path(0.12, laps=1)[:10]])
    err = path_error(p, TARGET)
    assert err.laps == 2
    assert err.per_lap_rms[0] < 1e-12 and err.per_lap_rms[1] == pytest.approx(0.005, abs=1e-9)


def test_circularity_is_one_for_a_circle_and_less_for_an_ellipse():
    assert circularity(_circle_path(0.12, laps=1), TARGET) == pytest.approx(1.0, abs=1e-5)
    ellipse = _circle_path(0.12, laps=1)
    ellipse[:, 2] = TARGET.centre[2] + (ellipse[:, 2] - TARGET.centre[2]) * 0.5
    assert circularity(ellipse, TARGET) < 0.95


def test_bad_paths_are_refused():
    with pytest.raises(InvalidInput):
        path_error(np.zeros((5, 2)), TARGET)
    bad = _circle_path(0.12)
    bad[3, 1] = math.nan
    with pytest.raises(InvalidInput):
        path_error(bad, TARGET)


def test_a_lap_ending_just_short_of_a_full_turn_counts_within_the_tolerance():
    a = np.linspace(0, 2 * math.pi - math.radians(2), 500)
    p = np.c_[0.12 * np.sin(a), np.zeros_like(a), 0.12 * np.cos(a)]
    assert path_error(p, Circle(centre=(0.0, 0.0, 0.0)), lap_tolerance=0.0).laps == 0
    assert path_error(p, Circle(centre=(0.0, 0.0, 0.0)), lap_tolerance=math.radians(5)).laps == 1
    with pytest.raises(InvalidInput):
        path_error(p, Circle(centre=(0.0, 0.0, 0.0)), lap_tolerance=math.nan)
