"""nodes/scheduling.py: SCHED_FIFO for every thread of a process, or the reason the kernel refused.

Each case runs in a child process: a FIFO test process would change how the rest of the suite is
scheduled.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from rehab_robot.nodes.scheduling import set_fifo_priority

CHILD = """
import json, os, threading, time
from rehab_robot.nodes.scheduling import fifo_priority, set_fifo_priority
if {drop}:
    os.setuid(65534)       # nobody, after the imports (it cannot read root's venv): capabilities dropped
stop = threading.Event()
threads = [threading.Thread(target=stop.wait) for _ in range(3)]
[t.start() for t in threads]
why = set_fifo_priority({priority})
late = threading.Thread(target=stop.wait); late.start()          # started after the switch: inherits it
tids = [int(t) for t in os.listdir('/proc/self/task')]
print(json.dumps({{'why': why, 'priorities': [fifo_priority(t) for t in tids]}}))
stop.set()
"""


def _child(priority: int, *, drop: bool = False) -> dict:
    import json
    out = subprocess.run([sys.executable, '-c', CHILD.format(priority=priority, drop=drop)], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def _fifo_allowed() -> bool:
    return _child(1)['why'] is None


def test_every_thread_including_later_ones_runs_under_fifo_at_the_priority():
    if not _fifo_allowed():
        pytest.skip('this machine refuses SCHED_FIFO (no CAP_SYS_NICE): the refusal test covers it')
    got = _child(7)
    assert got['why'] is None
    assert len(got['priorities']) >= 5 and set(got['priorities']) == {7}


def test_priority_0_leaves_the_normal_scheduler():
    got = _child(0)
    assert got['why'] is None and set(got['priorities']) == {0}


@pytest.mark.skipif(os.geteuid() != 0, reason='needs root to start a child without CAP_SYS_NICE')
def test_a_refusal_is_reported_with_its_reason_and_changes_nothing():
    got = _child(50, drop=True)        # nobody: no CAP_SYS_NICE, RLIMIT_RTPRIO 0
    assert got['why'] is not None and 'SCHED_FIFO refused' in got['why'] and 'CAP_SYS_NICE' in got['why']
    assert set(got['priorities']) == {0}


@pytest.mark.parametrize('priority', [-1, 100])
def test_a_priority_outside_1_to_99_is_refused_by_name(priority):
    with pytest.raises(ValueError, match=str(priority)):
        set_fifo_priority(priority)

