"""The newest value at or before a stamp, never a later one; stamps strictly increasing; bounded."""
from __future__ import annotations

import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.stamped_history import StampedHistory


def _history():
    h = StampedHistory(capacity=4)
    for stamp in (10, 20, 30):
        h.push(stamp, f'v{stamp}')
    return h


@pytest.mark.parametrize('t, expected', [(10, (10, 'v10')), (19, (10, 'v10')), (20, (20, 'v20')),
                                         (10 ** 9, (30, 'v30'))])
def test_at_or_before_returns_the_newest_value_not_after_t(t, expected):
    assert _history().at_or_before(t) == expected


def test_nothing_before_the_oldest_stamp():
    assert _history().at_or_before(9) is None


def test_a_stamp_not_after_the_newest_is_refused_and_leaves_the_history_unchanged():
    h = _history()
    for stamp in (30, 25):
        with pytest.raises(InvalidInput):
            h.push(stamp, 'x')
    assert len(h) == 3 and h.newest_stamp == 30


def test_capacity_drops_the_oldest():
    h = _history()
    h.push(40, 'v40')
    h.push(50, 'v50')
    assert len(h) == 4 and h.at_or_before(15) is None and h.at_or_before(25) == (20, 'v20')
