"""The double compound pendulum against Pinocchio (crba, rnea, nonLinearEffects, generalized gravity)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from rehab_robot.core import arm2_dynamics as dyn
from rehab_robot.core.arm2_params import Arm2Params
from rehab_robot.core.arm2_urdf import arm2_urdf
from rehab_robot.core.errors import InvalidInput

URDF = Path(__file__).resolve().parents[2] / 'urdf' / 'arm2.urdf'
PARAMS = (Arm2Params(), Arm2Params(l1=0.25, l2=0.373, m1=1.95, m2=0.93),
          Arm2Params(l1=0.29, l2=0.15, m1=1.794, m2=1.354))


def _rod_inertia(mass: float, length: float, com: float) -> pin.Inertia:
    """A uniform rod hanging along −z from its proximal joint; ~0 inertia about its own axis."""
    i = mass * length ** 2 / 12
    return pin.Inertia(mass, np.array([0.0, 0.0, -com]), np.diag([i, i, 1e-12 * i]))


def _pinocchio_model_from_params(p: Arm2Params) -> pin.Model:
    """The arm built with Pinocchio's API: world → shoulder (RY) → upper arm → elbow (RY) → forearm."""
    model = pin.Model()
    shoulder = model.addJoint(0, pin.JointModelRY(), pin.SE3.Identity(), 'shoulder')
    model.appendBodyToJoint(shoulder, _rod_inertia(p.m1, p.l1, p.c1), pin.SE3.Identity())
    elbow = model.addJoint(shoulder, pin.JointModelRY(),
                           pin.SE3(np.eye(3), np.array([0.0, 0.0, -p.l1])), 'elbow')
    model.appendBodyToJoint(elbow, _rod_inertia(p.m2, p.l2, p.c2), pin.SE3.Identity())
    model.gravity.linear = np.array([0.0, 0.0, -p.gravity])
    return model


def _pinocchio_model(p: Arm2Params) -> pin.Model:
    """The model Pinocchio reads from urdf/arm2.urdf (default parameters) or from the same generator's
    URDF text for other parameter sets."""
    if p == Arm2Params():
        model = pin.buildModelFromUrdf(str(URDF))
    else:
        model = pin.buildModelFromXML(arm2_urdf(p))
    model.gravity.linear = np.array([0.0, 0.0, -p.gravity])
    return model


def _random_states(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield rng.uniform(-math.pi, math.pi, 2), rng.uniform(-5, 5, 2), rng.uniform(-20, 20, 2)


@pytest.mark.parametrize('params', PARAMS)
def test_mass_matrix_matches_pinocchio_crba(params):
    model = _pinocchio_model(params)
    data = model.createData()
    for q, _, _ in _random_states(50, 1):
        m_pin = pin.crba(model, data, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        np.testing.assert_allclose(dyn.mass_matrix(params, q), m_pin, rtol=0, atol=1e-9)


@pytest.mark.parametrize('params', PARAMS)
def test_gravity_torque_matches_pinocchio(params):
    model = _pinocchio_model(params)
    data = model.createData()
    for q, _, _ in _random_states(50, 2):
        np.testing.assert_allclose(dyn.gravity_torque(params, q),
                                   pin.computeGeneralizedGravity(model, data, q), rtol=0, atol=1e-9)


@pytest.mark.parametrize('params', PARAMS)
def test_bias_plus_gravity_matches_pinocchio_nonlinear_effects(params):
    model = _pinocchio_model(params)
    data = model.createData()
    for q, qd, _ in _random_states(50, 3):
        np.testing.assert_allclose(dyn.bias_torque(params, q, qd) + dyn.gravity_torque(params, q),
                                   pin.nonLinearEffects(model, data, q, qd), rtol=0, atol=1e-9)


@pytest.mark.parametrize('params', PARAMS)
def test_inverse_dynamics_matches_pinocchio_rnea(params):
    model = _pinocchio_model(params)
    data = model.createData()
    for q, qd, qdd in _random_states(50, 4):
        np.testing.assert_allclose(dyn.inverse_dynamics(params, q, qd, qdd),
                                   pin.rnea(model, data, q, qd, qdd), rtol=0, atol=1e-9)


@pytest.mark.parametrize('params', PARAMS)
def test_forward_dynamics_matches_pinocchio_aba(params):
    model = _pinocchio_model(params)
    data = model.createData()
    for q, qd, tau in _random_states(50, 5):
        np.testing.assert_allclose(dyn.forward_dynamics(params, q, qd, tau),
                                   pin.aba(model, data, q, qd, tau), rtol=1e-9, atol=1e-9)


def test_forward_dynamics_inverts_inverse_dynamics_with_damping():
    p, damping = Arm2Params(), (0.3, 0.1)
    for q, qd, qdd in _random_states(20, 6):
        tau = dyn.inverse_dynamics(p, q, qd, qdd, damping)
        np.testing.assert_allclose(dyn.forward_dynamics(p, q, qd, tau, damping), qdd, atol=1e-9)


def test_kinetic_energy_matches_pinocchio():
    p = Arm2Params()
    model = _pinocchio_model(p)
    data = model.createData()
    for q, qd, _ in _random_states(20, 7):
        assert dyn.kinetic_energy(p, q, qd) == pytest.approx(pin.computeKineticEnergy(model, data, q, qd),
                                                             abs=1e-9)


def test_potential_energy_is_zero_hanging_and_its_gradient_is_gravity_torque():
    p = Arm2Params()
    assert dyn.potential_energy(p, (0.0, 0.0)) == 0.0
    eps = 1e-6
    for q, _, _ in _random_states(20, 8):
        grad = [(dyn.potential_energy(p, q + eps * e) - dyn.potential_energy(p, q - eps * e)) / (2 * eps)
                for e in np.eye(2)]
        np.testing.assert_allclose(grad, dyn.gravity_torque(p, q), atol=1e-6)


def test_absolute_and_relative_angles_round_trip():
    q = np.array([0.4, 1.1])
    np.testing.assert_allclose(dyn.to_absolute(q), [0.4, 1.5])
    np.testing.assert_allclose(dyn.to_relative(dyn.to_absolute(q)), q)


@pytest.mark.parametrize('bad', [(math.nan, 0.0), (0.0, math.inf), (1.0,), (1.0, 2.0, 3.0), 'ab'])
def test_bad_joint_vectors_raise_invalid_input(bad):
    with pytest.raises(InvalidInput):
        dyn.mass_matrix(Arm2Params(), bad)


def test_negative_damping_is_rejected():
    with pytest.raises(InvalidInput, match='damping'):
        dyn.state_derivative_fn(Arm2Params(), (-0.1, 0.0))


@pytest.mark.parametrize('params', PARAMS)
def test_dynamics_match_a_pinocchio_model_built_without_urdf(params):
    """Independent of the URDF generator: the arm assembled with Pinocchio's API, axes along y (the
    mirror image of the URDF's x axes; the dynamics in q are the same)."""
    model = _pinocchio_model_from_params(params)
    data = model.createData()
    for q, qd, qdd in _random_states(20, 9):
        np.testing.assert_allclose(dyn.inverse_dynamics(params, q, qd, qdd),
                                   pin.rnea(model, data, q, qd, qdd), rtol=0, atol=1e-9)


def test_urdf_joints_are_shoulder_then_elbow():
    model = pin.buildModelFromUrdf(str(URDF))
    assert model.nq == 2 and list(model.names)[1:] == ['shoulder', 'elbow']
