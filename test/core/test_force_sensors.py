"""Strain-gauge force sensors: calibration, tare, filter, saturation, τ = Jᵀ F, inverse model, bad input."""
import dataclasses

import numpy as np
import pytest

from rehab_robot import config
from rehab_robot.core.dh import dh_frames, home_q
from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.force_sensors import (
    SENSOR_NAMES, Calibration, ForceSensorArray, NotAtRest, SensorStatus, cuff_forces, default_sensors,
    force_to_raw, ideal_raw, interaction_torque, raw_to_force)

GEOMETRY = config.load_geometry()
MODEL = ExoModel.from_geometry(GEOMETRY)
SPECS = tuple(dataclasses.replace(s, calibration=Calibration(gain=g, offset=o))
              for s, g, o in zip(default_sensors(), (20.0, -25.0, 18.5, 22.0), (0.05, -0.12, 0.0, 0.3)))


def _flexed_q():
    q = home_q()
    q[4], q[5], q[6] = -0.4, 0.3, -1.2   # arm lowered a little, rotated, elbow flexed
    return q


def test_calibration_round_trips():
    force = np.array([12.0, -40.0, 0.0, 150.0])
    np.testing.assert_allclose(raw_to_force(SPECS, force_to_raw(SPECS, force)), force, rtol=1e-14)
    raw = np.array([0.05, -0.12, 0.0, 0.3])     # the offsets read zero force
    np.testing.assert_array_equal(raw_to_force(SPECS, raw), np.zeros(4))


def test_inverse_clips_at_the_amplifier_rail():
    raw = force_to_raw(SPECS, [1e4, -1e4, 0.0, 0.0])
    assert raw[0] == SPECS[0].rail and raw[1] == SPECS[1].rail   # gain < 0 flips the sign
    assert raw[2] == SPECS[2].calibration.offset


def test_tare_removes_the_offset_at_rest():
    rng = np.random.default_rng(1)
    rest_force = np.array([3.0, -5.0, 1.5, 8.0])     # cuff weight and strap preload
    block = np.array([force_to_raw(SPECS, rest_force + rng.normal(0, 0.3, 4)) for _ in range(250)])
    array = ForceSensorArray(SPECS)
    np.testing.assert_allclose(array.tare(block), rest_force, atol=0.1)
    assert array.tared
    out = [array.update(force_to_raw(SPECS, rest_force + np.array([10.0, 0, 0, 0]))) for _ in range(200)]
    np.testing.assert_allclose(out[-1].forces, [10.0, 0, 0, 0], atol=0.1)
    assert out[-1].ok


def test_tare_refuses_a_window_that_is_not_rest():
    array = ForceSensorArray(SPECS)
    moving = np.array([force_to_raw(SPECS, [20.0 * np.sin(0.05 * k), 0, 0, 0]) for k in range(250)])
    with pytest.raises(NotAtRest, match='upper_arm_flexion'):
        array.tare(moving)
    saturated = np.array([force_to_raw(SPECS, [0, 0, 0, 1e4])] * 10)
    with pytest.raises(NotAtRest, match='forearm_rotation'):
        array.tare(saturated)
    assert not array.tared


def test_filtered_step_reaches_the_force_within_the_filter_delay():
    array = ForceSensorArray(SPECS, sample_rate=500.0, cutoff=20.0)
    array.tare(np.array([force_to_raw(SPECS, np.zeros(4))] * 50))
    step = np.array([0.0, 0.0, 30.0, 0.0])
    y = np.array([array.update(force_to_raw(SPECS, step)).forces for _ in range(100)])
    t_half = np.argmax(y[:, 2] >= 15.0) / 500.0
    assert 0.005 < t_half < 0.020
    assert y[-1, 2] == pytest.approx(30.0, abs=1e-6)
    np.testing.assert_allclose(y[:, [0, 1, 3]], 0.0, atol=1e-12)   # no cross-talk between sensors


def test_saturation_and_overload_are_reported():
    array = ForceSensorArray(SPECS)
    raw = force_to_raw(SPECS, [0.0, 160.0, 0.0, 0.0])
    raw[0] = SPECS[0].rail                       # sensor 0 at the rail
    sample = array.update(raw)
    assert sample.status == (SensorStatus.SATURATED, SensorStatus.OVERLOAD, SensorStatus.OK, SensorStatus.OK)
    assert sample.trusted.tolist() == [False, True, True, True]
    assert not sample.ok
    near_rail = force_to_raw(SPECS, np.zeros(4))
    near_rail[3] = -0.99 * SPECS[3].rail
    assert array.update(near_rail).status[3] is SensorStatus.SATURATED


def test_interaction_torque_equals_virtual_work_of_the_cuff_forces():
    rng = np.random.default_rng(2)
    lo, hi = MODEL.limits()
    h = 1e-6
    for _ in range(10):
        q = rng.uniform(lo + 0.01, hi - 0.01)
        forces = rng.uniform(-50, 50, 4)
        tau = interaction_torque(MODEL, q, SPECS, forces)
        F = cuff_forces(MODEL, q, SPECS, forces)
        for _ in range(3):
            dq = rng.normal(size=9) * h
            work = sum(F[c] @ (MODEL.frame_position(q + dq, c) - MODEL.frame_position(q - dq, c)) / 2
                       for c in F)
            assert tau @ dq == pytest.approx(work, rel=1e-6, abs=1e-12)


