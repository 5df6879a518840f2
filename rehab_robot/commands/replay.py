"""`rehab-robot replay BAG`: play a recorded session onto the graph (the bag_player node, in-process)."""
from __future__ import annotations

HELP = 'replay a recorded bag onto the ROS graph with its original timing'


def add_arguments(parser) -> None:
    parser.add_argument('bag', help='bag directory (holding metadata.yaml and the .mcap file)')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1.0)')
    parser.add_argument('--topics', nargs='+', default=None, metavar='TOPIC', help='play only these topics')
    parser.add_argument('--loop', action='store_true', help='start over at the end')
    parser.add_argument('--clock', action='store_true', help='publish /clock from bag time (for use_sim_time)')
    parser.add_argument('--delay', type=float, default=0.0, help='seconds to wait before playing')
    parser.add_argument('--info', action='store_true', help='print the bag\'s topics and counts, play nothing')


def _info(bag: str) -> int:
    from ..bag.reader import bag_span_ns, bag_topics
    start, end = bag_span_ns(bag)
    print(f'{bag}: {(end - start) / 1e9:.3f} s')
    for t in bag_topics(bag):
        print(f'  {t.name:28s} {t.msgtype:36s} {t.count:8d}')
    return 0


def run(args) -> int:
    if args.info:
        return _info(args.bag)
    from rclpy.parameter import Parameter

    from ..nodes.bag_player import BagPlayer
    from ..nodes.runtime import run_node
    overrides = [Parameter('bag', value=args.bag), Parameter('rate', value=float(args.rate)),
                 Parameter('loop', value=bool(args.loop)), Parameter('clock', value=bool(args.clock)),
                 Parameter('delay', value=float(args.delay))]
    if args.topics:
        overrides.append(Parameter('topics', value=list(args.topics)))
    return run_node(lambda **kw: BagPlayer(parameter_overrides=overrides, **kw), ['rehab-robot'])
