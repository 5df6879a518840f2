"""Tests of the safe hold commanded during a protective stop (rehab_robot/core/safe_hold.py)."""
import numpy as np

from rehab_robot.core.dh import home_q
from rehab_robot.core.safe_hold import HoldConfig, hold_torque

N = 9


def pose():
    q = home_q()
    q[6] = -1.0
    return q


def test_hold_carries_gravity_damps_motion_and_stays_within_its_limits():
    cfg = HoldConfig()
    q = pose()
    g = np.linspace(-5, 5, N)
    assert np.allclose(hold_torque(cfg, hold_pose=q, q=q, qd=np.zeros(N), gravity=g), g)
    qd = np.full(N, 0.5)
    assert np.all(hold_torque(cfg, hold_pose=q, q=q, qd=qd, gravity=np.zeros(N)) < 0)
    far = hold_torque(cfg, hold_pose=q + 10.0, q=q, qd=-10 * np.ones(N), gravity=np.zeros(N))
    assert np.allclose(far, cfg.torque_limit)
    huge_g = 10 * np.asarray(cfg.effort_limit)
    assert np.allclose(hold_torque(cfg, hold_pose=q, q=q, qd=np.zeros(N), gravity=huge_g), cfg.effort_limit)


def test_blind_hold_is_gravity_compensation_only():
    q = pose()
    g = np.linspace(-5, 5, N)
    torque = hold_torque(HoldConfig(), hold_pose=q + 0.3, q=q, qd=np.ones(N), gravity=g, feedback=False)
    assert np.allclose(torque, g)


def test_the_hold_feedback_goes_through_the_coupling_before_its_limit():
    cfg = HoldConfig()
    q, hold = home_q(), home_q() + 0.01
    qd, g = np.full(9, 0.02), np.zeros(9)
    c = np.eye(9) + 0.2 * np.ones((9, 9))
    pd = np.asarray(cfg.stiffness) * (hold - q) - np.asarray(cfg.damping) * qd
    expected = np.clip(np.clip(c @ pd, -np.asarray(cfg.torque_limit), cfg.torque_limit), -np.asarray(cfg.effort_limit),
                       cfg.effort_limit)
    got = hold_torque(cfg, hold_pose=hold, q=q, qd=qd, gravity=g, coupling=c)
    np.testing.assert_allclose(got, expected)
    assert not np.allclose(got, hold_torque(cfg, hold_pose=hold, q=q, qd=qd, gravity=g))
