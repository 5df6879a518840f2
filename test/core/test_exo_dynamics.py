"""The exoskeleton's forward dynamics with drives (core/exo_dynamics.py)."""
import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from rehab_robot.core.dh import ExoGeometry, JOINT_NAMES, home_q
from rehab_robot.core.errors import ConfigurationError, InvalidInput
from rehab_robot.core.exo9_urdf import exo9_urdf
from rehab_robot.core.exo_dynamics import DEFAULT_DRIVES, ExoDynamics, ExoDynamicsParams, JointDrive

URDF = exo9_urdf(ExoGeometry())


def _robot(**params) -> ExoDynamics:
    return ExoDynamics.from_urdf(URDF, ExoDynamicsParams(**params))


def _inside_pose() -> np.ndarray:
    q = home_q()
    q[4], q[6] = 0.3, -1.2   # upper arm raised a little, elbow at right angles: inside every limit
    return q


def test_free_robot_without_friction_keeps_its_energy():
    robot = _robot(friction=False)
    robot.model.gravity = pin.Motion.Zero()   # no potential: energy is kinetic only, and no joint falls into a stop
    q, v = _inside_pose(), np.array([0.02, 0.4, -0.3, 0.3, 0.2, 0.5, -0.4, 0.6, -0.6])
    e0 = robot.energy(q, v)
    energies = []
    for _ in range(2000):
        robot.step(q, v, np.zeros(9))
        energies.append(robot.energy(q, v))
    assert np.all((q >= robot.lower) & (q <= robot.upper))   # the run never touched a stop
    drift = np.abs(np.array(energies) - e0) / e0
    assert drift.max() < 0.01             # bounded: symplectic Euler oscillates, it does not pump
    assert abs(energies[-1] - e0) / e0 < 0.01


def test_free_robot_under_gravity_keeps_kinetic_plus_potential_energy():
    robot = _robot(friction=False)
    q, v = _inside_pose(), np.zeros(9)
    e0 = robot.energy(q, v)
    for _ in range(250):   # 0.25 s: the column falls ~0.3 m, not yet into its stop
        robot.step(q, v, np.zeros(9))
    assert q[0] > robot.lower[0]
    assert robot.energy(q, v) - e0 == pytest.approx(0.0, abs=0.02 * robot.energy(q, np.abs(v)) + 1e-3)
    assert np.linalg.norm(v) > 1.0        # and it really moved


def test_friction_dissipates_energy():
    robot = _robot()
    robot.model.gravity = pin.Motion.Zero()
    q, v = _inside_pose(), np.array([0.02, 0.4, -0.3, 0.3, 0.2, 0.5, -0.4, 0.6, -0.6])
    energies = [robot.energy(q, v)]
    for _ in range(1500):
        robot.step(q, v, np.zeros(9))
        energies.append(robot.energy(q, v))
    assert np.all(np.diff(energies) <= 1e-12)   # never gains energy
    assert energies[-1] < 0.2 * energies[0]     # and takes most of it away in 1.5 s


def test_zero_torque_sags_under_gravity_into_the_stops_and_stays_there():
    robot = _robot()
    q, v = _inside_pose(), np.zeros(9)
    for _ in range(3000):
        robot.step(q, v, np.zeros(9))
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(v))
    assert q[0] == pytest.approx(robot.lower[0], abs=2e-3)      # the column sits on its lower stop
    assert q[0] < robot.lower[0]                                 # pressed slightly into it
    assert np.all(q >= robot.lower - 0.02) and np.all(q <= robot.upper + 0.02)
    assert np.abs(v).max() < 0.05                                # and has come to rest


def test_motor_torque_saturates_at_the_urdf_effort_limits():
    robot = _robot()
    effort = np.array([ExoGeometry().limits[n].effort for n in JOINT_NAMES])
    np.testing.assert_array_equal(robot.saturate(np.full(9, 1e6)), effort)
    np.testing.assert_array_equal(robot.saturate(np.full(9, -1e6)), -effort)
    small = 0.5 * effort
    np.testing.assert_array_equal(robot.saturate(small), small)


def test_friction_is_viscous_plus_smooth_coulomb_and_opposes_motion():
    robot = _robot()
    v = np.linspace(-1.0, 1.0, 9)
    tau = robot.friction_torque(v)
    assert np.all(tau * v <= 0.0)
    fast = robot.friction_torque(np.full(9, 5.0))   # far above v_s the Coulomb part is saturated
    expected = -np.array([DEFAULT_DRIVES[n].viscous * 5.0 + DEFAULT_DRIVES[n].coulomb for n in JOINT_NAMES])
    np.testing.assert_allclose(fast, expected, rtol=1e-9)
    np.testing.assert_array_equal(robot.friction_torque(np.zeros(9)), np.zeros(9))


def test_stops_act_only_beyond_the_limits_and_only_push_back():
    robot = _robot()
    q = _inside_pose()
    np.testing.assert_array_equal(robot.stop_torque(q, np.ones(9)), np.zeros(9))
    q[6] = robot.upper[6] + 0.01                      # elbow 0.01 rad beyond its upper limit
    moving_in = np.zeros(9)
    moving_in[6] = 1.0                                # still moving further in
    assert robot.stop_torque(q, moving_in)[6] < -robot.stop_stiffness[6] * 0.01
    leaving_fast = np.zeros(9)
    leaving_fast[6] = -100.0                          # leaving fast: the damper would pull, the stop does not
    assert robot.stop_torque(q, leaving_fast)[6] == 0.0


@pytest.mark.parametrize('command', [np.full(9, np.nan), np.r_[np.zeros(8), np.inf], np.zeros(8), np.zeros(10)])
def test_bad_command_raises_and_leaves_the_state_unchanged(command):
    robot = _robot()
    q, v = _inside_pose(), np.full(9, 0.1)
    q0, v0 = q.copy(), v.copy()
    with pytest.raises(InvalidInput):
        robot.step(q, v, command)
    np.testing.assert_array_equal(q, q0)
    np.testing.assert_array_equal(v, v0)


def test_friction_too_steep_for_the_step_is_refused():
    drives = dict(DEFAULT_DRIVES)
    drives['joint9'] = dataclasses.replace(drives['joint9'], coulomb=1.0, coulomb_velocity=1e-3)
    with pytest.raises(ConfigurationError, match='joint9'):
        ExoDynamicsParams(drives=drives)


def test_stop_frequency_beyond_the_stable_range_is_refused():
    with pytest.raises(ConfigurationError, match='stop_frequency'):
        ExoDynamicsParams(stop_frequency=2000.0)


def test_drive_values_out_of_range_are_refused():
    with pytest.raises(ConfigurationError, match='viscous'):
        JointDrive(armature=0.1, viscous=float('nan'), coulomb=0.1)
