"""`rehab-robot ik`: human arm poses (JSON lines on stdin) → the 9 robot joint targets (JSON lines)."""
from __future__ import annotations

import json
import math
import sys

HELP = 'solve the human-to-robot IK for JSON-lines arm poses read from stdin'


def add_arguments(parser) -> None:
    parser.add_argument('--patient', metavar='FILE', help='patient YAML (default config/patient_default.yaml)')


def _point(record: dict, key: str) -> tuple[float, float, float]:
    value = record.get(key)
    if not (isinstance(value, list) and len(value) == 3
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        raise ValueError(f'"{key}" must be a list of three numbers [m], got {value!r}')
    return tuple(float(v) for v in value)


def _record(line: str) -> dict:
    try:
        record = json.loads(line)
    except json.JSONDecodeError as exc:
        raise ValueError(f'not valid JSON: {exc.msg} at column {exc.colno}') from None
    if not isinstance(record, dict):
        raise ValueError('each line must be a JSON object')
    return record


def _time(record: dict):
    t = record.get('t')
    if t is not None and not (isinstance(t, (int, float)) and math.isfinite(t)):
        raise ValueError(f'"t" must be a finite number [s], got {t!r}')
    return t


def run(args) -> int:
    from .. import config
    from ..core.dh import JOINT_NAMES
    from ..core.errors import RehabRobotError
    from ..core.ik import IkSolver
    try:
        patient = config.load_patient(args.patient)
        solver = IkSolver.for_patient(config.geometry_for_patient(patient), patient)
    except RehabRobotError as exc:
        print(f'rehab-robot ik: {exc}', file=sys.stderr)
        return 2
    previous = None
    out = sys.stdout
    for line in sys.stdin:
        if not line.strip():
            continue
        t = None
        try:
            record = _record(line)
            t = _time(record)
            S, E, W = (_point(record, key) for key in ('shoulder', 'elbow', 'wrist'))
            previous = solver.solve(S, E, W, previous)
            reply = {'t': t, 'joints': dict(zip(JOINT_NAMES, previous))}
        except (ValueError, RehabRobotError) as exc:   # a bad line is reported, the stream goes on
            reply = {'t': t, 'error': str(exc)}
        out.write(json.dumps(reply) + '\n')
        out.flush()
    return 0
