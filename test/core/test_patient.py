"""The simulated patient's intent, impairments and muscle activation (core/patient.py)."""
import math

import numpy as np
import pinocchio as pin
import pytest

from rehab_robot.config import load_emg_muscles
from rehab_robot.core.emg_trigger import EmgMuscleMap, Movement
from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.human_arm_dynamics import HumanArmDynamics
from rehab_robot.core.patient import Intent, PatientModel, PatientParams, shoulder_moment
from rehab_robot.core.patient_profile import PatientProfile

PROFILE = PatientProfile()
MUSCLES = load_emg_muscles()
FORWARD = np.array([1.2, 0.1, 0.0, 1.3])   # arm raised forward, elbow bent


def _patient(q=FORWARD, **params):
    human = HumanArmDynamics(PROFILE)
    return PatientModel(PatientParams(**params), human, q, MUSCLES), human


def _activation(patient, human, tau, q=FORWARD):
    pin.computeJointJacobians(human.model, human.data, q)
    return dict(zip(MUSCLES.channels, patient.activation(np.asarray(tau, float), q)))


def test_relaxed_patient_makes_no_torque_and_its_muscles_are_silent():
    patient, human = _patient(intent=Intent.RELAXED)
    patient.set_target([0.0, 0.5, 1.0], [0.0, 0.7, 1.2])
    pin.computeJointJacobians(human.model, human.data, FORWARD)
    tau = patient.voluntary_torque(FORWARD, np.zeros(4)) + patient.involuntary_torque(0.3, np.ones(4))
    np.testing.assert_array_equal(tau, 0.0)
    np.testing.assert_array_equal(patient.activation(tau, FORWARD), 0.0)


def test_following_patient_brings_the_free_arm_to_the_target():
    patient, human = _patient(intent=Intent.FOLLOWING, strength=1.0)
    q_target = np.array([1.7, 0.4, 0.3, 0.8])
    _, E_t, W_t = human.joint_points(q_target)
    patient.set_target(E_t, W_t)
    q, v = FORWARD.copy(), np.zeros(4)
    start = np.linalg.norm(human.joint_points(q)[2] - W_t)
    for _ in range(2000):
        pin.computeJointJacobians(human.model, human.data, q)
        tau = patient.voluntary_torque(q, v) + human.passive_torque(q, v)
        v += 1e-3 * human.acceleration(q, v, tau)
        q += 1e-3 * v
    end = np.linalg.norm(human.joint_points(q)[2] - W_t)
    assert start > 0.1
    assert end < 0.15 * start           # holds the arm up against gravity and reaches the wrist target


def test_voluntary_torque_is_bounded_by_strength_times_max_torque():
    patient, human = _patient(intent=Intent.FOLLOWING, strength=0.3)
    patient.set_target([0.5, 1.5, 2.0], [1.0, 2.0, 2.5])    # far away: the PD asks for a lot
    pin.computeJointJacobians(human.model, human.data, FORWARD)
    tau = patient.voluntary_torque(FORWARD, np.zeros(4))
    limit = 0.3 * np.array(patient.params.max_torque)
    assert np.all(np.abs(tau) <= limit + 1e-12)
    assert np.any(np.isclose(np.abs(tau), limit))


def test_weaker_patient_pulls_less():
    taus = []
    for strength in (0.2, 0.8):
        patient, human = _patient(intent=Intent.FOLLOWING, strength=strength)
        _, E, W = human.joint_points(FORWARD)
        patient.set_target(E + [0.0, 0.0, 0.02], W + [0.0, 0.0, 0.03])
        pin.computeJointJacobians(human.model, human.data, FORWARD)
        taus.append(patient.voluntary_torque(FORWARD, np.zeros(4)))
    np.testing.assert_allclose(taus[0], taus[1] * 0.25)


def test_elbow_torques_activate_the_flexors_or_the_extensor():
    patient, human = _patient()
    flex = _activation(patient, human, [0.0, 0.0, 0.0, 20.0])
    assert flex['biceps'] > 0.3 and flex['brachioradialis'] > 0.3 and flex['triceps'] == 0.0
    ext = _activation(patient, human, [0.0, 0.0, 0.0, -20.0])
    assert ext['triceps'] > 0.3 and ext['biceps'] == 0.0
    assert max(v for k, v in ext.items() if k != 'triceps') == 0.0


def test_activation_grows_with_torque_and_saturates_at_one():
    patient, human = _patient()
    levels = [_activation(patient, human, [0.0, 0.0, 0.0, t])['biceps'] for t in (5.0, 20.0, 40.0, 500.0)]
    assert levels[0] < levels[1] < levels[2] < levels[3] == 1.0


