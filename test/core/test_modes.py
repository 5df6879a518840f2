"""Tests of the passive/active mode switch (rehab_robot/core/modes.py)."""
import numpy as np
import pytest

from rehab_robot.core import control_defaults as defaults
from rehab_robot.core.dh import home_q
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.modes import Mode, ModeSwitch
from rehab_robot.core.pid import JointPid, PidGains

DT = defaults.CONTROL_PERIOD
N = 9
J7 = 6
SPEED = np.asarray(defaults.TRANSITION_SPEED)


def pose():
    q = home_q()
    q[6] = -1.0
    return q


def started(q=None):
    switch = ModeSwitch()
    switch.reset(pose() if q is None else q)
    return switch


def test_starts_in_hold_at_the_measured_pose():
    q = pose()
    switch = started(q)
    out = switch.step(q=q + 0.01, targets=None, interaction_torque=np.zeros(N), triggers={}, dt=DT)
    assert switch.mode is Mode.HOLD and np.array_equal(out, q)


def test_passive_mode_reaches_the_ik_targets_exactly_at_bounded_speed():
    q = pose()
    switch = started(q)
    targets = q + np.array([0.05] + [0.1] * 8)
    switch.request(Mode.PASSIVE)
    previous = q
    for _ in range(1000):
        out = switch.step(q=q, targets=targets, interaction_torque=np.zeros(N), triggers={}, dt=DT)
        assert np.all(np.abs(out - previous) <= SPEED * DT + 1e-15)
        previous = out
    assert not switch.transitioning and np.array_equal(out, targets)
    moved = targets + 0.001
    assert np.array_equal(switch.step(q=q, targets=moved, interaction_torque=np.zeros(N), triggers={}, dt=DT), moved)


def test_active_mode_starts_from_the_setpoint_in_force_and_holds_without_triggers():
    q = pose()
    switch = started(q)
    switch.request(Mode.PASSIVE)
    targets = q.copy()
    for _ in range(10):
        before = switch.step(q=q, targets=targets, interaction_torque=np.zeros(N), triggers={}, dt=DT)
    switch.request(Mode.ACTIVE)
    tau = np.full(N, 3.0)
    for _ in range(500):
        out = switch.step(q=q + 0.02, targets=None, interaction_torque=tau, triggers={}, dt=DT)
        assert np.array_equal(out, before)
    assert switch.mode is Mode.ACTIVE


def test_active_mode_follows_the_patient_when_triggered():
    q = pose()
    switch = started(q)
    switch.request(Mode.ACTIVE)
    tau = np.zeros(N)
    tau[J7] = -2.0
    out = q
    for _ in range(50):
        out = switch.step(q=out, targets=None, interaction_torque=tau, triggers={'elbow_flexion': True}, dt=DT)
    assert out[J7] < q[J7] and np.array_equal(np.delete(out, J7), np.delete(q, J7))


def test_hold_keeps_the_pose_measured_when_it_was_requested():
    q = pose()
    switch = started(q)
    switch.request(Mode.PASSIVE)
    targets = q + 0.05
    for _ in range(300):
        switch.step(q=q, targets=targets, interaction_torque=np.zeros(N), triggers={}, dt=DT)
    here = q + 0.02
    switch.request(Mode.HOLD)
    for _ in range(300):
        out = switch.step(q=here, targets=targets, interaction_torque=np.zeros(N), triggers={}, dt=DT)
    assert np.allclose(out, here)


def test_bad_requests_and_missing_targets_are_refused_without_switching():
    switch = started()
    with pytest.raises(InvalidInput, match='mode'):
        switch.request('passive')
    switch.request(Mode.PASSIVE)
    with pytest.raises(InvalidInput, match='targets'):
        switch.step(q=pose(), targets=None, interaction_torque=np.zeros(N), triggers={}, dt=DT)
    assert switch.mode is Mode.HOLD
    bad = np.zeros(N)
    bad[0] = np.nan
    with pytest.raises(InvalidInput, match='interaction_torque'):
        switch.step(q=pose(), targets=pose(), interaction_torque=bad, triggers={}, dt=DT)
    assert switch.mode is Mode.HOLD


def _closed_loop_torque_steps(schedule, steps):
    """Double-integrator joints under PID + mode switch: |Δτ| per step, and the gap between the
    setpoint and the new mode's target at each switch."""
    inertia = np.asarray(defaults.JOINT_INERTIA)
    q = pose()
    v = np.zeros(N)
    switch = started(q)
    switch.request(Mode.PASSIVE)
    pid = JointPid()
    pid.reset(q)
    torques = []
    gaps = {}
    tau_patient = np.zeros(N)
    tau_patient[J7] = -3.0  # the patient pushes the elbow into flexion
    for k in range(steps):
        t = k * DT
        targets = pose() + np.array([0.0] + [0.15 * np.sin(0.5 * t)] * 8) * (k > 0)
        if k in schedule:
            gaps[k] = np.abs(targets - switch.setpoint)
            switch.request(schedule[k])
        setpoint = switch.step(q=q, targets=targets, interaction_torque=tau_patient,
                               triggers={'elbow_flexion': True, 'shoulder_flexion': True}, dt=DT)
        u = pid.step(setpoint, q, DT, velocity=v).torque
        torques.append(u)
        v = v + DT * (u + tau_patient) / inertia
        q = q + DT * v
    return np.abs(np.diff(np.array(torques), axis=0)), gaps


def test_torque_command_stays_continuous_across_switches_in_both_directions():
    schedule = {1000: Mode.ACTIVE, 2500: Mode.PASSIVE, 4000: Mode.HOLD}
    steps, gaps = _closed_loop_torque_steps(schedule, 5000)
    steady = steps[500:1000].max(axis=0)                       # passive tracking before any switch
    kp = np.asarray(PidGains().kp)
    bound = steady + 2.0 * kp * SPEED * DT                     # what one rate-limited setpoint step adds
    for k in schedule:
        window = steps[k - 1:k + 400].max(axis=0)
        assert np.all(window <= bound), (k, window, bound)
    # Without the ramp, jumping back to the IK target after active mode would have stepped the
    # torque by K_p·gap: far above the bound, so the test can tell a jump from a ramp.
    assert np.any(kp * gaps[2500] > 5 * bound)
