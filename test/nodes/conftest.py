"""Fixtures for node tests: a private ROS graph per test, node processes checked at teardown.

``ros_graph`` gives a :class:`rehab_robot.testing.TestGraph` on its own locked ROS_DOMAIN_ID. At
teardown every process still running gets SIGINT and must exit 0 within 2 s; a process that failed
gets its output printed in the assertion message.
"""
from __future__ import annotations

import pytest

from rehab_robot.testing import TestGraph


@pytest.fixture
def ros_graph(tmp_path):
    graph = TestGraph(workdir=tmp_path)
    try:
        yield graph
        codes = graph.stop_all()
        bad = {name: code for name, code in codes.items() if code != 0}
        assert not bad, 'node processes did not exit 0 within 2 s of SIGINT: ' + repr(bad) + '\n' + '\n'.join(
            p.output() for p in graph.processes)
    finally:
        graph.close()
