"""Tests of rehab_robot.core.ik. The arbiter is forward kinematics: Pinocchio on the exoskeleton URDF
(urdf/exo9.urdf for the default geometry, the same generator's URDF for patient-fitted ones) must put
O4, O6, O7 where eqs. 2-3 say, with the robot's upper arm, forearm and elbow axis where the human's are.
"""
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from rehab_robot.config import geometry_for_patient, load_geometry, urdf_path
from rehab_robot.core import human_arm
from rehab_robot.core.circle_task import CircleTask, arm_poses
from rehab_robot.core.dh import JOINT_NAMES, JointLimit
from rehab_robot.core.errors import InvalidInput, UnreachablePose
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.ik import (ElbowExtended, IkOptions, IkSolver, IkStatus, JointLimitExceeded,
                                 NonFiniteArmPose, PlanarBranch, PlanarOutOfReach, SegmentLengthMismatch,
                                 UpperArmVertical, wrap)
from rehab_robot.core.patient_profile import PatientProfile

FRAMES = ('shoulder_pivot', 'elbow_pivot', 'wrist_pivot', 'dh5', 'dh6', 'dh7', 'dh2')
DEFAULT_PATIENT = PatientProfile()


def _angle(a, b):
    """Angle [rad] between the rows of a and b (N×3), accurate near 0."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum('ij,ij->i', a, b))


def _unit(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _expected(geometry, S, E, W):
    """Eqs. 1-3: the pivots and directions the FK must reproduce."""
    u, f = _unit(E - S), _unit(W - E)
    n = _unit(np.cross(W - E, S - E))          # eq. 1
    O6 = E + geometry.l_hr * n                 # eq. 2
    O4 = O6 + geometry.d6 * _unit(S - E)       # eq. 3
    return dict(O4=O4, O6=O6, O7=O6 + geometry.a7 * f, u=u, f=f, n=n)


def _fk(model, q):
    out = {name: np.empty((len(q), 4, 4)) for name in FRAMES}
    for i, qi in enumerate(q):
        for name, T in model.frame_poses(qi, FRAMES).items():
            out[name][i] = T
    return out


def _model_for(geometry):
    if geometry == load_geometry():
        return ExoModel(Path(urdf_path()).read_text())   # the committed URDF itself
    return ExoModel.from_geometry(geometry)


def _assert_fk_matches(geometry, S, E, W, q):
    fk, exp = _fk(_model_for(geometry), q), _expected(geometry, S, E, W)
    for frame, key in (('shoulder_pivot', 'O4'), ('elbow_pivot', 'O6'), ('wrist_pivot', 'O7')):
        assert np.abs(fk[frame][:, :3, 3] - exp[key]).max() <= 1e-9, frame
    assert _angle(fk['dh5'][:, :3, 2], exp['u']).max() <= 1e-9      # robot upper arm ∥ human's
    assert _angle(fk['dh7'][:, :3, 0], exp['f']).max() <= 1e-9      # robot forearm ∥ human's
    assert _angle(fk['dh6'][:, :3, 2], -exp['n']).max() <= 1e-9     # elbow axis z6 ∥ V_he
    lower = np.array([geometry.limits[j].lower for j in JOINT_NAMES])
    upper = np.array([geometry.limits[j].upper for j in JOINT_NAMES])
    assert np.all((lower <= q) & (q <= upper))
    return fk


def _random_patient(rng):
    return PatientProfile(upper_arm_length=rng.uniform(0.24, 0.32), forearm_length=rng.uniform(0.24, 0.30),
                          shoulder_position=tuple(np.array([-0.30, 0.30, 1.10]) + rng.uniform(-0.03, 0.03, 3)))


def _random_task(rng, patient):
    # depth scaled to the arm, so the elbow stays flexed (default 0.45 m for a 0.56 m arm)
    reach = patient.upper_arm_length + patient.forearm_length
    offset = np.array([rng.uniform(-0.03, 0.03), 0.0, rng.uniform(-0.03, 0.03)])
    depth = rng.uniform(0.74, 0.84) * reach
    centre = np.asarray(patient.shoulder_position) + offset + np.array([0.0, depth, 0.0])
    return CircleTask(centre=tuple(centre), swivel=rng.uniform(-0.5, 0.5), ramp_time=1.0)


@pytest.fixture(scope='module')
def circle_runs():
    """12 patients × one lap at 100 Hz (10,812 poses), each solved by the batch solver."""
    rng = np.random.default_rng(20240611)
    base = load_geometry()
    runs = []
    for k in range(12):
        patient = DEFAULT_PATIENT if k == 0 else _random_patient(rng)
        task = CircleTask() if k == 0 else _random_task(rng, patient)
        geometry = geometry_for_patient(patient, base)
        S, E, W = arm_poses(task, human_arm.HumanArm.from_patient(patient), task.times(100.0))
        solver = IkSolver.for_patient(geometry, patient)
        runs.append(dict(patient=patient, geometry=geometry, solver=solver, S=S, E=E, W=W,
                         result=solver.solve_batch(S, E, W)))
    return runs


@pytest.fixture(scope='module')
def rom_sample():
    """3,000 poses across the human range of motion of the default patient."""
    rng = np.random.default_rng(5)
    arm = human_arm.HumanArm.from_patient(DEFAULT_PATIENT)
    angles = human_arm.RangeOfMotion().sample(rng, 3000)
    S, E, W = human_arm.forward_batch(arm, **angles)
    solver = IkSolver.for_patient(geometry_for_patient(DEFAULT_PATIENT), DEFAULT_PATIENT)
    return dict(solver=solver, S=S, E=E, W=W, result=solver.solve_batch(S, E, W))


def test_every_circle_pose_solves_and_fk_puts_pivots_and_axes_where_eqs_2_3_say(circle_runs):
    assert sum(len(r['S']) for r in circle_runs) >= 10_000
    for run in circle_runs:
        assert np.all(run['result'].ok), np.bincount(run['result'].status)
        _assert_fk_matches(run['geometry'], run['S'], run['E'], run['W'], run['result'].q)


def test_circle_is_tracked_without_branch_flips_or_joint_jumps(circle_runs):
    for run in circle_runs:
        q = run['result'].q
        assert np.all(q[:, 2] > 0.0)   # ELBOW_OUT throughout: no flip of the planar links
        step = np.abs(np.diff(q, axis=0))
        # at 100 Hz every joint moves well under its velocity limit: no jump anywhere
        vel_limit = np.array([run['geometry'].limits[j].velocity for j in JOINT_NAMES])
        assert np.all(step * 100.0 <= 0.5 * vel_limit)


def test_wrist_pivot_sits_beside_the_human_wrist_when_a7_equals_the_forearm(circle_runs):
    run = circle_runs[0]
    assert run['geometry'].a7 == run['patient'].forearm_length
    fk = _fk(_model_for(run['geometry']), run['result'].q[::50])
    n = _expected(run['geometry'], run['S'], run['E'], run['W'])['n'][::50]
    np.testing.assert_allclose(fk['wrist_pivot'][:, :3, 3], run['W'][::50] + run['geometry'].l_hr * n, atol=1e-9)


def test_elbow_joint_is_eq_5_theta_hsew_minus_pi(circle_runs):
    run = circle_runs[3]
    V_hes, V_hew = run['S'] - run['E'], run['W'] - run['E']
    theta_hsew = np.arccos(np.einsum('ij,ij->i', V_hes, V_hew)
                           / np.linalg.norm(V_hes, axis=1) / np.linalg.norm(V_hew, axis=1))   # eq. 4
    np.testing.assert_allclose(run['result'].q[:, 6], theta_hsew - math.pi, atol=1e-9)


def test_single_and_batch_solvers_agree_on_circle_poses_with_tracking(circle_runs):
    run = circle_runs[1]
    solver, q_batch = run['solver'], run['result'].q
    previous = None
    single = []
    for s, e, w in zip(run['S'], run['E'], run['W']):
        previous = solver.solve(s, e, w, previous)
        single.append(previous)
    np.testing.assert_allclose(np.array(single), q_batch, rtol=0, atol=1e-12)
    tracked = solver.solve_batch(run['S'][1:], run['E'][1:], run['W'][1:], previous=np.array(single[:-1]))
    np.testing.assert_allclose(tracked.q, q_batch[1:], rtol=0, atol=1e-12)


def test_single_and_batch_solvers_agree_across_the_range_of_motion(rom_sample):
    solver, res = rom_sample['solver'], rom_sample['result']
    for i in range(0, len(res.status), 7):
        try:
            q = solver.solve(rom_sample['S'][i], rom_sample['E'][i], rom_sample['W'][i])
        except (InvalidInput, UnreachablePose) as exc:
            assert type(exc).status == res.status[i]
            assert np.all(np.isnan(res.q[i]))
        else:
            assert res.status[i] == IkStatus.OK
            np.testing.assert_allclose(q, res.q[i], rtol=0, atol=1e-12)


def test_range_of_motion_poses_either_solve_exactly_or_get_a_typed_status(rom_sample):
    res = rom_sample['result']
    ok = res.ok
    assert 0 < ok.sum() < len(ok)          # the sample holds both reachable and unreachable poses
    assert set(np.unique(res.status)) <= set(int(s) for s in IkStatus)
    assert np.all(np.isnan(res.q[~ok])) and np.all(np.isfinite(res.q[ok]))
    _assert_fk_matches(rom_sample['solver'].geometry, rom_sample['S'][ok], rom_sample['E'][ok],
                       rom_sample['W'][ok], res.q[ok])


def test_elbow_out_branch_keeps_the_link_joint_out_to_the_patients_side(circle_runs):
    run = circle_runs[0]
    idx = slice(0, None, 60)
    inward = dataclasses.replace(run['solver'], options=IkOptions(planar_branch=PlanarBranch.ELBOW_IN))
    q_in = inward.solve_batch(run['S'][idx], run['E'][idx], run['W'][idx]).q
    assert np.all(q_in[:, 2] < 0.0)
    model = _model_for(run['geometry'])
    shoulder = np.asarray(run['patient'].shoulder_position)
    for q_out_i, q_in_i in zip(run['result'].q[idx], q_in):
        o2_out, o2_in = model.frame_position(q_out_i, 'dh2'), model.frame_position(q_in_i, 'dh2')
        # elbow-out: O2 well to the patient's right of the shoulder; elbow-in: behind the patient's back
        assert o2_out[0] - shoulder[0] > 0.2
        assert o2_in[0] - shoulder[0] < 0.1 and o2_in[1] < shoulder[1] - 0.2
    _assert_fk_matches(run['geometry'], run['S'][idx], run['E'][idx], run['W'][idx], q_in)


def test_tracking_keeps_the_branch_of_the_previous_solution(circle_runs):
    run = circle_runs[0]
    inward = dataclasses.replace(run['solver'], options=IkOptions(planar_branch=PlanarBranch.ELBOW_IN))
    previous = inward.solve(run['S'][100], run['E'][100], run['W'][100])
    q = run['solver'].solve(run['S'][101], run['E'][101], run['W'][101], previous)
    assert q[2] < 0.0
    assert run['solver'].solve(run['S'][101], run['E'][101], run['W'][101])[2] > 0.0


def _solver(**geometry_changes):
    geometry = dataclasses.replace(geometry_for_patient(DEFAULT_PATIENT), **geometry_changes)
    return IkSolver.for_patient(geometry, DEFAULT_PATIENT)


def _pose(u, f, shoulder=(-0.30, 0.30, 1.10)):
    S = np.asarray(shoulder)
    E = S + 0.30 * _unit(np.atleast_2d(u))[0]
    return S, E, E + 0.26 * _unit(np.atleast_2d(f))[0]


def test_nan_coordinate_raises_non_finite_pose():
    S, E, W = _pose([0, 1, -0.3], [0, 1, 1])
    with pytest.raises(NonFiniteArmPose, match='elbow'):
        _solver().solve(S, (E[0], float('nan'), E[2]), W)


def test_segment_length_mismatch_names_the_segment_and_both_lengths():
    S, E, W = _pose([0, 1, -0.3], [0, 1, 1])
    with pytest.raises(SegmentLengthMismatch, match='forearm') as info:
        _solver().solve(S, E, E + 1.1 * (W - E))
    assert info.value.measured == pytest.approx(0.286)
    assert info.value.configured == 0.26


def test_straight_arm_raises_elbow_extended_saying_the_axis_is_undefined():
    S, E, W = _pose([0, 1, -0.2], [0, 1, -0.2])
    with pytest.raises(ElbowExtended, match='elbow axis is undefined'):
        _solver().solve(S, E, W)
    S, E, W = _pose([0, 1, 0], [0, math.cos(math.radians(4)), math.sin(math.radians(4))])
    with pytest.raises(ElbowExtended):
        _solver().solve(S, E, W)


def test_vertical_upper_arm_raises_heading_undefined():
    S, E, W = _pose([0.0, math.sin(math.radians(2)), -math.cos(math.radians(2))], [0, 1, 0])
    with pytest.raises(UpperArmVertical) as info:
        _solver().solve(S, E, W)
    assert info.value.values['angle_from_vertical'] == pytest.approx(math.radians(2))


def test_shoulder_far_from_the_column_raises_planar_out_of_reach():
    S, E, W = _pose([0, 1, -0.3], [0, 1, 1])
    with pytest.raises(PlanarOutOfReach) as info:
        _solver(base_xyz=(1.0, 0.0, 0.0)).solve(S, E, W)
    assert info.value.values['distance'] > info.value.values['reach_max']


def test_joint_outside_its_limit_names_joint_value_and_limit():
    # upper arm 3.5° from hanging straight down: outside the 3° cone, but joint5 stops at 1.5 rad
    S, E, W = _pose([0.0, math.sin(math.radians(3.5)), -math.cos(math.radians(3.5))], [0, 1, 0])
    with pytest.raises(JointLimitExceeded, match='joint5') as info:
        _solver().solve(S, E, W)
    assert info.value.values['value'] == pytest.approx(math.radians(86.5))
    assert info.value.values['upper'] == 1.5


def test_joint6_crossing_its_pi_limit_while_tracking_raises_instead_of_flipping():
    # forearm bent below the upper arm's vertical plane: q6 near ±π on either side of the limit
    tilt = math.radians(1.0)
    a = _pose([0, 1, 0], [math.sin(tilt), 1, -1])
    b = _pose([0, 1, 0], [-math.sin(tilt), 1, -1])
    solver = _solver()
    qa, qb = solver.solve(*a), solver.solve(*b)
    assert abs(qa[5]) > 3.0 and abs(qb[5]) > 3.0 and qa[5] * qb[5] < 0
    with pytest.raises(JointLimitExceeded, match='joint6') as info:
        solver.solve(*b, previous=qa)
    assert abs(info.value.values['value']) > math.pi


def test_batch_flags_bad_rows_and_solves_the_others():
    S, E, W = (np.array(v) for v in zip(_pose([0, 1, -0.3], [0, 1, 1]), _pose([0, 1, -0.2], [0, 1, -0.2]),
                                         _pose([0.3, 1, -0.3], [0, 1, 1])))
    E[2, 1] = float('inf')
    res = _solver().solve_batch(S, E, W)
    assert res.status.tolist() == [IkStatus.OK, IkStatus.ELBOW_EXTENDED, IkStatus.NON_FINITE]
    assert np.all(np.isfinite(res.q[0])) and np.all(np.isnan(res.q[1:]))


def test_wrist_joints_are_coaxial_with_the_human_wrist_and_signed_anatomically():
    S, E, W = _pose([0.2, 1, -0.4], [0.1, 1, 0.8])
    solver = _solver()
    model = _model_for(solver.geometry)
    exp = {k: v[0] for k, v in _expected(solver.geometry, S[None], E[None], W[None]).items()}
    q0 = np.array(solver.solve(S, E, W))
    T7 = model.frame_pose(q0, 'dh7')
    # joint 8 turns about z7 through O7: that line passes through the human wrist, along the elbow axis
    assert np.linalg.norm(np.cross(W - T7[:3, 3], T7[:3, 2])) <= 1e-9
    hand = lambda q: -model.frame_pose(q, 'dhV2')[:3, 2]  # noqa: E731  (joint 9's axis, −z_V2)
    np.testing.assert_allclose(hand(q0), exp['f'], atol=1e-12)
    w = 0.3   # wrist flexion turns the hand about n̂, the elbow-flexion sense
    q = np.array(solver.solve(S, E, W, wrist_flexion=w))
    np.testing.assert_allclose(hand(q), math.cos(w) * exp['f'] + math.sin(w) * np.cross(exp['n'], exp['f']),
                               atol=1e-12)
    p = 0.4   # pronation of the right forearm: a rotation about −f (thumb towards the body)
    R0, Rp = (model.frame_pose(np.array(solver.solve(S, E, W, pronation=x)), 'dh9')[:3, :3] for x in (0.0, p))
    rel = Rp @ R0.T
    axis = np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0], rel[1, 0] - rel[0, 1]]) / (2 * math.sin(p))
    np.testing.assert_allclose(axis, -exp['f'], atol=1e-9)


def test_wrap_maps_into_minus_pi_exclusive_to_pi_inclusive():
    assert wrap(-math.pi) == pytest.approx(math.pi)
    assert wrap(3 * math.pi) == pytest.approx(math.pi)
    for x in np.linspace(-10, 10, 101):
        w = wrap(float(x))
        assert -math.pi < w <= math.pi and math.isclose(math.remainder(x - w, 2 * math.pi), 0.0, abs_tol=1e-12)


def test_custom_joint_limit_is_honoured_by_both_solvers():
    S, E, W = _pose([0, 1, -0.3], [0, 1, 1])
    q = _solver().solve(S, E, W)
    limits = dict(geometry_for_patient(DEFAULT_PATIENT).limits)
    limits['joint1'] = JointLimit(lower=q[0] + 0.01, upper=1.6, velocity=0.25, effort=400.0)
    solver = _solver(limits=limits)
    with pytest.raises(JointLimitExceeded, match='joint1'):
        solver.solve(S, E, W)
    assert solver.solve_batch(S[None], E[None], W[None]).status[0] == IkStatus.JOINT_LIMIT


@pytest.mark.parametrize('changes', [dict(min_elbow_flexion=0.0), dict(vertical_cone=float('nan')),
                                     dict(length_tolerance=-0.01), dict(planar_reach_margin=1.0)])
def test_invalid_options_raise(changes):
    with pytest.raises(InvalidInput):
        IkOptions(**changes)


def test_bad_shapes_raise_invalid_input():
    solver = _solver()
    with pytest.raises(InvalidInput):
        solver.solve((0.0, 0.0), (0.0, 0.3, 0.0), (0.0, 0.5, 0.1))
    with pytest.raises(InvalidInput):
        solver.solve_batch(np.zeros((3, 3)), np.zeros((2, 3)), np.zeros((3, 3)))
    S, E, W = _pose([0, 1, -0.3], [0, 1, 1])
    with pytest.raises(InvalidInput):
        solver.solve(S, E, W, previous=(0.0, 1.0))


def test_many_laps_track_with_a_fixed_swivel_but_minimum_movement_drifts_into_the_joint6_limit():
    from rehab_robot.core.circle_task import ElbowStrategy
    solver = IkSolver.for_patient(geometry_for_patient(DEFAULT_PATIENT), DEFAULT_PATIENT)
    arm = human_arm.HumanArm.from_patient(DEFAULT_PATIENT)
    outcome = {}
    for strategy in ElbowStrategy:
        task = CircleTask(laps=5, elbow=strategy)
        S, E, W = arm_poses(task, arm, task.times(50.0))
        previous, failed = None, None
        for s, e, w in zip(S, E, W):
            try:
                previous = solver.solve(s, e, w, previous)
            except JointLimitExceeded as exc:
                failed = exc.joint
                break
        outcome[strategy] = failed
    assert outcome == {ElbowStrategy.FIXED_SWIVEL: None, ElbowStrategy.MINIMUM_MOVEMENT: 'joint6'}
