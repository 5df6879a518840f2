"""The shared node machinery: typed parameters checked at start and on change, run_node's exit codes."""
from __future__ import annotations

import math
import signal
from pathlib import Path

import pytest
from rclpy.parameter import Parameter

from rehab_robot.core.errors import ConfigurationError
from rehab_robot.nodes.runtime import EXIT_BAD_PARAMETER, ParamSpec, RehabNode
from rehab_robot.testing import WaitTimeout

DEMO = str(Path(__file__).with_name('demo_node.py'))


# ----------------------------------------------------------------------------- ParamSpec (no ROS)

@pytest.mark.parametrize('value, why', [(math.nan, 'finite'), (11.0, 'within'), (-0.1, 'within'),
                                        ('x', 'type'), (True, 'type')])
def test_float_parameter_problems_are_named(value, why):
    spec = ParamSpec(name='gain', default=1.0, lo=0.0, hi=10.0, description='')
    assert why in spec.problem(value)


def test_choices_and_required_are_enforced():
    assert 'one of' in ParamSpec(name='m', default='a', choices=('a', 'b'), description='').problem('c')
    assert ParamSpec(name='bag', default='', required=True, description='').problem('') == 'is required'


def test_invalid_default_is_refused_at_definition():
    with pytest.raises(ConfigurationError, match='gain'):
        ParamSpec(name='gain', default=20.0, lo=0.0, hi=10.0, description='')


def test_descriptor_carries_range_and_read_only():
    d = ParamSpec(name='n', default=3, lo=1, hi=5, read_only=True, description='count').descriptor()
    assert (d.integer_range[0].from_value, d.integer_range[0].to_value, d.read_only) == (1, 5, True)
    f = ParamSpec(name='g', default=1.0, lo=0.0, hi=2.0, description='').descriptor()
    assert (f.floating_point_range[0].from_value, f.floating_point_range[0].to_value) == (0.0, 2.0)


# ------------------------------------------------------------------------ in-process (test context)

def test_warn_throttled_logs_once_per_period(ros_graph):
    node = RehabNode('throttle_test', context=ros_graph.context)
    try:
        assert node.warn_throttled('k', 'first', period=0.2)
        assert not node.warn_throttled('k', 'again', period=0.2)
        assert node.warn_throttled('other', 'another key', period=0.2)
        import time
        t0 = time.monotonic()
        ros_graph.wait_for(lambda: time.monotonic() - t0 > 0.2, 2.0)
        assert node.warn_throttled('k', 'after the period', period=0.2)
    finally:
        node.destroy_node()


def test_use_sim_time_follows_clock_topic(ros_graph):
    from rehab_robot import convert, graph
    node = RehabNode('sim_time_test', context=ros_graph.context,
                     parameter_overrides=[Parameter('use_sim_time', value=True)])
    ros_graph.executor.add_node(node)
    try:
        pub = ros_graph.node.create_publisher(graph.CLOCK.msg_class(), '/clock', graph.CLOCK.qos.to_rclpy())
        ros_graph.wait_for_subscriber(pub)

        def clock_reached():
            pub.publish(convert.clock_msg(42.5))
            return node.get_clock().now().nanoseconds == 42_500_000_000
        ros_graph.wait_for(clock_reached, 5.0, 'the node clock to show /clock time')
    finally:
        ros_graph.executor.remove_node(node)
        node.destroy_node()


# ------------------------------------------------------------------------------- as a real process

@pytest.mark.parametrize('ros_args, name', [
    (['-p', 'gain:=12.0'], 'gain'), (['-p', 'gain:=.nan'], 'gain'), (['-p', 'mode:=fast'], 'mode'),
    (['-p', 'fixed:=9'], 'fixed'), (['-p', 'gian:=1.0'], 'gian'),
])
def test_invalid_parameter_stops_the_node_with_exit_2_naming_it(ros_graph, ros_args, name):
    proc = ros_graph.start(DEMO, ros_args=ros_args, expect_exit=EXIT_BAD_PARAMETER)
    assert proc.popen.wait(20) == EXIT_BAD_PARAMETER, proc.output()
    assert f'parameter {name} =' in proc.output()


def test_params_file_is_honoured_and_int_is_taken_for_float(ros_graph, tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text('demo:\n  ros__parameters:\n    gain: 2\n    mode: active\n')
    proc = ros_graph.start(DEMO, ros_args=['--params-file', str(params)])
    ros_graph.wait_for(lambda: 'started' in proc.output() or not proc.running(), 20, 'the demo node to start')
    assert 'started gain=2.0 mode=active fixed=3' in proc.output()


def test_bad_value_in_params_file_exits_2(ros_graph, tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text('demo:\n  ros__parameters:\n    gain: -1.0\n')
    proc = ros_graph.start(DEMO, ros_args=['--params-file', str(params)], expect_exit=EXIT_BAD_PARAMETER)
    assert proc.popen.wait(20) == EXIT_BAD_PARAMETER
    assert 'parameter gain = -1.0' in proc.output()


def test_changes_are_validated_with_a_reason(ros_graph):
    from rclpy.parameter_client import AsyncParameterClient
    proc = ros_graph.start(DEMO)
    client = AsyncParameterClient(ros_graph.node, 'demo')
    ros_graph.wait_for(lambda: client.services_are_ready(), 20, 'the demo parameter services')

    def set_(name, value):
        # A first request right after discovery can be lost while the server's reply path is still
        # matching (DDS services); setting a parameter again is harmless, so ask again.
        for attempt in range(3):
            future = client.set_parameters([Parameter(name, value=value)])
            try:
                ros_graph.wait_for(future.done, 5, f'set {name}')
                return future.result().results[0]
            except WaitTimeout:
                if attempt == 2:
                    raise
    assert set_('gain', 5.0).successful
    bad = set_('gain', math.nan)
    assert not bad.successful and 'gain' in bad.reason
    bad = set_('mode', 'fast')
    assert not bad.successful and 'mode' in bad.reason and 'one of' in bad.reason
    assert not set_('fixed', 4).successful          # read-only
    assert proc.running()


@pytest.mark.parametrize('executor', ['single', 'events'])
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_stops_the_node_with_exit_0_within_2_s(ros_graph, sig, executor):
    proc = ros_graph.start(DEMO, args=[executor])
    ros_graph.wait_for(lambda: 'started' in proc.output() or not proc.running(), 20, 'the demo node to start')
    assert proc.stop(sig, timeout=2.0) == 0, proc.output()
