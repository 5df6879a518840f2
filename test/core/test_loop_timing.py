"""core/loop_timing.py: latency, period error and unanswered states from publication and answer times."""
import pytest

from rehab_robot.core.loop_timing import LoopTiming, percentiles

P = 0.002


def _run(answer, n=2000, latency=0.0005):
    timing = LoopTiming(period=P, settle=0.0)
    for k in range(n):
        t = k * P
        timing.state_published(k, t)
        if answer(k):
            timing.command_received(k, t + latency)
    return timing.summary()


def test_every_state_answered_gives_the_latency_and_no_period_error():
    s = _run(lambda k: True)
    assert s['commands'] == 2000 and s['unanswered'] == 0
    assert s['latency_ms']['p50'] == pytest.approx(0.5) and s['latency_ms']['max'] == pytest.approx(0.5)
    assert s['period_error_ms']['p99'] == pytest.approx(0.0, abs=1e-9)


def test_skipped_states_are_counted_and_show_as_a_doubled_period():
    s = _run(lambda k: k % 10 != 5)
    assert s['unanswered'] == 200 and s['unanswered_percent'] == pytest.approx(10.0)
    assert s['period_error_ms']['max'] == pytest.approx(2.0)


def test_repeats_and_unknown_stamps_do_not_count():
    timing = LoopTiming(period=P, settle=0.0)
    timing.state_published(1, 0.0)
    timing.command_received(1, 0.001)
    timing.command_received(1, 0.002)      # a repeat
    timing.command_received(99, 0.003)     # a stamp never published
    assert timing.summary()['commands'] == 1


def test_the_settling_time_after_the_first_answer_is_left_out():
    timing = LoopTiming(period=P, settle=1.0)
    for k in range(1000):
        timing.state_published(k, k * P)
        timing.command_received(k, k * P + (0.05 if k < 100 else 0.001))
    s = timing.summary()
    assert s['latency_ms']['max'] == pytest.approx(1.0)
    assert s['states'] == s['commands'] < 600


def test_no_data_gives_none():
    assert percentiles([], 1e-3) == {'p50': None, 'p99': None, 'max': None}
    assert LoopTiming(period=P).summary()['unanswered_percent'] is None
