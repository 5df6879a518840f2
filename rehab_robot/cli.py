"""`rehab-robot`: the commands people type. Each subcommand lives in rehab_robot.commands.<name>.

A command module defines ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
Modules are imported only when their command runs, so one command's heavy imports (rclpy,
matplotlib) never slow another.
"""
from __future__ import annotations

import argparse
import importlib
import sys

COMMANDS = {
    'run': 'rehab_robot.commands.run',
    'circle': 'rehab_robot.commands.circle',
    'ik': 'rehab_robot.commands.ik',
    'emg': 'rehab_robot.commands.emg',
    'fel': 'rehab_robot.commands.fel',
    'bench': 'rehab_robot.commands.bench',
    'urdf': 'rehab_robot.commands.urdf',
    'session': 'rehab_robot.commands.session',
    'replay': 'rehab_robot.commands.replay',
    'report': 'rehab_robot.commands.report',
    'tf': 'rehab_robot.commands.tf',
}


def _available() -> dict[str, str]:
    return {name: mod for name, mod in COMMANDS.items() if importlib.util.find_spec(mod) is not None}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='rehab-robot', description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest='command', required=True, metavar='COMMAND')
    for name, modname in _available().items():
        module = importlib.import_module(modname)
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0


if __name__ == '__main__':
    sys.exit(main())
