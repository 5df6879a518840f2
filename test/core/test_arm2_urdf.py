"""The 2-DOF arm URDF: FK matches eqs. 3.1-3.4, inertias match Arm2Params, gravity torque."""
import numpy as np
import pinocchio as pin
import pytest

from rehab_robot.core.arm2_params import Arm2Params
from rehab_robot.core.arm2_urdf import arm2_urdf

PARAMS = Arm2Params(l1=0.28, l2=0.33, m1=1.9, m2=1.0)


def _model(params=PARAMS):
    model = pin.buildModelFromXML(arm2_urdf(params))
    return model, model.createData()


def test_elbow_and_wrist_follow_the_paper_with_absolute_theta2():
    model, data = _model()
    rng = np.random.default_rng(5)
    l1, l2 = PARAMS.l1, PARAMS.l2
    for _ in range(200):
        th1, th2 = rng.uniform(-2.5, 2.5, size=2)          # paper angles, from the vertical
        pin.framesForwardKinematics(model, data, np.array([th1, th2 - th1]))
        elbow = data.oMf[model.getFrameId('forearm')].translation
        wrist = data.oMf[model.getFrameId('wrist')].translation
        np.testing.assert_allclose(elbow, [0.0, l1 * np.sin(th1), -l1 * np.cos(th1)], atol=1e-12)
        np.testing.assert_allclose(wrist, [0.0, l1 * np.sin(th1) + l2 * np.sin(th2),
                                           -l1 * np.cos(th1) - l2 * np.cos(th2)], atol=1e-12)


def test_segments_hang_down_at_zero():
    model, data = _model()
    pin.framesForwardKinematics(model, data, np.zeros(2))
    np.testing.assert_allclose(data.oMf[model.getFrameId('wrist')].translation,
                               [0, 0, -(PARAMS.l1 + PARAMS.l2)], atol=1e-15)


def test_inertias_are_uniform_rods_about_the_joint_axis():
    model, _ = _model()
    for joint, (m, c, i) in {1: (PARAMS.m1, PARAMS.c1, PARAMS.i1), 2: (PARAMS.m2, PARAMS.c2, PARAMS.i2)}.items():
        inertia = model.inertias[joint]
        assert inertia.mass == pytest.approx(m, rel=1e-15)
        np.testing.assert_allclose(inertia.lever, [0, 0, -c], atol=1e-15)
        assert inertia.inertia[0, 0] == pytest.approx(i, rel=1e-12)
        assert np.all(np.linalg.eigvalsh(inertia.inertia) > 0)


def test_gravity_torque_is_the_compound_pendulum_one():
    model, data = _model()
    g = PARAMS.gravity
    rng = np.random.default_rng(6)
    for _ in range(50):
        th1, th2 = rng.uniform(-2.5, 2.5, size=2)
        tau = pin.computeGeneralizedGravity(model, data, np.array([th1, th2 - th1]))
        # holding torques: d/dθ of the potential energy V = -g(m1 c1 cosθ1 + m2 (l1 cosθ1 + c2 cosθ2))
        tau_elbow = PARAMS.m2 * g * PARAMS.c2 * np.sin(th2)
        tau_shoulder = (PARAMS.m1 * PARAMS.c1 + PARAMS.m2 * PARAMS.l1) * g * np.sin(th1) + tau_elbow
        np.testing.assert_allclose(tau, [tau_shoulder, tau_elbow], atol=1e-12)
