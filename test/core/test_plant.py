"""The whole simulated hardware (core/plant.py)."""
import numpy as np
import pytest

from rehab_robot.config import load_emg_muscles, load_geometry, load_patient
from rehab_robot.core import circle_task, human_arm
from rehab_robot.core.cuffs import CUFF_NAMES
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.force_sensors import ideal_raw
from rehab_robot.core.ik import IkSolver
from rehab_robot.core.patient import Intent, PatientParams
from rehab_robot.core.plant import EmgParams, Plant, PlantParams, SensorParams, circle_start_pose

GEOMETRY, PROFILE, MUSCLES = load_geometry(), load_patient(), load_emg_muscles()
QUIET = SensorParams(velocity_noise=0.0, bridge_noise=0.0, bridge_offset=0.0)


def _plant(intent=Intent.RELAXED, strength=0.8, sensors=None, seed=0, **patient):
    params = PlantParams(patient=PatientParams(intent=intent, strength=strength, **patient),
                         sensors=sensors or SensorParams(), seed=seed)
    return Plant(GEOMETRY, PROFILE, MUSCLES, params)


def _circle_pose(t):
    S, E, W = circle_task.arm_poses(circle_task.CircleTask(), human_arm.HumanArm.from_patient(PROFILE), [0.0, t])
    return S[-1], E[-1], W[-1]


def _run(plant, steps, controller):
    return [plant.step(controller(plant)) for _ in range(steps)]


def _gravity_compensation(plant):   # "transparent": the robot carries its own weight, nothing else
    return plant.robot.gravity_torque(plant.q_robot)


def test_starts_at_the_circle_pose_with_the_robot_at_its_ik_solution():
    plant = _plant()
    S, E, W = circle_start_pose(PROFILE)
    for got, want in zip(plant.human_pose(), (S, E, W)):
        np.testing.assert_allclose(got, want, atol=1e-12)
    ik = IkSolver.for_patient(GEOMETRY, PROFILE)
    np.testing.assert_allclose(plant.q_robot, ik.solve(tuple(S), tuple(E), tuple(W)))
    sample = plant.step(np.zeros(9))
    np.testing.assert_allclose(sample.cuff_force, 0.0, atol=1e-9)   # the straps start relaxed
    assert sample.t == 0.0 and plant.t == pytest.approx(1e-3)


def test_same_seed_gives_bit_identical_outputs_and_another_seed_does_not():
    def run(seed):
        plant = _plant(Intent.FOLLOWING, seed=seed, tremor_amplitude=0.02)
        _, E, W = _circle_pose(1.5)
        plant.set_patient_target(E, W)
        return _run(plant, 300, _gravity_compensation)
    a, b, c = run(3), run(3), run(4)
    for field in ('q', 'v', 'bridge', 'emg', 'wrist', 'cuff_force', 'activation'):
        assert all(np.array_equal(getattr(x, field), getattr(y, field)) for x, y in zip(a, b)), field
    assert not all(np.array_equal(x.v, y.v) for x, y in zip(a, c))
    assert not all(np.array_equal(x.emg, y.emg) for x, y in zip(a, c))


@pytest.mark.parametrize('command', [np.full(9, np.nan), np.zeros(8), [0.0] * 10, np.r_[np.zeros(8), -np.inf]])
def test_bad_torque_command_raises_and_changes_nothing(command):
    plant = _plant()
    plant.step(np.ones(9))
    before = (plant.q_robot.copy(), plant.v_robot.copy(), plant.q_human.copy(), plant.v_human.copy(), plant.t)
    with pytest.raises(InvalidInput):
        plant.step(command)
    after = (plant.q_robot, plant.v_robot, plant.q_human, plant.v_human, plant.t)
    for x, y in zip(before, after):
        np.testing.assert_array_equal(x, y)


def test_zero_torque_is_safe_the_arm_sags_into_the_stops_and_nothing_explodes():
    plant = _plant()
    samples = _run(plant, 3000, lambda p: np.zeros(9))
    lower, upper = plant.robot.lower, plant.robot.upper
    assert all(np.all(np.isfinite(s.q)) and np.all(np.isfinite(s.cuff_force)) for s in samples)
    assert plant.q_robot[0] < samples[0].q[0] - 0.2               # the column sank
    assert plant.human_pose()[1][2] < samples[0].elbow[2]         # and the arm with it
    assert np.all(plant.q_robot > lower - 0.02) and np.all(plant.q_robot < upper + 0.02)
    assert np.abs(plant.v_robot).max() < 0.5                      # settling, not flailing
    # The unbraked column drops and the straps swing the robot round the arm (joint 6 peaks at
    # ~13 rad/s): violent, but physical and bounded — a numerical blow-up would be orders beyond.
    assert max(np.abs(s.v).max() for s in samples) < 30.0


def test_relaxed_patient_is_carried_along_when_the_robot_is_driven():
    plant = _plant(Intent.RELAXED)
    S, E, W = _circle_pose(4.0)   # half way round the circle: the wrist 24 cm lower
    target = np.array(IkSolver.for_patient(GEOMETRY, PROFILE).solve(tuple(S), tuple(E), tuple(W)))
    kp = np.array([8000.0, 800.0, 800.0, 800.0, 1500.0, 500.0, 500.0, 10.0, 10.0])
    kd = 2.0 * np.sqrt(kp * np.array([12.0, 4.0, 2.0, 1.0, 0.7, 0.2, 0.2, 0.01, 0.01]))
    start = np.linalg.norm(plant.human_pose()[2] - W)

    def pd(p):
        return p.robot.gravity_torque(p.q_robot) + kp * (target - p.q_robot) - kd * p.v_robot
    _run(plant, 3000, pd)
    _, E_now, W_now = plant.human_pose()
    assert start > 0.2
    # the passive arm went where the robot took it, sagging by its weight in the soft straps
    # (~20 N per strap at 2 kN/m: 1 cm at the cuffs, ~3 cm at the elbow)
    assert np.linalg.norm(W_now - W) < 0.05
    assert np.linalg.norm(E_now - E) < 0.05


