"""tracking_error: distance from a moving target per trial, and the FEL-style progression."""
from __future__ import annotations

import numpy as np
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.tracking_error import distance_to_target, per_trial_error, progression


def _target(t):
    return np.column_stack([0.1 * np.sin(t), 0.3 + 0.0 * t, 0.05 * t])


def test_a_path_on_the_target_has_zero_error_and_an_offset_path_its_offset():
    t = np.linspace(0.0, 4.0, 401)
    tt = np.linspace(0.0, 4.0, 81)                      # target sampled 5× coarser, interpolated
    inside, d = distance_to_target(t, _target(t), tt, _target(tt))
    assert inside.all() and d.max() < 2e-4           # only the linear interpolation of a smooth target
    inside, d = distance_to_target(t, _target(t) + [0.0, 0.01, 0.0], t, _target(t))
    assert d == pytest.approx(np.full(len(t), 0.01))


def test_samples_outside_the_target_span_are_not_judged():
    t = np.linspace(0.0, 4.0, 41)
    inside, d = distance_to_target(t, _target(t), t[10:30], _target(t[10:30]))
    assert inside.sum() == 20 and len(d) == 20


def test_per_trial_error_groups_by_trial_label():
    d = np.array([0.01, 0.01, 0.02, 0.02, 0.02, 0.0])
    trials = per_trial_error(d, [1, 1, 2, 2, 2, 3])
    assert [e.trial for e in trials] == [1, 2, 3]
    assert [e.rms for e in trials] == pytest.approx([0.01, 0.02, 0.0])
    assert [e.samples for e in trials] == [2, 3, 1]
    rms_mixed = per_trial_error(np.array([0.03, 0.04]), [1, 1])[0]
    assert (rms_mixed.rms, rms_mixed.mean, rms_mixed.max) == pytest.approx((np.sqrt(0.00125), 0.035, 0.04))


def test_progression_reports_reduction_and_slope():
    p = progression([0.010, 0.008, 0.006, 0.005])
    assert (p.first, p.last) == (0.010, 0.005)
    assert p.reduction_percent == pytest.approx(50.0)
    assert p.slope < 0.0
    assert progression([0.01, 0.02]).reduction_percent == pytest.approx(-100.0)


def test_bad_input_is_refused():
    with pytest.raises(InvalidInput, match='two'):
        progression([0.01])
    with pytest.raises(InvalidInput, match='first'):
        progression([0.0, 0.01])
    with pytest.raises(InvalidInput, match='label'):
        per_trial_error([0.1, 0.2], [1])
    with pytest.raises(InvalidInput, match='increasing'):
        distance_to_target([0.0, 0.0], np.zeros((2, 3)), [0.0, 1.0], np.zeros((2, 3)))
