"""Tests of the control core's composition (rehab_robot/core/controller.py)."""
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rehab_robot.core import control_defaults as defaults
from rehab_robot.core.controller import Controller, ControllerConfig, ControllerInputs, Status
from rehab_robot.core.dh import ExoGeometry, home_q
from rehab_robot.core.errors import InvalidInput
from rehab_robot.core.joint_range import JointRange
from rehab_robot.core.modes import Mode
from rehab_robot.core.safety import InputAges, ProtectiveStopActive, RearmRefused, StopReason

DT = defaults.CONTROL_PERIOD
N = 9
J5, J7 = 4, 6
EFFORT = np.asarray(defaults.EFFORT_LIMITS)
INERTIA = np.asarray(defaults.JOINT_INERTIA)
FRESH = InputAges(joint_state=0.002, interaction=0.002, targets=0.01, triggers=0.01)
MOVEMENTS = sorted(defaults.MOVEMENT_GATES)


def pose():
    q = home_q()
    q[J7] = -1.0
    return q


def inputs(q, *, qd=None, tau=None, targets=None, triggers=None, ages=FRESH, dt=DT, **extra):
    return ControllerInputs(q=q, qd=np.zeros(N) if qd is None else qd, interaction_torque=np.zeros(N) if tau is None else tau,
                            targets=targets, triggers=triggers or {}, ages=ages, dt=dt, **extra)


def pendulum_gravity(q):
    """A stub gravity model: every revolute joint a pendulum, the column a weight."""
    g = 0.3 * EFFORT * np.sin(q)
    g[0] = 100.0
    return g


class DoubleIntegrators:
    """9 decoupled joints J q'' = τ + τ_patient − g(q) (semi-implicit Euler)."""

    def __init__(self, q, gravity=pendulum_gravity):
        self.q, self.v, self.gravity = np.array(q, dtype=float), np.zeros(N), gravity

    def advance(self, torque, patient=0.0):
        self.v = self.v + DT * (torque + patient - self.gravity(self.q)) / INERTIA
        self.q = self.q + DT * self.v


def run(controller, plant, steps, *, targets=None, tau=None, triggers=None):
    outs = []
    for k in range(steps):
        target = targets(k * DT) if callable(targets) else targets
        patient = np.zeros(N) if tau is None else tau
        out = controller.step(inputs(plant.q, qd=plant.v, tau=patient, targets=target, triggers=triggers))
        plant.advance(out.torque, patient)
        outs.append(out)
    return outs


# --- safety of the output ---------------------------------------------------------------------------
finite = st.floats(-1e3, 1e3)
step_input = st.tuples(arrays(float, N, elements=finite), arrays(float, N, elements=finite),
                       arrays(float, N, elements=finite), st.sampled_from(list(Mode)),
                       st.dictionaries(st.sampled_from(MOVEMENTS), st.booleans()),
                       arrays(float, N, elements=st.floats(0.0, 1.0)))


@settings(max_examples=40, deadline=None)
@given(st.lists(step_input, min_size=1, max_size=15))
def test_torque_is_finite_and_within_effort_limits_for_any_finite_input(sequence):
    controller = Controller(gravity=pendulum_gravity)
    lower, upper = JointRange().allowed()
    for q, qd, tau, mode, triggers, where in sequence:
        if not controller.stopped:
            controller.request_mode(mode)
        targets = lower + where * (upper - lower)
        out = controller.step(inputs(q, qd=qd, tau=tau, targets=targets, triggers=triggers))
        assert np.all(np.isfinite(out.torque)) and np.all(np.abs(out.torque) <= EFFORT)


BAD_FIELDS = [
    ('q', np.full(N, np.nan)), ('q', np.zeros(8)), ('qd', np.array([np.inf] + [0.0] * 8)),
    ('interaction_torque', np.zeros(10)), ('targets', np.full(N, np.nan)), ('feedforward', np.full(N, np.nan)),
    ('force_magnitudes', [1.0, np.nan]), ('triggers', {'wave': True}), ('triggers', {'elbow_flexion': 1.0}),
    ('dt', 0.0), ('dt', math.nan), ('ages', InputAges(joint_state=math.nan, interaction=0.0)),
    ('robot_present', 'yes'),
]


