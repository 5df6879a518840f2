"""recover(): a bag whose writer was SIGKILLed becomes readable, keeping all but the last ~flush period."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from rehab_robot.bag.reader import bag_topics, read_messages
from rehab_robot.bag.recover import recover
from rehab_robot.bag.writer import mcap_path
from rehab_robot.testing import wait_for

# A writer process: a String message every millisecond; log time = wall time, data = its index.
WRITER = textwrap.dedent('''
    import sys, time
    from std_msgs.msg import String
    from rehab_robot.bag.writer import BagWriter, WriterOptions
    w = BagWriter(sys.argv[1], options=WriterOptions(flush_period_s=0.5, chunk_bytes=1 << 20))
    w.add_topic('/controller/command', 'std_msgs/msg/String')
    i = 0
    while True:
        w.write_message('/controller/command', time.time_ns(), String(data=str(i)))
        i += 1
        if i == 1:
            print('started', flush=True)
        time.sleep(0.001)
''')


@pytest.fixture(scope='module')
def killed_bag(tmp_path_factory):
    bag = tmp_path_factory.mktemp('killed') / 'bag'
    proc = subprocess.Popen([sys.executable, '-c', WRITER, str(bag)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == 'started'
        wait_for(lambda: mcap_path(bag).stat().st_size > 10_000, 10.0, what='the writer to flush')
        time.sleep(0.8)   # noqa: let it run past a flush period so the kill lands mid-chunk
        kill_ns = time.time_ns()
        proc.send_signal(signal.SIGKILL)
        proc.wait(5)
    finally:
        if proc.poll() is None:
            proc.kill()
    return bag, kill_ns


def test_killed_bag_is_unreadable_before_recovery(killed_bag):
    bag, _ = killed_bag
    with pytest.raises(Exception):
        list(read_messages(bag))


def test_recovered_bag_holds_everything_up_to_one_second_before_the_kill(killed_bag):
    bag, kill_ns = killed_bag
    report = recover(bag)
    assert not report.was_complete
    messages = list(read_messages(bag))
    indices = [int(m.message.data) for m in messages]
    assert indices == list(range(len(indices)))        # a gap-free prefix
    lost_s = (kill_ns - messages[-1].timestamp_ns) / 1e9
    assert 0.0 <= lost_s <= 1.0, f'lost {lost_s:.3f} s'
    assert report.recovered == {'/controller/command': len(messages)}
    assert report.recovered['/controller/command'] >= report.checkpoint['/controller/command']
    assert {t.name: t.count for t in bag_topics(bag)} == report.recovered
    assert (bag / (mcap_path(bag).name + '.damaged')).is_file()


def test_recovering_a_complete_bag_changes_nothing(killed_bag):
    bag, _ = killed_bag
    before = mcap_path(bag).read_bytes()
    report = recover(bag)
    assert report.was_complete and 'nothing to recover' in report.describe()
    assert mcap_path(bag).read_bytes() == before


def test_truncation_inside_a_chunk_keeps_the_chunks_before_it(tmp_path):
    from std_msgs.msg import String
    from rehab_robot.bag.writer import BagWriter, WriterOptions
    with BagWriter(tmp_path / 'bag', options=WriterOptions(chunk_bytes=4096)) as w:
        w.add_topic('/controller/command', 'std_msgs/msg/String')
        for i in range(2000):
            w.write_message('/controller/command', i, String(data=str(i)))
    path = mcap_path(tmp_path / 'bag')
    size = path.stat().st_size
    with open(path, 'r+b') as f:
        f.truncate(size // 2)
    report = recover(tmp_path / 'bag', keep_damaged=False)
    indices = [int(m.message.data) for m in read_messages(tmp_path / 'bag')]
    assert 0 < len(indices) < 2000 and indices == list(range(len(indices)))
    assert report.lost_tail_bytes > 0 and report.tail_error
    assert not os.path.exists(str(path) + '.damaged')


def test_missing_bag_file_is_reported(tmp_path):
    with pytest.raises(FileNotFoundError):
        recover(tmp_path)


def test_command_line_prints_the_report(killed_bag, capsys):
    from rehab_robot.bag.recover import main
    bag, _ = killed_bag
    assert main([str(bag)]) == 0
    assert str(bag) in capsys.readouterr().out
