"""The README stays true: quick start, every node, topic, parameter file, command and benchmark."""
import re
from pathlib import Path

import pytest

from rehab_robot import graph
from rehab_robot.cli import COMMANDS
from rehab_robot.commands.bench import BENCHES
from rehab_robot_entry_points import CONSOLE_SCRIPTS

REPO = Path(__file__).resolve().parent.parent
README = (REPO / 'README.md').read_text()


def test_quick_start_is_the_two_make_commands():
    head = README[:600]
    assert 'make run' in head and 'make test' in head


def test_topic_table_is_the_one_graph_generates():
    block = re.search(r'<!-- topics:begin -->\n(.*?)\n<!-- topics:end -->', README, re.S)
    assert block, 'README lost its topic-table markers'
    assert block.group(1) == graph.markdown_table(), (
        'README topic table is stale: regenerate it from rehab_robot.graph.markdown_table()')


@pytest.mark.parametrize('name', [e.split('=')[0].strip() for e in CONSOLE_SCRIPTS])
def test_every_executable_is_documented(name):
    assert re.search(rf'`{re.escape(name)}[` ]', README), f'{name} is not in the README'


@pytest.mark.parametrize('name', sorted(COMMANDS))
def test_every_command_is_documented(name):
    assert f'rehab-robot {name}' in README


@pytest.mark.parametrize('name', BENCHES)
def test_every_benchmark_is_documented(name):
    assert re.search(rf'bench [^`]*\b{name}\b', README), f'benchmark {name} not in the README'


@pytest.mark.parametrize('path', sorted(p.name for p in (REPO / 'config').iterdir()))
def test_every_parameter_file_is_documented(path):
    assert f'config/{path}' in README


def test_no_placeholder_is_left():
    assert 'PLACEHOLDER' not in README
