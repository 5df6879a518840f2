"""Tests of the protective-stop checks and latch (rehab_robot/core/safety.py)."""
import math

import numpy as np
import pytest

from rehab_robot.core import control_defaults as defaults
from rehab_robot.core.dh import DEFAULT_LIMITS, home_q
from rehab_robot.core.errors import ConfigurationError, SafetyLimitExceeded
from rehab_robot.core.joint_range import JointRange
from rehab_robot.core.safety import (InputAges, ProtectiveStop, RearmRefused, SafetyConfig, StopReason,
                                     TorqueSaturationMonitor, check_ages, check_interaction, check_positions,
                                     check_robot, check_speeds)

N = 9
CFG = SafetyConfig()
FRESH = InputAges(joint_state=0.001, interaction=0.001, targets=0.01, triggers=0.01)


def pose():
    q = home_q()
    q[6] = -1.0
    return q


def test_a_pose_inside_the_limits_passes_every_check():
    assert check_positions(pose(), JointRange()) == []
    assert check_speeds(np.zeros(N), CFG) == []
    assert check_interaction(np.zeros(N), [10.0] * 4, CFG) == []
    assert check_ages(FRESH, CFG, targets=True, triggers=True) == []
    assert check_robot(True) == []


def test_joint_beyond_its_limit_names_joint_value_and_limit():
    q = pose()
    q[6] = -0.05  # elbow hyperextended past -0.087
    [v] = check_positions(q, JointRange())
    assert v.reason is StopReason.JOINT_POSITION
    assert isinstance(v.error, SafetyLimitExceeded)
    assert (v.error.joint, v.error.value) == ('joint7', -0.05)
    assert v.error.limit == (DEFAULT_LIMITS['joint7'].lower, DEFAULT_LIMITS['joint7'].upper)


def test_patient_rom_is_checked_inside_the_joint_limits():
    q = pose()
    [v] = check_positions(q, JointRange(patient_rom={'joint7': (-0.9, -0.2)}))
    assert v.reason is StopReason.PATIENT_ROM and v.error.joint == 'joint7'


def test_nan_position_fails_the_check():
    q = pose()
    q[4] = math.nan
    [v] = check_positions(q, JointRange())
    assert v.error.joint == 'joint5'


def test_speed_above_the_limit_stops_in_either_direction():
    qd = np.zeros(N)
    qd[4] = -1.01 * CFG.max_joint_speed[4]
    [v] = check_speeds(qd, CFG)
    assert v.reason is StopReason.JOINT_SPEED and v.error.joint == 'joint5'


def test_interaction_torque_and_cuff_force_overloads_are_separate_reasons():
    tau = np.zeros(N)
    tau[6] = 1.1 * CFG.max_interaction_torque[6]
    forces = [10.0, 101.0, 5.0, 5.0]
    reasons = [(v.reason, v.error.joint) for v in check_interaction(tau, forces, CFG)]
    assert reasons == [(StopReason.INTERACTION_TORQUE, 'joint7'), (StopReason.INTERACTION_FORCE, 'force_sensor[1]')]


@pytest.mark.parametrize('field, reason', [('joint_state', StopReason.STALE_JOINT_STATE),
                                           ('interaction', StopReason.STALE_INTERACTION),
                                           ('targets', StopReason.STALE_TARGETS),
                                           ('triggers', StopReason.STALE_TRIGGERS)])
def test_stale_inputs_stop_with_their_age(field, reason):
    ages = InputAges(**{**FRESH.__dict__, field: 0.5})
    [v] = check_ages(ages, CFG, targets=True, triggers=True)
    assert v.reason is reason and v.error.value == 0.5


def test_targets_and_triggers_ages_only_matter_when_the_mode_uses_them():
    ages = InputAges(joint_state=0.0, interaction=0.0)  # targets, triggers never received
    assert check_ages(ages, CFG, targets=False, triggers=False) == []
    assert [v.reason for v in check_ages(ages, CFG, targets=True, triggers=False)] == [StopReason.STALE_TARGETS]


def test_nan_age_is_stale():
    assert check_ages(InputAges(joint_state=math.nan, interaction=0.0), CFG, targets=False, triggers=False)


def test_robot_gone_is_a_stop():
    [v] = check_robot(False)
    assert v.reason is StopReason.ROBOT_LOST


def test_torque_saturation_stops_only_when_it_lasts():
    monitor = TorqueSaturationMonitor(CFG)
    limit = np.asarray(defaults.EFFORT_LIMITS)
    demand = np.zeros(N)
    demand[4] = 2 * limit[4]
    dt = 0.002
    steps_allowed = int(CFG.torque_saturation_time / dt)
    for _ in range(steps_allowed - 1):
        assert monitor.update(demand, limit, dt) == []
    assert monitor.update(np.zeros(N), limit, dt) == []  # a pause resets the timer
    for _ in range(steps_allowed - 1):
        assert monitor.update(demand, limit, dt) == []
    violations = []
    for _ in range(5):
        violations = violations or monitor.update(demand, limit, dt)
    assert [(v.reason, v.error.joint) for v in violations] == [(StopReason.TORQUE, 'joint5')]


def test_the_stop_latches_until_rearmed_and_rearm_is_refused_while_the_cause_persists():
    latch = ProtectiveStop()
    speed = np.zeros(N)
    speed[6] = 10.0
    first = check_speeds(speed, CFG)
    assert latch.trip(first)
    assert latch.trip([])  # the cause went away: still stopped
    latch.trip(check_robot(False))
    assert latch.violation == first[0]  # the first cause is kept
    with pytest.raises(RearmRefused) as refused:
        latch.rearm(first)
    assert refused.value.violations == first and latch.stopped
    latch.rearm([])
    assert not latch.stopped


def test_config_refuses_non_positive_limits():
    with pytest.raises(ConfigurationError, match='max_age_joint_state'):
        SafetyConfig(max_age_joint_state=0.0)
    with pytest.raises(ConfigurationError, match='max_joint_speed'):
        SafetyConfig(max_joint_speed=(1.0,) * 8)