def test_following_patient_moves_the_robot_under_transparent_control():
    plant = _plant(Intent.FOLLOWING, strength=1.0)
    S, E, W = _circle_pose(3.0)   # a quarter of the circle on
    plant.set_patient_target(E, W)
    q0 = plant.q_robot.copy()
    start = np.linalg.norm(plant.human_pose()[2] - W)
    samples = _run(plant, 3000, _gravity_compensation)
    end = np.linalg.norm(plant.human_pose()[2] - W)
    assert start > 0.1
    assert end < 0.35 * start                                     # the patient drags the robot along
    assert np.linalg.norm(plant.q_robot[1:7] - q0[1:7]) > 0.1      # the robot's joints really moved
    assert max(np.linalg.norm(s.cuff_force[1]) for s in samples) > 1.0   # through the straps
    assert max(s.activation.max() for s in samples) > 0.02


def test_relaxed_emg_is_at_the_noise_floor_and_rises_with_activation():
    emg = EmgParams()
    relaxed = _plant(Intent.RELAXED)
    blocks = [s.emg for s in _run(relaxed, 2000, _gravity_compensation)]
    assert sum(len(b) for b in blocks) == 4000                    # 2 samples per step, in 10 ms blocks
    assert {len(b) for b in blocks} == {0, 20}
    rest = np.sqrt(np.mean(np.concatenate(blocks) ** 2, axis=0))
    np.testing.assert_allclose(rest, emg.rest_rms, rtol=0.15)

    active = _plant(Intent.FOLLOWING, strength=1.0)
    S, E, W = _circle_pose(4.0)
    active.set_patient_target(E, W)
    samples = _run(active, 2000, lambda p: np.zeros(9))           # the robot does not help: the patient works
    x = np.concatenate([s.emg for s in samples])
    a = np.repeat(np.array([s.activation for s in samples]), 2, axis=0)
    rms = np.sqrt(np.mean(x ** 2, axis=0))
    expected = np.sqrt(np.mean(emg.rest_rms ** 2 + (a * emg.max_rms) ** 2, axis=0))
    busy = a.mean(axis=0) > 0.05
    assert busy.any()
    assert np.all(rms[busy] > 3.0 * emg.rest_rms)
    np.testing.assert_allclose(rms[busy], expected[busy], rtol=0.25)


def test_bridge_signals_are_the_ideal_signals_of_the_cuff_forces():
    plant = _plant(sensors=QUIET)
    exo = ExoModel.from_geometry(GEOMETRY)
    specs = plant.params.force_sensors
    push = np.zeros(9)
    push[4], push[6] = -15.0, 8.0                                 # the robot lifts the arm and bends the elbow
    samples = _run(plant, 300, lambda p: p.robot.gravity_torque(p.q_robot) + push)
    loaded = [s for s in samples if np.linalg.norm(s.cuff_force) > 5.0]
    assert loaded
    for s in loaded[::20]:
        # cuff_force is the human's force on each cuff, what ideal_raw takes; the encoder q is within a
        # count of the true one, so the cuff frames (and the projections) barely differ
        forces = {frame: s.cuff_force[CUFF_NAMES.index(name)]
                  for name, frame in (('upper_arm', 'upper_arm_cuff'), ('forearm', 'forearm_cuff'))}
        np.testing.assert_allclose(s.bridge, ideal_raw(exo, s.q, specs, forces), atol=2e-3)
    assert max(np.abs(s.bridge).max() for s in loaded) > 0.2      # volts: several newtons


def test_encoders_are_quantised_to_the_counts_per_revolution():
    plant = _plant(sensors=SensorParams(counts_per_rev=4096))
    samples = _run(plant, 50, _gravity_compensation)
    step = 2 * np.pi / 4096
    for s in samples:
        np.testing.assert_allclose(s.q[1:] / step, np.round(s.q[1:] / step), atol=1e-6)
    assert np.all(np.abs(samples[-1].q - plant.q_robot) < step)   # within a count of the truth (joint 1 finer)


def test_bridges_carry_seeded_offsets_and_noise_by_default():
    a, b = _plant(seed=1), _plant(seed=1)
    x, y = a.step(np.zeros(9)), b.step(np.zeros(9))
    np.testing.assert_array_equal(x.bridge, y.bridge)
    assert np.abs(x.bridge).max() > 0.0                           # the straps are relaxed, the bridges are not zero
    quiet = _plant(seed=1, sensors=QUIET).step(np.zeros(9))
    np.testing.assert_allclose(quiet.bridge, 0.0, atol=1e-9)     # without them the relaxed bridges read zero


def test_engaged_brakes_hold_the_robot_whatever_the_torque_while_the_arm_still_moves():
    plant = _plant()
    plant.brakes_engaged = True
    q0 = plant.q_robot.copy()
    human0 = plant.q_human.copy()
    _run(plant, 1000, lambda p: np.full(9, 3.0))
    np.testing.assert_array_equal(plant.q_robot, q0)
    assert np.all(plant.v_robot == 0.0)
    assert not np.array_equal(plant.q_human, human0)   # the relaxed arm settles in the straps
    plant.brakes_engaged = False
    _run(plant, 10, lambda p: np.zeros(9))
    assert not np.array_equal(plant.q_robot, q0)        # released: gravity acts again