def test_sensor_directions_mean_what_their_names_say_at_home():
    q = _flexed_q()
    q[4], q[5] = 0.0, 0.0
    F = dh_frames(GEOMETRY, q)
    up, right = np.array([0, 0, 1.0]), np.array([1.0, 0, 0])
    flex = cuff_forces(MODEL, q, SPECS, [1.0, 0, 0, 0])['upper_arm_cuff']
    abd = cuff_forces(MODEL, q, SPECS, [0, 1.0, 0, 0])['upper_arm_cuff']
    np.testing.assert_allclose(flex, up, atol=1e-12)
    np.testing.assert_allclose(abd, right, atol=1e-12)
    # forearm flexion: perpendicular to the forearm, in the arm plane, turning it toward the upper arm
    forearm = F['7'][:3, 3] - F['6'][:3, 3]
    elbow_flex = cuff_forces(MODEL, q, SPECS, [0, 0, 1.0, 0])['forearm_cuff']
    assert abs(elbow_flex @ forearm) < 1e-12
    upper_arm = F['6'][:3, 3] - F['4'][:3, 3]
    assert elbow_flex @ upper_arm < 0                             # toward the shoulder: flexing
    # flexion is a turn about −z6, i.e. q7 decreasing (joint7's range is negative)
    assert np.cross(forearm, elbow_flex) @ F['6'][:3, 2] < 0
    assert interaction_torque(MODEL, q, SPECS, [0, 0, 1.0, 0])[6] < 0
    # external rotation (right arm) turns the forearm about the upper arm u: its tip moves along u × f
    rot = cuff_forces(MODEL, q, SPECS, [0, 0, 0, 1.0])['forearm_cuff']
    external = np.cross(upper_arm, forearm)
    np.testing.assert_allclose(rot, external / np.linalg.norm(external), atol=1e-12)
    np.testing.assert_allclose(rot, right, atol=1e-12)


def test_untrusted_sensors_add_no_torque():
    q = _flexed_q()
    forces = np.array([10.0, -20.0, 30.0, 5.0])
    trusted = np.array([True, False, True, True])
    masked = forces * trusted
    np.testing.assert_allclose(interaction_torque(MODEL, q, SPECS, forces, trusted),
                               interaction_torque(MODEL, q, SPECS, masked), atol=1e-12)


def test_ideal_raw_inverts_the_pipeline():
    q = _flexed_q()
    applied = {'upper_arm_cuff': np.array([5.0, -12.0, 20.0]), 'forearm_cuff': np.array([-8.0, 3.0, 15.0])}
    forces = raw_to_force(SPECS, ideal_raw(MODEL, q, SPECS, applied))
    recovered = cuff_forces(MODEL, q, SPECS, forces)
    for cuff, F in applied.items():
        axis = MODEL.frame_pose(q, cuff)[:3, 2]           # the unmeasured axial component
        np.testing.assert_allclose(recovered[cuff], F - (F @ axis) * axis, atol=1e-12)


def test_ideal_raw_adds_the_rest_force():
    q = home_q()
    rest = np.array([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_allclose(raw_to_force(SPECS, ideal_raw(MODEL, q, SPECS, {}, tare=rest)), rest,
                               atol=1e-12)


@pytest.mark.parametrize('raw', [[0.0] * 3, [0.0] * 5, [[0.0] * 4], [np.nan, 0, 0, 0], [0, np.inf, 0, 0]])
def test_bad_raw_samples_raise_invalid_input(raw):
    array = ForceSensorArray(SPECS)
    with pytest.raises(InvalidInput):
        array.update(raw)


def test_bad_forces_and_frames_raise_invalid_input():
    q = home_q()
    with pytest.raises(InvalidInput):
        interaction_torque(MODEL, q, SPECS, [1.0, np.nan, 0, 0])
    with pytest.raises(InvalidInput):
        interaction_torque(MODEL, q[:8], SPECS, [1.0, 0, 0, 0])
    with pytest.raises(InvalidInput, match='handle'):
        ideal_raw(MODEL, q, SPECS, {'handle': np.zeros(3)})
    with pytest.raises(InvalidInput):
        ideal_raw(MODEL, q, SPECS, {'forearm_cuff': np.zeros(2)})


@pytest.mark.parametrize('gain', [0.0, np.nan, np.inf])
def test_bad_calibration_raises(gain):
    with pytest.raises(ConfigurationError):
        Calibration(gain=gain)


def test_bad_sensor_spec_raises():
    with pytest.raises(ConfigurationError, match='direction'):
        dataclasses.replace(SPECS[0], direction=(1.0, 1.0, 0.0))
    with pytest.raises(ConfigurationError, match='rated_force'):
        dataclasses.replace(SPECS[0], rated_force=np.nan)


def test_sensor_names_are_the_contract():
    assert ForceSensorArray().names == SENSOR_NAMES
