"""TickSchedule: one tick per period on time, a burst when late, a dropped backlog when very late."""
import pytest

from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.tick_schedule import TickSchedule

P = 2_000_000   # 2 ms [ns]


def test_a_call_on_time_gets_exactly_one_tick_per_period():
    s = TickSchedule(P, start_ns=10 * P)
    got = [s.due(10 * P + k * P + P // 3).ticks for k in range(100)]
    assert got == [1] * 100 and s.overruns == 0 and s.skipped == 0


def test_an_early_call_gets_nothing():
    s = TickSchedule(P, start_ns=0)
    assert s.due(0).ticks == 1
    assert s.due(P - 1).ticks == 0
    assert s.due(P).ticks == 1


def test_a_late_call_catches_up_in_one_burst_and_counts_an_overrun():
    s = TickSchedule(P, start_ns=0)
    s.due(0)
    due = s.due(5 * P + 7)
    assert (due.ticks, due.skipped) == (5, 0)
    assert s.overruns == 1 and s.done == 6
    assert s.due(6 * P).ticks == 1     # back on the original grid


def test_a_backlog_beyond_max_burst_is_dropped_and_the_grid_moves():
    s = TickSchedule(P, start_ns=0, max_burst=10)
    s.due(0)
    due = s.due(100 * P)
    assert (due.ticks, due.skipped) == (1, 99)
    assert s.skipped == 99
    assert s.due(100 * P + P // 2).ticks == 0
    assert s.due(101 * P).ticks == 1


def test_total_ticks_follow_the_clock_whatever_the_call_times():
    s = TickSchedule(P, start_ns=0, max_burst=1000)
    times = [0, 1, P * 3 + 5, P * 3 + 6, P * 17, P * 40 - 1, P * 40]
    total = sum(s.due(t).ticks for t in times)
    assert total == 41


@pytest.mark.parametrize('kwargs', [dict(period_ns=0), dict(period_ns=-1), dict(period_ns=1.5),
                                    dict(period_ns=P, max_burst=0)])
def test_invalid_period_or_burst_is_refused(kwargs):
    with pytest.raises(InvalidInput):
        TickSchedule(start_ns=0, **kwargs)
