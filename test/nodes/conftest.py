"""Fixtures for node tests: a private ROS graph per test, node processes checked at teardown.

``ros_graph`` gives a :class:`rehab_robot.testing.TestGraph` on its own locked ROS_DOMAIN_ID. At
teardown every process still running gets SIGINT and must exit 0 within 2 s (or the code it was
started to expect); a process that did not gets its output printed in the assertion message.
"""
from __future__ import annotations

import pytest

from rehab_robot.testing import TestGraph


@pytest.fixture
def ros_graph(tmp_path):
    graph = TestGraph(workdir=tmp_path)
    try:
        yield graph
        bad = graph.stop_all()
        assert not bad, ('node processes did not exit as expected within 2 s of SIGINT '
                         '(name: (exit code, expected)): ' + repr(bad) + '\n' + '\n'.join(
                             p.output() for p in graph.processes))
    finally:
        graph.close()
