"""`rehab-robot replay`: argument parsing and --info on a bag (playing itself is tested in test/nodes)."""
from __future__ import annotations

import argparse

import numpy as np

from rehab_robot import convert, graph
from rehab_robot.bag.writer import BagWriter
from rehab_robot.commands import replay


def _parse(argv):
    parser = argparse.ArgumentParser()
    replay.add_arguments(parser)
    return parser.parse_args(argv)


def test_options_parse_as_documented():
    args = _parse(['bags/s1', '--rate', '2', '--topics', '/joint_states', '/task/target', '--loop', '--clock'])
    assert (args.bag, args.rate, args.topics, args.loop, args.clock) == (
        'bags/s1', 2.0, ['/joint_states', '/task/target'], True, True)
    assert _parse(['b']).topics is None and _parse(['b']).rate == 1.0


def test_info_lists_topics_counts_and_duration(tmp_path, capsys):
    with BagWriter(tmp_path / 'bag') as w:
        w.add_topic('/joint_states', graph.JOINT_STATES.type_name, qos=graph.JOINT_STATES.qos)
        for i in range(11):
            w.write_message('/joint_states', 10**9 + i * 10**8, convert.joint_state_msg(1.0, position=np.zeros(9)))
    assert replay.run(_parse([str(tmp_path / 'bag'), '--info'])) == 0
    out = capsys.readouterr().out
    assert '1.000 s' in out and '/joint_states' in out and out.split()[-1] == '11'
