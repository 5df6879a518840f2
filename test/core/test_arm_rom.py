"""arm_rom: joint angles over time from S, E, W and the range moved through."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rehab_robot.core import human_arm
from rehab_robot.core.arm_rom import angle_range, arm_angle_series
from rehab_robot.core.errors import InvalidInput

ARM = human_arm.HumanArm(upper_arm_length=0.30, forearm_length=0.26, shoulder=(-0.3, 0.3, 1.1))


def test_angles_of_a_known_sweep_come_back_with_their_range():
    n = 50
    plane = np.linspace(0.2, 1.2, n)
    elevation = np.linspace(0.5, 1.4, n)
    rotation = np.linspace(-0.3, 0.4, n)
    flexion = np.linspace(0.4, 1.9, n)
    S, E, W = human_arm.forward_batch(ARM, plane, elevation, rotation, flexion)
    got = arm_angle_series(S, E, W)
    for name, want in (('plane', plane), ('elevation', elevation), ('rotation', rotation), ('flexion', flexion)):
        assert got[name] == pytest.approx(want, abs=1e-9), name
    r = angle_range(got['flexion'])
    assert (r.min, r.max, r.span) == pytest.approx((0.4, 1.9, 1.5))


def test_a_plane_passing_through_pi_is_unwrapped_not_a_full_turn():
    plane = np.linspace(math.pi - 0.2, math.pi + 0.2, 21)     # across the body, through ±π
    S, E, W = human_arm.forward_batch(ARM, plane, np.full(21, 1.0), np.zeros(21), np.full(21, 1.0))
    assert angle_range(arm_angle_series(S, E, W)['plane']).span == pytest.approx(0.4, abs=1e-9)


def test_bad_input_is_refused():
    with pytest.raises(InvalidInput, match='N×3'):
        arm_angle_series(np.zeros((2, 3)), np.zeros((3, 3)), np.zeros((2, 3)))
    with pytest.raises(InvalidInput, match='non-zero length'):
        arm_angle_series(np.zeros((1, 3)), np.zeros((1, 3)), np.ones((1, 3)))
    with pytest.raises(InvalidInput, match='finite'):
        angle_range([0.1, float('nan')])
