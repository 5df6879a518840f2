"""nodes/heap.py: start-up's objects frozen out of the garbage collector's walks."""
from __future__ import annotations

import json
import subprocess
import sys


def test_freeze_heap_takes_every_object_alive_out_of_the_collectors_walks():
    """Run in a child process: a frozen test process would keep the rest of the suite's garbage."""
    code = """
import gc, json
from rehab_robot.nodes.heap import freeze_heap
built = [[i] for i in range(20000)]            # start-up's objects (lists are tracked by the collector)
frozen = freeze_heap()
walked = {id(o) for o in gc.get_objects()}     # what a collection walks now (the permanent generation is not)
later = [[i] for i in range(10)]
walked_later = {id(o) for o in gc.get_objects()}
print(json.dumps({'frozen': frozen, 'count': gc.get_freeze_count(),
                  'built_walked': sum(id(x) in walked for x in built),
                  'later_walked': sum(id(x) in walked_later for x in later)}))
"""
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout)
    assert got['frozen'] == got['count'] >= 20000
    assert got['built_walked'] == 0                  # start-up's objects: out of every collection
    assert got['later_walked'] == 10                 # what the loop makes later is still collected
