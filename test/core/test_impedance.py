"""Tests of the impedance laws and the EMG-gated active-mode target (rehab_robot/core/impedance.py)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rehab_robot.core import control_defaults as defaults
from rehab_robot.core.dh import JOINT_NAMES, home_q
from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.impedance import (GatedImpedanceTarget, ImpedanceConfig, direction_gates,
                                        emg_gated_target, impedance_torque, slow_motion_target)
from rehab_robot.core.joint_range import JointRange

DT = defaults.CONTROL_PERIOD
N = 9
J5, J7 = JOINT_NAMES.index('joint5'), JOINT_NAMES.index('joint7')
torques = arrays(float, N, elements=st.floats(-1e4, 1e4))


def start_pose():
    q = home_q()
    q[6] = -1.0  # elbow flexed, inside its limits
    return q


def test_eq19_without_inertia_and_damping_gives_eq20():
    rng = np.random.default_rng(1)
    theta, tau = rng.normal(size=N), rng.normal(size=N)
    K = np.asarray(defaults.IMPEDANCE_STIFFNESS)
    theta_d = slow_motion_target(theta, tau, K)
    assert np.allclose(impedance_torque(stiffness=K, damping=0.0, inertia=0.0, position_error=theta_d - theta), tau)


def test_eq19_sums_inertia_damping_and_stiffness_terms():
    tau = impedance_torque(stiffness=2.0, damping=3.0, inertia=5.0, position_error=1.0, velocity_error=10.0,
                           acceleration_error=100.0)
    assert tau == pytest.approx(2.0 + 30.0 + 500.0)


def test_eq23_moves_the_target_only_where_tc_is_one():
    theta, tau, K = np.zeros(N), np.ones(N), np.full(N, 4.0)
    tc = np.zeros(N)
    tc[J7] = 1.0
    assert np.array_equal(np.flatnonzero(emg_gated_target(theta, tau, K, tc)), [J7])


def test_direction_gates_follow_the_configured_movements():
    up, down = direction_gates(defaults.MOVEMENT_GATES, {'elbow_flexion': True, 'shoulder_abduction': True,
                                                         'horizontal_adduction': False})
    assert down[J7] and not up[J7]                     # flexion is −q7 only
    assert down[J5] and not up[J5]                     # abduction raises the arm (−q5)
    assert not (up | down)[[0, 1, 2, 3, 5, 7, 8]].any()


def test_opposite_movements_together_free_both_directions():
    up, down = direction_gates(defaults.MOVEMENT_GATES, {'horizontal_abduction': True, 'horizontal_adduction': True})
    assert up[3] and down[3]


def test_every_movement_of_the_emg_muscle_map_has_a_gate():
    from rehab_robot.config import load_emg_muscles
    assert set(load_emg_muscles().movement_names) == set(defaults.MOVEMENT_GATES)


def test_unknown_movement_names_are_refused():
    with pytest.raises(InvalidInput, match='elbow_flex'):
        direction_gates(defaults.MOVEMENT_GATES, {'elbow_flex': True})


def test_non_boolean_trigger_state_is_refused():
    with pytest.raises(InvalidInput, match='True or False'):
        direction_gates(defaults.MOVEMENT_GATES, {'elbow_flexion': 0.7})


@settings(max_examples=50, deadline=None)
@given(st.lists(torques, min_size=1, max_size=30), arrays(float, N, elements=st.floats(-0.05, 0.05)))
def test_untriggered_target_does_not_drift_for_any_interaction_torque(tau_sequence, jitter):
    target = GatedImpedanceTarget()
    seed = start_pose()
    target.reset(seed)
    for tau in tau_sequence * 10:
        theta_d = target.step(seed + jitter, tau, {}, DT)
    assert np.array_equal(theta_d, seed)


def test_triggered_target_moves_with_the_patient_torque_only_in_the_allowed_direction():
    target = GatedImpedanceTarget()
    q = start_pose()
    target.reset(q)
    tau = np.zeros(N)
    tau[J7] = -2.0  # the patient flexes the elbow
    assert target.step(q, tau, {'elbow_flexion': True}, DT)[J7] < q[J7]
    target.reset(q)
    tau[J7] = +2.0  # torque towards extension while only the biceps fire: not volitional flexion
    assert target.step(q, tau, {'elbow_flexion': True}, DT)[J7] == q[J7]


def test_triggered_target_converges_to_eq23_when_the_robot_holds_still():
    target = GatedImpedanceTarget()
    q = start_pose()
    target.reset(q)
    tau = np.zeros(N)
    tau[J7] = -2.0
    for _ in range(2000):
        theta_d = target.step(q, tau, {'elbow_flexion': True}, DT)
    assert theta_d[J7] == pytest.approx(q[J7] + tau[J7] / defaults.IMPEDANCE_STIFFNESS[J7])


@settings(max_examples=50, deadline=None)
@given(st.lists(torques, min_size=2, max_size=30))
def test_target_change_per_step_respects_the_rate_limit(tau_sequence):
    target = GatedImpedanceTarget()
    q = start_pose()
    target.reset(q)
    everything = {name: True for name in defaults.MOVEMENT_GATES}
    previous = q
    for tau in tau_sequence:
        theta_d = target.step(q, tau, everything, DT)
        assert np.all(np.abs(theta_d - previous) <= np.asarray(defaults.TARGET_RATE_LIMIT) * DT + 1e-15)
        previous = theta_d


def test_target_stays_inside_the_patient_rom_however_hard_the_patient_pushes():
    rom = (-1.2, -0.6)
    joint_range = JointRange(patient_rom={'joint7': rom})
    target = GatedImpedanceTarget(joint_range=joint_range)
    q = start_pose()
    target.reset(q)
    tau = np.zeros(N)
    for sign, movement in ((-1, 'elbow_flexion'), (+1, 'elbow_extension')):
        tau[J7] = sign * 15.0
        for _ in range(2000):
            q = target.step(q, tau, {movement: True}, DT)  # the robot follows its target exactly
            assert rom[0] < q[J7] < rom[1]
    assert q[J7] == pytest.approx(rom[1] - defaults.TARGET_MARGIN[J7])


def test_seed_outside_the_range_does_not_jump_and_only_moves_back_inwards():
    target = GatedImpedanceTarget(joint_range=JointRange(patient_rom={'joint7': (-1.2, -0.6)}))
    q = start_pose()
    q[J7] = -0.5  # outside the ROM
    target.reset(q)
    tau = np.zeros(N)
    tau[J7] = 5.0
    assert target.step(q, tau, {'elbow_extension': True}, DT)[J7] == q[J7]
    tau[J7] = -5.0
    assert target.step(q, tau, {'elbow_flexion': True}, DT)[J7] < q[J7]


def test_bad_inputs_leave_the_target_unchanged():
    target = GatedImpedanceTarget()
    q = start_pose()
    target.reset(q)
    bad_tau = np.zeros(N)
    bad_tau[J7] = np.nan
    with pytest.raises(InvalidInput, match='interaction_torque'):
        target.step(q, bad_tau, {'elbow_flexion': True}, DT)
    with pytest.raises(InvalidInput, match='dt'):
        target.step(q, np.zeros(N), {}, 0.0)
    assert np.array_equal(target.target, q)


def test_config_refuses_bad_gates_and_stiffness():
    with pytest.raises(ConfigurationError, match='unknown joint'):
        ImpedanceConfig(movement_gates={'shrug': {'joint10': 1}})
    with pytest.raises(ConfigurationError, match='stiffness'):
        ImpedanceConfig(stiffness=(0.0,) * N)
