"""`rehab-robot circle`: the circle-drawing task's human arm poses (shoulder, elbow, wrist)."""
from __future__ import annotations

import json
import sys

HELP = "print the circle-drawing task's human arm poses (one JSON object per line with --jsonl)"


def add_arguments(parser) -> None:
    parser.add_argument('--jsonl', action='store_true',
                        help='one line per pose: {"t": s, "shoulder": [x,y,z], "elbow": [...], "wrist": [...]} '
                             '(metres, world); without it, a one-line summary')
    parser.add_argument('--patient', metavar='FILE', help='patient YAML (default config/patient_default.yaml)')
    parser.add_argument('--diameter', type=float, default=0.24, help='circle diameter [m] (default 0.24)')
    parser.add_argument('--depth', type=float, default=0.45,
                        help='centre in front of the shoulder [m] (default 0.45)')
    parser.add_argument('--period', type=float, default=8.0, help='time per lap at cruise speed [s] (default 8)')
    parser.add_argument('--laps', type=float, default=1.0, help='number of laps (default 1)')
    parser.add_argument('--ramp', type=float, default=2.0,
                        help='smooth start and stop (minimum-jerk speed ramp) [s] (default 2)')
    parser.add_argument('--rate', type=float, default=100.0, help='poses per second [Hz] (default 100)')
    parser.add_argument('--elbow', choices=('minimum_movement', 'fixed_swivel'), default='minimum_movement',
                        help="how the elbow's swivel is chosen (default minimum_movement, the paper's passive mode)")


def task_poses(args):
    """(patient, times, S, E, W) for the command's arguments (shared with `rehab-robot run`)."""
    from .. import config
    from ..core.circle_task import CircleTask, ElbowStrategy, arm_poses
    from ..core.human_arm import HumanArm
    patient = config.load_patient(args.patient)
    task = CircleTask(diameter=args.diameter, depth=args.depth, period=args.period, laps=args.laps,
                      ramp_time=args.ramp, elbow=ElbowStrategy(args.elbow))
    t = task.times(args.rate)
    S, E, W = arm_poses(task, HumanArm.from_patient(patient), t)
    return patient, t, S, E, W


def run(args) -> int:
    from ..core.errors import RehabRobotError
    try:
        _, t, S, E, W = task_poses(args)
    except RehabRobotError as exc:
        print(f'rehab-robot circle: {exc}', file=sys.stderr)
        return 2
    out = sys.stdout
    if not args.jsonl:
        out.write(f'{len(t)} poses over {t[-1]:.3f} s; wrist x [{W[:, 0].min():.3f}, {W[:, 0].max():.3f}] m, '
                  f'z [{W[:, 2].min():.3f}, {W[:, 2].max():.3f}] m, y {W[0, 1]:.3f} m (use --jsonl for the poses)\n')
        return 0
    for i in range(len(t)):
        out.write(json.dumps({'t': round(float(t[i]), 9), 'shoulder': S[i].tolist(), 'elbow': E[i].tolist(),
                              'wrist': W[i].tolist()}) + '\n')
    return 0
