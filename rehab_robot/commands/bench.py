"""`rehab-robot bench NAME`: benchmarks that print JSON (ratios measured in one run)."""
from __future__ import annotations

import importlib
import json

HELP = 'run a benchmark and print its figures as JSON'
BENCHES = ('ik', 'emg', 'plant', 'loop')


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