@pytest.mark.parametrize('field, bad', BAD_FIELDS, ids=[f'{f}-{i}' for i, (f, _) in enumerate(BAD_FIELDS)])
def test_invalid_inputs_are_refused_and_change_nothing(field, bad):
    plant_a, plant_b = DoubleIntegrators(pose()), DoubleIntegrators(pose())
    a, b = Controller(gravity=pendulum_gravity), Controller(gravity=pendulum_gravity)
    for c in (a, b):
        c.request_mode(Mode.PASSIVE)
    target = pose() + 0.05
    run(a, plant_a, 50, targets=target)
    run(b, plant_b, 50, targets=target)
    good = inputs(plant_a.q, qd=plant_a.v, targets=target)
    with pytest.raises(InvalidInput):
        a.step(dataclasses.replace(good, **{field: bad}))
    assert not a.stopped
    assert np.array_equal(a.step(good).torque, b.step(good).torque)


def test_targets_outside_the_patient_rom_are_refused():
    controller = Controller(ControllerConfig(joint_range=JointRange(patient_rom={'joint7': (-1.5, -0.5)})))
    targets = pose()
    targets[J7] = -1.8  # inside the robot's limits, outside this patient's ROM
    with pytest.raises(InvalidInput, match='ROM'):
        controller.step(inputs(pose(), targets=targets))


def test_persistent_invalid_input_latches_a_stop():
    controller = Controller()
    controller.step(inputs(pose()))
    for _ in range(defaults.MAX_CONSECUTIVE_INVALID):
        with pytest.raises(InvalidInput):
            controller.step(inputs(np.full(N, np.nan)))
    fallback = controller.fallback_output()
    assert fallback.status is Status.STOPPED and fallback.stop.reason is StopReason.INVALID_INPUT


def test_fallback_output_is_gravity_compensation_at_the_last_valid_pose():
    controller = Controller(gravity=pendulum_gravity)
    controller.step(inputs(pose()))
    assert np.allclose(controller.fallback_output().torque, np.clip(pendulum_gravity(pose()), -EFFORT, EFFORT))


def test_a_faulty_gravity_model_is_an_invalid_input():
    controller = Controller(gravity=lambda q: np.full(N, np.nan))
    with pytest.raises(InvalidInput, match='gravity'):
        controller.step(inputs(pose()))


# --- protective stop ------------------------------------------------------------------------------
def test_stale_joint_state_stops_with_a_gravity_only_hold():
    controller = Controller(gravity=pendulum_gravity)
    controller.step(inputs(pose()))
    stale = InputAges(joint_state=0.5, interaction=0.0)
    out = controller.step(inputs(pose() + 0.1, qd=np.ones(N), ages=stale))
    assert out.status is Status.STOPPED and out.stop.reason is StopReason.STALE_JOINT_STATE
    assert np.allclose(out.torque, np.clip(pendulum_gravity(pose() + 0.1), -EFFORT, EFFORT))


def test_robot_lost_stops():
    controller = Controller()
    out = controller.step(inputs(pose(), robot_present=False))
    assert out.stop.reason is StopReason.ROBOT_LOST


def test_passive_mode_without_fresh_targets_stops():
    controller = Controller()
    controller.request_mode(Mode.PASSIVE)
    out = controller.step(inputs(pose(), targets=pose(), ages=InputAges(joint_state=0.0, interaction=0.0)))
    assert out.stop.reason is StopReason.STALE_TARGETS


