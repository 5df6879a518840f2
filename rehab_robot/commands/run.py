"""`rehab-robot run` (what `make run` calls): until the node graph exists, run the circle task through
the human-to-robot IK and print what it found: poses solved, FK residuals (Pinocchio on the URDF of
the patient-fitted robot), the joint ranges used, and the share of the human range of motion the
robot covers."""
from __future__ import annotations

import argparse
import math
import sys

HELP = 'run the circle task through the IK and report (placeholder until the node graph exists)'


def add_arguments(parser) -> None:
    parser.add_argument('--patient', metavar='FILE', help='patient YAML (default config/patient_default.yaml)')
    parser.add_argument('--laps', type=float, default=1.0, help='laps of the circle (default 1)')


def run(args) -> int:
    import numpy as np

    from .. import config
    from ..core.dh import JOINT_NAMES
    from ..core.errors import RehabRobotError
    from ..core.exo_model import ExoModel
    from ..core.human_arm import HumanArm
    from ..core.ik import IkSolver
    from ..core.ik_check import ik_residuals
    from ..core.rom_coverage import rom_coverage
    from .circle import task_poses
    circle_args = argparse.Namespace(patient=args.patient, diameter=0.24, depth=0.45, period=8.0,
                                     laps=args.laps, ramp=2.0, rate=100.0, elbow='minimum_movement')
    try:
        patient, t, S, E, W = task_poses(circle_args)
    except RehabRobotError as exc:
        print(f'rehab-robot run: {exc}', file=sys.stderr)
        return 2
    geometry = config.geometry_for_patient(patient)
    solver = IkSolver.for_patient(geometry, patient)
    q, ok, first_error = _track(solver, S, E, W)
    print(f'circle task: {len(t)} poses over {t[-1]:.1f} s, {int(ok.sum())} solved by the IK (tracked)')
    if first_error is not None:
        print(f'  first unsolved pose at t = {t[first_error[0]]:.2f} s: {first_error[1]}')
    if ok.any():
        r = ik_residuals(ExoModel.from_geometry(geometry), geometry, S[ok], E[ok], W[ok], q[ok])
        print(f'FK residuals (Pinocchio): O4 {r.o4:.1e} m, O6 {r.o6:.1e} m, O7 {r.o7:.1e} m; '
              f'upper arm {r.upper_arm:.1e} rad, forearm {r.forearm:.1e} rad, elbow axis {r.elbow_axis:.1e} rad')
        q = q[ok]
        for j, name in enumerate(JOINT_NAMES):
            lim = geometry.limits[name]
            unit, scale = ('m', 1.0) if j == 0 else ('°', 180.0 / math.pi)
            print(f'  {name}: [{q[:, j].min() * scale:8.2f}, {q[:, j].max() * scale:8.2f}] {unit}'
                  f'   (limit [{lim.lower * scale:.2f}, {lim.upper * scale:.2f}])')
    cov = rom_coverage(solver, HumanArm.from_patient(patient))
    print(f'human range of motion covered: {cov.share:.1%} of {cov.samples} poses; unsolved: '
          + ', '.join(f'{k} {v / cov.samples:.1%}' for k, v in cov.failures.items()))
    for name, rng in cov.movements.items():
        text = 'none' if rng is None else f'{math.degrees(rng[0]):.0f}° to {math.degrees(rng[1]):.0f}°'
        print(f'  {name}: {text}')
    return 0 if ok.all() else 1


def _track(solver, S, E, W):
    """Solve the poses in order, each from the last good solution (continuity, as the IK node does):
    joints (N×9, NaN where unsolved), the solved mask, and (index, error) of the first failure."""
    import numpy as np

    from ..core.errors import RehabRobotError
    q = np.full((len(S), 9), np.nan)
    previous, first_error = None, None
    for i in range(len(S)):
        try:
            previous = solver.solve(S[i], E[i], W[i], previous)
            q[i] = previous
        except RehabRobotError as exc:
            first_error = first_error or (i, exc)
    return q, np.isfinite(q[:, 0]), first_error
