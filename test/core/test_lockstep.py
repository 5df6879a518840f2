"""Lockstep readiness (core/lockstep.py)."""
from rehab_robot.core.lockstep import InputRequirement, missing_inputs

MS = 1_000_000
REQS = (InputRequirement(name='torque', period_ns=0),
        InputRequirement(name='targets', period_ns=10 * MS))


def test_exact_input_must_match_the_stamp():
    assert missing_inputs(4 * MS, {'torque': 2 * MS, 'targets': 0}, REQS) == ('torque',)
    assert missing_inputs(4 * MS, {'torque': 4 * MS, 'targets': 0}, REQS) == ()


def test_periodic_input_is_needed_from_the_latest_multiple_of_its_period():
    assert missing_inputs(24 * MS, {'torque': 24 * MS, 'targets': 10 * MS}, REQS) == ('targets',)
    assert missing_inputs(24 * MS, {'torque': 24 * MS, 'targets': 20 * MS}, REQS) == ()
    assert missing_inputs(20 * MS, {'torque': 20 * MS, 'targets': 10 * MS}, REQS) == ('targets',)


def test_nothing_received_yet_is_missing():
    assert missing_inputs(0, {}, REQS) == ('torque', 'targets')


def test_offset_inputs_before_time_zero_are_not_waited_for():
    req = (InputRequirement(name='emg', period_ns=10 * MS, offset_ns=10 * MS),)
    assert missing_inputs(4 * MS, {}, req) == ()
    assert missing_inputs(12 * MS, {}, req) == ('emg',)
