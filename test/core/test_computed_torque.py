"""Tests of the computed-torque feed-forward (rehab_robot/core/computed_torque.py)."""
import math

import numpy as np
import pytest

from rehab_robot.config import load_geometry
from rehab_robot.core.computed_torque import ComputedTorque, DriveModel
from rehab_robot.core.dh import home_q
from rehab_robot.core.errors import ConfigurationError
from rehab_robot.core.exo_dynamics import DEFAULT_DRIVES
from rehab_robot.core.dh import JOINT_NAMES
from rehab_robot.core.exo_model import ExoModel

MODEL = ExoModel.from_geometry(load_geometry())
Q = home_q()
Q[6] = -1.0


def test_at_rest_the_feedforward_is_exactly_zero():
    ct = ComputedTorque(MODEL.inverse_dynamics)
    np.testing.assert_allclose(ct.feedforward(Q, np.zeros(9), np.zeros(9)), 0.0, atol=0.0)


def test_acceleration_term_is_the_mass_matrix_plus_the_drives_armature():
    drives = DriveModel()
    ct = ComputedTorque(MODEL.inverse_dynamics, drives)
    a = np.linspace(-1.0, 1.0, 9)
    expected = MODEL.mass_matrix(Q) @ a + np.asarray(drives.armature) * a
    np.testing.assert_allclose(ct.feedforward(Q, np.zeros(9), a), expected, atol=1e-9)


def test_velocity_term_holds_coriolis_and_the_drives_friction():
    drives = DriveModel()
    ct = ComputedTorque(MODEL.inverse_dynamics, drives)
    v = np.full(9, 0.5)
    rigid = MODEL.inverse_dynamics(Q, v, np.zeros(9)) - MODEL.gravity_torque(Q)
    friction = np.asarray(drives.viscous) * v + np.asarray(drives.coulomb) * np.tanh(v / 0.02)
    np.testing.assert_allclose(ct.feedforward(Q, v, np.zeros(9)), rigid + friction,
                               atol=1e-9)


def test_nominal_drive_data_is_what_the_simulated_drives_are_built_from():
    d = DriveModel()
    for i, name in enumerate(JOINT_NAMES):
        sim = DEFAULT_DRIVES[name]
        assert (d.armature[i], d.viscous[i], d.coulomb[i], d.coulomb_velocity[i]) == \
            (sim.armature, sim.viscous, sim.coulomb, sim.coulomb_velocity)


@pytest.mark.parametrize('field, value', [('armature', (math.nan,) * 9), ('viscous', (1.0,) * 8),
                                          ('coulomb_velocity', (0.0,) * 9)])
def test_drive_model_rejects_bad_values(field, value):
    with pytest.raises(ConfigurationError, match=field):
        DriveModel(**{field: value})