def test_stop_latches_refuses_rearm_while_the_cause_persists_and_resumes_bumplessly_in_hold():
    controller = Controller(gravity=pendulum_gravity)
    plant = DoubleIntegrators(pose())
    run(controller, plant, 20)
    fast = np.zeros(N)
    fast[J5] = 2.0 * defaults.MAX_JOINT_SPEED[J5]
    out = controller.step(inputs(plant.q, qd=fast))
    assert out.status is Status.STOPPED and out.stop.reason is StopReason.JOINT_SPEED
    assert out.stop.error.joint == 'joint5' and out.stop.error.value == fast[J5]
    # the cause is gone, but the stop stays latched and refuses new modes
    outs = run(controller, plant, 200)
    assert all(o.status is Status.STOPPED and o.stop.reason is StopReason.JOINT_SPEED for o in outs)
    with pytest.raises(ProtectiveStopActive):
        controller.request_mode(Mode.PASSIVE)
    with pytest.raises(RearmRefused) as refused:
        controller.rearm(inputs(plant.q, qd=fast))
    assert refused.value.violations[0].reason is StopReason.JOINT_SPEED and controller.stopped
    last = outs[-1].torque
    controller.rearm(inputs(plant.q, qd=plant.v))
    assert not controller.stopped and controller.mode is Mode.HOLD
    resumed = controller.step(inputs(plant.q, qd=plant.v))
    assert resumed.status is Status.RUNNING
    assert np.all(np.abs(resumed.torque - last) <= 0.01 * EFFORT)


def test_operator_stop_latches():
    controller = Controller()
    controller.step(inputs(pose()))
    controller.stop('therapist pressed stop')
    assert controller.step(inputs(pose())).stop.reason is StopReason.OPERATOR


def test_a_blocked_joint_saturating_for_too_long_stops_on_torque():
    controller = Controller()
    controller.request_mode(Mode.PASSIVE)
    q = pose()
    targets = q.copy()
    targets[J5] += 0.5
    reasons = []
    for _ in range(int(3.0 / DT)):  # the joint does not move: blocked
        out = controller.step(inputs(q, targets=targets))
        if out.stop:
            reasons.append(out.stop.reason)
            break
    assert reasons == [StopReason.TORQUE]


def test_patient_pushing_the_elbow_past_its_rom_stops():
    controller = Controller(ControllerConfig(joint_range=JointRange(patient_rom={'joint7': (-1.5, -0.5)})))
    q = pose()
    controller.step(inputs(q))
    q[J7] = -1.55
    out = controller.step(inputs(q))
    assert out.stop.reason is StopReason.PATIENT_ROM


# --- behaviour in the modes -----------------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(st.lists(arrays(float, N, elements=st.floats(-0.1, 0.1)), min_size=1, max_size=10))
def test_untriggered_active_mode_target_does_not_drift_under_any_interaction_torque(fractions):
    taus = [f * np.asarray(defaults.MAX_INTERACTION_TORQUE) for f in fractions]
    controller = Controller(gravity=pendulum_gravity)
    plant = DoubleIntegrators(pose())
    controller.request_mode(Mode.ACTIVE)
    start = controller.step(inputs(plant.q, qd=plant.v)).setpoint
    for tau in taus:
        for out in run(controller, plant, 40, tau=tau, triggers={m: False for m in MOVEMENTS}):
            assert out.stop is None and np.array_equal(out.setpoint, start) and not out.tc.any()


def test_active_mode_follows_a_triggered_patient_and_holds_an_untriggered_one():
    tau = np.zeros(N)
    tau[J7] = -3.0  # the patient flexes the elbow
    moved = {}
    for triggered in (True, False):
        controller = Controller(gravity=pendulum_gravity)
        plant = DoubleIntegrators(pose())
        controller.request_mode(Mode.ACTIVE)
        outs = run(controller, plant, 1000, tau=tau, triggers={'elbow_flexion': triggered})
        assert all(o.mode is Mode.ACTIVE and o.stop is None for o in outs)
        moved[triggered] = plant.q[J7] - pose()[J7]
    assert moved[True] < -0.5          # 2 s of volitional flexion at the target rate limit
    assert abs(moved[False]) < 0.01    # the PID holds the untriggered elbow against the same torque


def test_passive_mode_tracks_the_ik_targets_on_decoupled_joints_with_gravity_compensation():
    controller = Controller(gravity=pendulum_gravity)
    plant = DoubleIntegrators(pose())
    controller.request_mode(Mode.PASSIVE)
    amp = np.array([0.02] + [0.1] * 8)
    outs = run(controller, plant, 3000, targets=lambda t: pose() + amp * np.sin(2 * np.pi * 0.1 * t))
    target_end = pose() + amp * np.sin(2 * np.pi * 0.1 * 2999 * DT)
    assert outs[-1].status is Status.RUNNING
    assert np.all(np.abs(plant.q - target_end) < 0.05 * amp)


