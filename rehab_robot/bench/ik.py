"""`rehab-robot bench ik`: the closed-form human-to-robot IK against Pinocchio's numerical IK.

Measured in one run on the default patient's circle task (1 lap at 100 Hz, tracked):
* single: median over repeats of the mean time per ``IkSolver.solve`` call (plain floats, tracking);
* batch: median time per pose of ``IkSolver.solve_batch`` over 10,000 poses;
* dls: Pinocchio damped-least-squares IK on the patient-fitted exo9 URDF, iterating all 9 joints until
  O4, O6, O7 are within 1e-9 m of the targets of eqs. 2-3, warm-started from the previous pose's
  solution (the favourable tracking case); median time per pose, iterations, and its disagreement
  with the closed form.
"""
from __future__ import annotations

import statistics
import time

import numpy as np

TOLERANCE = 1e-9   # [m] on each pivot, as in the IK tests
DAMPING = 1e-6


def _circle(patient):
    from ..core.circle_task import CircleTask, arm_poses
    from ..core.human_arm import HumanArm
    task = CircleTask()
    return arm_poses(task, HumanArm.from_patient(patient), task.times(100.0))


def _time_single(solver, S, E, W, repeats: int) -> float:
    poses = [(tuple(s), tuple(e), tuple(w)) for s, e, w in zip(S, E, W)]
    per_call = []
    for _ in range(repeats):
        previous = None
        start = time.perf_counter()
        for s, e, w in poses:
            previous = solver.solve(s, e, w, previous)
        per_call.append((time.perf_counter() - start) / len(poses))
    return statistics.median(per_call)


def _time_batch(solver, S, E, W, n: int, repeats: int) -> float:
    reps = -(-n // len(S))
    S, E, W = (np.tile(a, (reps, 1))[:n] for a in (S, E, W))
    per_pose = []
    for _ in range(repeats):
        start = time.perf_counter()
        solver.solve_batch(S, E, W)
        per_pose.append((time.perf_counter() - start) / n)
    return statistics.median(per_pose)


class _Dls:
    """Damped least squares on the three pivot positions (9 rows) over the 9 joints."""

    def __init__(self, exo):
        import pinocchio as pin
        self.pin, self.model, self.data = pin, exo.model, exo.model.createData()
        self.frames = [exo.frame_id(f) for f in ('shoulder_pivot', 'elbow_pivot', 'wrist_pivot')]
        self.iq = np.array([self.model.joints[self.model.getJointId(n)].idx_q for n in exo.joint_names])

    def solve(self, q_start: np.ndarray, targets: np.ndarray, max_iter: int = 100):
        pin, model, data = self.pin, self.model, self.data
        q = np.empty(model.nq)
        q[self.iq] = q_start
        for it in range(max_iter):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            err = np.concatenate([targets[k] - data.oMf[f].translation for k, f in enumerate(self.frames)])
            if np.max(np.abs(err)) <= TOLERANCE:
                return q[self.iq], it
            J = np.vstack([pin.getFrameJacobian(model, data, f, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
                           for f in self.frames])
            q = q + J.T @ np.linalg.solve(J @ J.T + DAMPING * np.eye(9), err)
        return q[self.iq], max_iter


def _pivot_targets(geometry, S, E, W) -> np.ndarray:
    """O4, O6, O7 of eqs. 2-3 for each pose (N×3×3) [m]."""
    def _unit(v):
        return v / np.linalg.norm(v, axis=1, keepdims=True)
    u, f = _unit(E - S), _unit(W - E)
    n = _unit(np.cross(W - E, S - E))
    O6 = E + geometry.l_hr * n
    return np.stack([O6 - geometry.d6 * u, O6, O6 + geometry.a7 * f], axis=1)


def _time_dls_cold(exo, geometry, S, E, W, q_closed, step: int):
    """DLS from one fixed start (the task's first pose) to poses all round the circle: a solve without a
    previous solution, the situation of the closed form's single solve without tracking."""
    targets = _pivot_targets(geometry, S, E, W)
    dls = _Dls(exo)
    times, iters = [], []
    for i in range(step, len(S), step):
        start = time.perf_counter()
        _, it = dls.solve(q_closed[0], targets[i])
        times.append(time.perf_counter() - start)
        iters.append(it)
    return statistics.median(times), float(np.mean(iters)), max(iters), len(times)


def _time_dls(exo, geometry, S, E, W, q_closed, step: int):
    targets = _pivot_targets(geometry, S, E, W)
    dls = _Dls(exo)
    times, iters, diffs = [], [], []
    for i in range(step, len(S), step):
        start = time.perf_counter()
        q, it = dls.solve(q_closed[i - step], targets[i])
        times.append(time.perf_counter() - start)
        iters.append(it)
        diffs.append(float(np.max(np.abs(q[:7] - q_closed[i, :7]))))
    return statistics.median(times), float(np.mean(iters)), max(iters), max(diffs), len(times)


def run(quick: bool) -> dict:
    from .. import config
    from ..core.exo_model import ExoModel
    from ..core.ik import IkSolver
    patient = config.load_patient()
    geometry = config.geometry_for_patient(patient)
    solver = IkSolver.for_patient(geometry, patient)
    S, E, W = _circle(patient)
    q_closed = solver.solve_batch(S, E, W).q
    single = _time_single(solver, S, E, W, repeats=3 if quick else 15)
    batch = _time_batch(solver, S, E, W, n=10_000, repeats=3 if quick else 15)
    exo = ExoModel.from_geometry(geometry)
    dls, it_mean, it_max, diff, n_dls = _time_dls(exo, geometry, S, E, W, q_closed, step=20 if quick else 2)
    cold, cold_it_mean, cold_it_max, n_cold = _time_dls_cold(exo, geometry, S, E, W, q_closed,
                                                             step=50 if quick else 10)
    return {
        'benchmark': 'ik',
        'poses': len(S),
        'single_solve_us': round(single * 1e6, 3),
        'single_target_us': 30.0,
        'batch_per_pose_us': round(batch * 1e6, 4),
        'batch_target_us': 2.0,
        'batch_size': 10_000,
        'pinocchio_dls_us': round(dls * 1e6, 2),
        'pinocchio_dls_start': f'previous circle pose (step {20 if quick else 2} samples at 100 Hz), '
                               f'tolerance {TOLERANCE} m on O4, O6, O7',
        'pinocchio_dls_poses': n_dls,
        'pinocchio_dls_iterations_mean': round(it_mean, 2),
        'pinocchio_dls_iterations_max': it_max,
        'pinocchio_dls_vs_closed_form_max_rad': diff,
        'ratio_dls_over_single': round(dls / single, 1),
        'pinocchio_dls_cold_us': round(cold * 1e6, 2),
        'pinocchio_dls_cold_start': "the task's first pose, to poses all round the circle (no previous solution)",
        'pinocchio_dls_cold_poses': n_cold,
        'pinocchio_dls_cold_iterations_mean': round(cold_it_mean, 2),
        'pinocchio_dls_cold_iterations_max': cold_it_max,
        'ratio_dls_cold_over_single': round(cold / single, 1),
        'ratio_dls_over_batch_pose': round(dls / batch, 1),
        'ratio_single_over_batch': round(single / batch, 1),
    }
