"""Block continuity: contiguous, gap, overlap and restart are told apart from t0, dt and n alone."""
from __future__ import annotations

import pytest

from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.sample_stream import BlockTiming, SampleStreamClock

DT = 500_000


def _after_one_block(n=20, t0=0):
    clock = SampleStreamClock()
    clock.accept(t0, DT, n)
    return clock


def test_first_block_is_first_and_the_next_one_at_t0_plus_n_dt_is_contiguous():
    clock = SampleStreamClock()
    assert clock.check(123, DT).timing is BlockTiming.FIRST
    clock.accept(123, DT, 20)
    assert clock.check(123 + 20 * DT, DT).timing is BlockTiming.CONTIGUOUS


def test_rounding_by_less_than_half_a_sample_is_still_contiguous():
    clock = _after_one_block()
    assert clock.check(20 * DT + DT // 2 - 1, DT).timing is BlockTiming.CONTIGUOUS
    assert clock.check(20 * DT - DT // 2 + 1, DT).timing is BlockTiming.CONTIGUOUS


def test_a_later_start_is_a_gap_of_the_missing_time():
    verdict = _after_one_block().check(25 * DT, DT)
    assert (verdict.timing, verdict.gap_ns) == (BlockTiming.GAP, 5 * DT)


def test_an_earlier_start_is_an_overlap_unless_it_jumps_back_a_second_or_more():
    clock = _after_one_block(t0=5_000_000_000)
    overlap = clock.check(5_000_000_000 + 5 * DT, DT)
    assert (overlap.timing, overlap.gap_ns) == (BlockTiming.OVERLAP, -15 * DT)
    assert clock.check(0, DT).timing is BlockTiming.RESTART


def test_the_previous_block_sent_again_is_a_repeat_not_an_overlap():
    clock = _after_one_block(t0=5_000_000_000)
    repeat = clock.check(5_000_000_000, DT)
    assert (repeat.timing, repeat.gap_ns) == (BlockTiming.REPEAT, -20 * DT)
    clock.accept(5_000_000_000 + 20 * DT, DT, 20)          # the stream moved on: the old start overlaps
    assert clock.check(5_000_000_000, DT).timing is BlockTiming.OVERLAP
    clock.reset()
    assert clock.check(5_000_000_000 + 20 * DT, DT).timing is BlockTiming.FIRST


def test_reset_forgets_the_stream():
    clock = _after_one_block()
    clock.reset()
    assert clock.check(10 ** 12, DT).timing is BlockTiming.FIRST


def test_bad_period_and_bad_restart_jump_are_refused():
    with pytest.raises(InvalidInput):
        SampleStreamClock().check(0, 0)
    with pytest.raises(ConfigurationError):
        SampleStreamClock(restart_jump_ns=0)