def test_passive_mode_reaches_a_target_on_the_exoskeleton_rigid_body_model():
    from rehab_robot.core.exo_model import ExoModel
    model = ExoModel.from_geometry(ExoGeometry())
    model.model.armature[:] = 0.005  # actuators' reflected rotor inertia: the URDF has none
    model.model.armature[[7, 8]] = 0.02  # (and its wrist links alone weigh almost nothing)
    controller = Controller(gravity=model.gravity_torque)
    q, v = pose(), np.zeros(N)
    controller.request_mode(Mode.PASSIVE)
    targets = pose() + np.array([0.03, 0.1, -0.1, 0.1, -0.3, 0.2, -0.3, 0.2, 0.2])
    for _ in range(int(4.0 / DT)):
        out = controller.step(inputs(q, qd=v, targets=targets))
        assert out.stop is None
        v = v + DT * model.forward_dynamics(q, v, out.torque)
        q = q + DT * v
    assert np.all(np.abs(q - targets) < 2e-3)


# --- passive mode: trajectory through the stamped targets, computed-torque feed-forward -------------
def _passive_tracking_error(*, stamped: bool, dynamics) -> float:
    """Largest joint error [rad] tracking a 0.5 Hz cosine (starting at rest, after the mode switch's
    transition) handed over as 100 Hz targets."""
    from rehab_robot.core.computed_torque import DriveModel
    none = (0.0,) * N
    config = ControllerConfig(drives=DriveModel(armature=none, viscous=none, coulomb=none))
    controller = Controller(config, gravity=pendulum_gravity, dynamics=dynamics)
    q0 = pose()
    plant = DoubleIntegrators(q0)
    controller.request_mode(Mode.PASSIVE)
    wave = lambda t: q0 + 0.1 * (1 - math.cos(2 * math.pi * 0.5 * max(t - 0.2, 0.0))) * (np.arange(N) > 0)  # noqa: E731
    worst = 0.0
    for k in range(1500):
        t = k * DT
        t_target = math.floor(t / 0.01 + 1e-9) * 0.01
        extra = {'time': t, 'targets_time': t_target} if stamped else {}
        out = controller.step(inputs(plant.q, qd=plant.v, targets=wave(t_target), **extra))
        plant.advance(out.torque)
        if t > 1.0:
            worst = max(worst, float(np.abs(plant.q - wave(t))[1:].max()))
    return worst


def test_stamped_targets_with_feedforward_track_a_moving_target_far_better_than_the_staircase():
    rigid = lambda q, v, a: INERTIA * a + pendulum_gravity(q)  # noqa: E731 - the test plant's dynamics
    staircase = _passive_tracking_error(stamped=False, dynamics=None)
    smooth = _passive_tracking_error(stamped=True, dynamics=rigid)
    assert smooth < staircase / 5


def test_passive_mode_runs_the_faster_gains_and_hold_the_base_ones():
    from rehab_robot.core.pid import faster
    config = ControllerConfig(passive_bandwidth_factor=2.0)
    controller = Controller(config, gravity=pendulum_gravity)
    q = pose()
    controller.step(inputs(q, targets=q))
    assert controller.pid.gains == config.pid
    controller.request_mode(Mode.PASSIVE)
    controller.step(inputs(q, targets=q))
    assert controller.pid.gains == faster(config.pid, 2.0)
    controller.request_mode(Mode.HOLD)
    controller.step(inputs(q, targets=q))
    assert controller.pid.gains == config.pid


def test_targets_time_going_back_is_an_invalid_input():
    controller = Controller(gravity=pendulum_gravity)
    q = pose()
    controller.request_mode(Mode.PASSIVE)
    controller.step(inputs(q, targets=q, time=0.02, targets_time=0.02))
    with pytest.raises(InvalidInput, match='targets_time'):
        controller.step(inputs(q, targets=q, time=0.022, targets_time=0.01))
    with pytest.raises(InvalidInput, match='time'):
        controller.step(inputs(q, targets=q, time=math.nan, targets_time=0.02))
