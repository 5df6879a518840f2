"""Movement margin = min over the movement's channels of envelope / threshold (eq. 22's product)."""
from __future__ import annotations

import numpy as np

from rehab_robot.core.emg_margin import movement_margins


def test_margin_is_the_weakest_channel_of_each_set_relative_to_its_threshold():
    mask = np.array([[1, 1, 0], [0, 1, 0], [0, 0, 1]])      # movement 1 needs channels 0 and 1
    envelope = np.array([20.0, 5.0, 9.0])
    thresholds = np.array([10.0, 10.0, 3.0])
    np.testing.assert_allclose(movement_margins(envelope, thresholds, mask), [2.0, 0.5, 3.0])


def test_margins_are_zero_before_calibration():
    np.testing.assert_array_equal(movement_margins(np.ones(2), None, np.eye(2)), [0.0, 0.0])
