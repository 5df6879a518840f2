"""`rehab-robot tf BAG [--rate HZ] [--out BAG2]`: a copy of a session bag with /tf and /tf_static added.

See rehab_robot.bag.tf. Exit 0 when the new bag is written, 2 for an input it cannot use: not a
bag, no /robot_description or no /joint_states, an unreadable file, an existing output, a bad option.
"""
from __future__ import annotations

import argparse
import math
import sys

HELP = 'copy a session bag adding /tf and /tf_static (robot_state_publisher\'s transforms) for Foxglove'


def _rate(text: str) -> float:
    from ..bag.tf import MAX_RATE_HZ
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'must be a number, got {text!r}') from None
    if not (math.isfinite(value) and 0.0 < value <= MAX_RATE_HZ):
        raise argparse.ArgumentTypeError(f'must be within (0, {MAX_RATE_HZ:g}] Hz, got {text!r}')
    return value


def add_arguments(parser) -> None:
    from ..bag.tf import DEFAULT_RATE_HZ
    parser.add_argument('bag', metavar='BAG', help='session bag directory (or its .mcap file)')
    parser.add_argument('--rate', type=_rate, default=DEFAULT_RATE_HZ, metavar='HZ',
                        help=f'/tf rate [Hz] (default {DEFAULT_RATE_HZ:g}; /joint_states is 500 Hz)')
    parser.add_argument('--out', metavar='BAG2', default=None, help='output bag directory (default: <BAG>_tf)')


def run(args) -> int:
    from ..bag.tf import TfBagError, add_tf
    from ..core.errors import InvalidInput
    try:
        result = add_tf(args.bag, args.out, rate_hz=args.rate)
    except (TfBagError, InvalidInput, OSError) as exc:
        print(f'rehab-robot tf: error: {exc}', file=sys.stderr)
        return 2
    print(result.describe())
    return 0
