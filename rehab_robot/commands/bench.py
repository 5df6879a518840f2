"""`rehab-robot bench NAME`: benchmarks that print JSON (ratios measured in one run)."""
from __future__ import annotations

import importlib
import json
import pkgutil

from .. import bench as _bench_package

HELP = 'run a benchmark and print its figures as JSON'
#: Every module in rehab_robot/bench is a benchmark (ik, emg, plant, loop, recorder, executors, …).
BENCHES = tuple(sorted(m.name for m in pkgutil.iter_modules(_bench_package.__path__) if not m.name.startswith('_')))


def add_arguments(parser) -> None:
    parser.add_argument('name', choices=BENCHES, help='which benchmark')
    parser.add_argument('--quick', action='store_true', help='fewer repetitions (for smoke tests)')


def run(args) -> int:
    try:
        module = importlib.import_module(f'rehab_robot.bench.{args.name}')
    except ModuleNotFoundError as exc:
        print(json.dumps({'benchmark': args.name, 'error': f'not available: {exc}'}))
        return 2
    result = module.run(quick=args.quick)
    print(json.dumps(result, indent=2))
    return 0
