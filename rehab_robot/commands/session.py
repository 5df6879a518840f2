"""`rehab-robot session`: run a rehabilitation session on the node graph (simulated hardware)."""
from __future__ import annotations

import json

HELP = 'run a whole session: start every node, calibrate, run the task, stop cleanly, summarise'


def add_arguments(parser) -> None:
    parser.add_argument('--mode', choices=('passive', 'active'), default='active')
    parser.add_argument('--task', choices=('circle', 'reach'), default='circle')
    parser.add_argument('--laps', type=int, default=1, help='laps (circle) or trials (reach)')
    parser.add_argument('--period', type=float, default=8.0, help='seconds per lap [s]')
    parser.add_argument('--patient', default='', help='patient profile YAML (default config/patient_default.yaml)')
    parser.add_argument('--clock', choices=('realtime', 'lockstep'), default='realtime')
    parser.add_argument('--record', metavar='DIR', default=None, help='record the session to an MCAP bag in DIR')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--intent', default='following', help='simulated patient intent (relaxed, following, …)')
    parser.add_argument('--strength', type=float, default=-1.0, help='patient strength 0..1 (−1: profile)')
    parser.add_argument('--no-trigger', action='store_true', help='run active mode with the EMG trigger off')
    parser.add_argument('--fifo', action='store_true',
                        help='real time: run the nodes under SCHED_FIFO (needs CAP_SYS_NICE; see README)')
    parser.add_argument('--domain-id', type=int, default=None, help='ROS_DOMAIN_ID (default: environment or 0)')
    parser.add_argument('--log-dir', default=None, help='write each node’s output to DIR/<node>.log')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    parser.add_argument('--quiet', action='store_true', help='no progress line')


def run(args) -> int:
    from ..session import SessionConfig, default_domain_id, format_summary, run_session
    try:
        cfg = SessionConfig(mode=args.mode, task=args.task, laps=args.laps, period=args.period,
                            patient_file=args.patient, clock=args.clock, record_dir=args.record, seed=args.seed,
                            intent=args.intent, strength=args.strength, emg_trigger=not args.no_trigger,
                            fifo=args.fifo,
                            domain_id=default_domain_id() if args.domain_id is None else args.domain_id,
                            log_dir=args.log_dir, quiet=args.quiet)
    except ValueError as exc:
        print(f'rehab-robot session: {exc}')
        return 2
    result = run_session(cfg)
    print(json.dumps(result.as_dict(), indent=2) if args.json else format_summary(result))
    return 0 if result.completed and not result.died else 1
