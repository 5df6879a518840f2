"""`rehab-robot report BAG [BAG…] [-o DIR]`: session metrics (metrics.json), figures and progress across sessions.

See rehab_robot.report. Exit 0 when the report is written (also a partial one for a truncated bag,
said so on stdout and in metrics.json), 2 for an input the report cannot use: a path that is not a
bag, a bag that is no rehab_robot session, an unreadable file, a bad option.
"""
from __future__ import annotations

import argparse
import math
import sys

HELP = 'session report: metrics.json (path error, smoothness, ROM, EMG triggers, modes, stops, trials) and figures'


def _number(lo: float, hi: float):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'must be a number, got {text!r}') from None
        if not (math.isfinite(value) and lo <= value <= hi):
            raise argparse.ArgumentTypeError(f'must be within [{lo:g}, {hi:g}], got {text!r}')
        return value
    return parse


def add_arguments(parser) -> None:
    parser.add_argument('bags', nargs='+', metavar='BAG', help='session bag directories (or their .mcap files)')
    parser.add_argument('-o', '--out', metavar='DIR',
                        help='output directory (default: <bag>/report for one bag, ./report for several)')
    parser.add_argument('--diameter', type=_number(0.01, 1.0), default=None, metavar='M',
                        help='target circle diameter [m] (default: the circle task\'s, 0.24)')
    parser.add_argument('--depth', type=_number(0.05, 1.0), default=None, metavar='M',
                        help='circle centre in front of the shoulder [m] (default: the circle task\'s, 0.45)')
    parser.add_argument('--onset-speed', type=_number(0.1, 1000.0), default=20.0, metavar='MM_S',
                        help='wrist speed that marks movement onset after a trigger [mm/s] (default 20)')
    parser.add_argument('-q', '--quiet', action='store_true', help='no progress bar')


def run(args) -> int:
    from ..report import ReportInputError, ReportOptions, TextProgress, make_report, summary_text
    try:
        defaults = ReportOptions()
        options = ReportOptions(diameter=args.diameter or defaults.diameter, depth=args.depth or defaults.depth,
                                onset_speed=args.onset_speed / 1000.0)
    except ValueError as exc:
        print(f'rehab-robot report: error: {exc}', file=sys.stderr)
        return 2
    try:
        result = make_report(args.bags, args.out, options, progress=TextProgress(enabled=not args.quiet))
    except (ReportInputError, OSError) as exc:
        print(f'rehab-robot report: error: {exc}', file=sys.stderr)
        return 2
    print(summary_text(result))
    return 0