def test_raising_the_arm_uses_the_deltoid_the_posture_calls_for():
    patient, human = _patient(q=np.zeros(4))
    hanging = np.array([0.0, 0.0, 0.0, 0.3])
    up_front = _activation(patient, human, [20.0, 0.0, 0.0, 0.0], hanging)
    assert up_front['deltoid_anterior'] > 0.2 and up_front['deltoid_middle'] == 0.0
    sideways = _activation(patient, human, [0.0, 20.0, 0.0, 0.0], hanging)   # abduction, arm down
    assert sideways['deltoid_middle'] > 0.2 and sideways['deltoid_posterior'] == 0.0
    forward = np.array([math.pi / 2, 0.0, 0.0, 0.3])
    outward = _activation(patient, human, [0.0, 20.0, 0.0, 0.0], forward)    # same joint, arm forward
    assert outward['deltoid_posterior'] > 0.2 and outward['deltoid_middle'] < 1e-9   # horizontal abduction


def test_shoulder_moment_solves_the_joint_axes_system():
    human = HumanArmDynamics(PROFILE)
    rng = np.random.default_rng(7)
    for _ in range(10):
        q, tau = rng.uniform(-1.0, 1.0, 4), rng.normal(size=4)
        pin.forwardKinematics(human.model, human.data, q)
        axes = np.column_stack([human.data.oMi[1].rotation @ [1, 0, 0], human.data.oMi[2].rotation @ [0, -1, 0],
                                human.data.oMi[3].rotation @ [0, 0, 1]])
        full = np.linalg.solve(axes.T, tau[:3])
        u = -axes[:, 2]
        np.testing.assert_allclose(shoulder_moment(q, tau), full - (full @ u) * u, atol=1e-12)


def test_spastic_reflex_resists_only_fast_stretch():
    patient, _ = _patient(spasticity=1.0)
    slow = patient.involuntary_torque(0.0, np.array([0.3, -0.3, 0.3, 0.4]))
    np.testing.assert_array_equal(slow, 0.0)
    fast = patient.involuntary_torque(0.0, np.array([2.0, -2.0, 2.0, 3.0]))
    assert fast[0] < 0.0 and fast[1] > 0.0 and fast[3] < 0.0       # opposes the motion
    assert fast[2] == 0.0                                           # not on the axial rotation
    assert fast[3] == pytest.approx(-2.0 * (3.0 - 0.5))


def test_tremor_is_a_five_hertz_torque_on_shoulder_and_elbow():
    patient, _ = _patient(tremor_amplitude=0.05)
    t = np.arange(0.0, 1.0, 1e-3)
    elbow = np.array([patient.involuntary_torque(ti, np.zeros(4))[3] for ti in t])
    spectrum = np.abs(np.fft.rfft(elbow))
    assert np.fft.rfftfreq(len(t), 1e-3)[spectrum.argmax()] == pytest.approx(5.0)
    assert 0.1 < elbow.max() < 20.0
    assert patient.involuntary_torque(0.1, np.zeros(4))[2] == 0.0


def test_bad_target_is_refused():
    patient, _ = _patient(intent=Intent.FOLLOWING)
    with pytest.raises(InvalidInput):
        patient.set_target([0.0, float('nan'), 1.0], [0.0, 0.5, 1.0])
    with pytest.raises(InvalidInput):
        patient.set_target([0.0, 1.0], [0.0, 0.5, 1.0])


def test_a_movement_the_model_cannot_perform_is_refused():
    odd = EmgMuscleMap(channels=('biceps',), movements=(Movement(name='wrist_flexion', channels=('biceps',)),))
    with pytest.raises(ConfigurationError, match='wrist_flexion'):
        PatientModel(PatientParams(), HumanArmDynamics(PROFILE), FORWARD, odd)


@pytest.mark.parametrize('field, value', [('strength', 1.5), ('spasticity', float('nan')), ('max_torque', (1.0, 2.0))])
def test_patient_parameters_out_of_range_are_refused(field, value):
    with pytest.raises(ConfigurationError):
        PatientParams(**{field: value})


def test_profile_sets_strength_spasticity_and_tremor():
    profile = PatientProfile(strength=0.4, spasticity=0.2, tremor_amplitude=0.03)
    params = PatientParams.from_profile(profile)
    assert (params.intent, params.strength, params.spasticity, params.tremor_amplitude) == \
        (Intent.FOLLOWING, 0.4, 0.2, 0.03)
