"""The rest window takes exactly the first seconds·rate samples, whatever the block sizes."""
from __future__ import annotations

import numpy as np
import pytest

from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.rest_window import RestWindow

RNG = np.random.default_rng(11)


@pytest.mark.parametrize('block', [1, 7, 20, 500])
def test_window_holds_the_first_samples_of_the_stream_for_any_block_size(block):
    stream = RNG.standard_normal((1000, 3))
    window = RestWindow(0.25, 2000.0, 3)          # 500 samples
    done_at = None
    for i, start in enumerate(range(0, len(stream), block)):
        if window.add(stream[start:start + block]) and done_at is None:
            done_at = start + block
    assert window.complete and done_at >= 500 and done_at - block < 500
    np.testing.assert_array_equal(window.data, stream[:500])


def test_restart_empties_the_window():
    window = RestWindow(0.01, 1000.0, 2)
    window.add(np.ones((10, 2)))
    window.restart()
    assert not window.complete and window.remaining == 10 and window.data.shape == (0, 2)


def test_wrong_width_and_bad_duration_are_refused():
    with pytest.raises(InvalidInput):
        RestWindow(1.0, 100.0, 2).add(np.ones((3, 4)))
    with pytest.raises(ConfigurationError):
        RestWindow(float('nan'), 100.0, 2)
