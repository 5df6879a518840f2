"""``<node> --help``: usage and the parameter table, printed without starting ROS.

The install test runs every executable with ``--help``; ROS users expect ``ros2 run <pkg> <node>
--help`` to say what the node does and which parameters it takes. Only arguments before
``--ros-args`` are looked at (after it, everything belongs to ROS).
"""
from __future__ import annotations

import inspect
import sys

from .runtime import COMMON_PARAMS


def help_requested(argv: list[str] | None = None) -> bool:
    """True when ``-h``/``--help`` comes before any ``--ros-args``."""
    args = sys.argv[1:] if argv is None else list(argv)
    if '--ros-args' in args:
        args = args[:args.index('--ros-args')]
    return '-h' in args or '--help' in args


def usage(executable: str, doc: str, specs) -> str:
    """The help text: command line, the module docstring, one line per ParamSpec."""
    lines = [f'usage: {executable} [--ros-args [-p NAME:=VALUE ...] [--params-file FILE] '
             '[-r __node:=NAME] ...]', '', inspect.cleandoc(doc or ''), '', 'parameters:']
    for s in (*specs, *COMMON_PARAMS):
        bounds = f' [{s.lo}, {s.hi}]' if s.lo is not None or s.hi is not None else ''
        choices = f' one of {", ".join(s.choices)}' if s.choices else ''
        ro = ' (read-only)' if s.read_only else ''
        lines.append(f'  {s.name} = {s.default!r}{bounds}{choices}{ro}: {s.description}')
    return '\n'.join(lines) + '\n'
