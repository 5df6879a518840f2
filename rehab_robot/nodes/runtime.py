"""Machinery every rehab_robot node shares: typed parameters, throttled warnings, and ``run_node``.

* :class:`ParamSpec` + :meth:`RehabNode.declare_params`: parameters declared with type, description,
  range (``FloatingPointRange``/``IntegerRange``), choices and read-only flag; every value — default,
  ``--ros-args -p``, ``--params-file`` — is validated at start (an invalid one stops the node with
  exit code 2 and a message naming it), and every later change is validated by an
  ``add_on_set_parameters_callback`` that refuses a bad value with the reason. A parameter in a
  params file that no node declares is an error too (a typo must not silently do nothing).
* :meth:`RehabNode.warn_throttled`: at most one warning per key and period, on a steady clock (sim
  time may stand still), counting what it suppressed.
* :func:`run_node`: init, build the node, spin, stop cleanly on SIGINT or SIGTERM (exit 0), always
  ``try_shutdown``. Spinning uses ``SingleThreadedExecutor`` by default or the ``EventsExecutor``
  driven by ``spin_once`` (its ``spin()`` burns a core and ignores signals in these wheels); see the
  README for what each costs at 500 Hz.
"""
from __future__ import annotations

import json
import math
import signal
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass

import rclpy
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType,
                                SetParametersResult)
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from ..core.errors import ConfigurationError, InvalidInput
from .heap import freeze_heap
from .scheduling import MAX_PRIORITY, set_fifo_priority

EXIT_OK = 0
#: The log line a node writes at close with its publish counts: this prefix, then JSON {topic: count}.
PUBLISHED_PREFIX = 'published messages: '
EXIT_ERROR = 1
EXIT_BAD_PARAMETER = 2
#: Parameters rclpy itself declares or reads; never reported as unknown.
_BUILTIN_PARAMETERS = ('use_sim_time', 'start_type_description_service')

Value = bool | int | float | str | list


@dataclass(frozen=True, kw_only=True)
class ParamSpec:
    """One node parameter: default (its type is the parameter's type), description, limits.

    ``lo``/``hi`` bound numbers (inclusive, NaN refused); ``choices`` bound strings; ``check`` is an
    extra test returning None if the value is fine, else the reason it is not. A ``required``
    parameter has an empty placeholder default that must be replaced at start.
    """
    name: str
    default: Value
    description: str
    lo: float | int | None = None
    hi: float | int | None = None
    choices: tuple[str, ...] | None = None
    read_only: bool = False
    check: Callable[[Value], str | None] | None = None
    required: bool = False

    def __post_init__(self) -> None:
        reason = None if self.required else self.problem(self.default)
        if reason:
            raise ConfigurationError(self.name, self.default, f'default is invalid: {reason}')

    def problem(self, value: Value) -> str | None:
        """Why ``value`` is not acceptable, or None."""
        if isinstance(self.default, bool) != isinstance(value, bool) or (
                isinstance(self.default, str) != isinstance(value, str)):
            return f'must be of type {type(self.default).__name__}'
        if self.required and value in ('', [], ['']):
            return 'is required'
        if isinstance(value, float) and not math.isfinite(value):
            return 'must be finite'
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if (self.lo is not None and not self.lo <= value) or (self.hi is not None and not value <= self.hi):
                return f'must be within [{self.lo}, {self.hi}]'
        if self.choices is not None and value not in self.choices:
            return f'must be one of {", ".join(self.choices)}'
        return self.check(value) if self.check else None

    def descriptor(self) -> ParameterDescriptor:
        """The ParameterDescriptor rclpy and `ros2 param describe` show."""
        text = self.description + (f' (one of: {", ".join(self.choices)})' if self.choices else '')
        desc = ParameterDescriptor(name=self.name, description=text, read_only=self.read_only)
        if isinstance(self.default, float) and self.lo is not None and self.hi is not None:
            desc.floating_point_range = [FloatingPointRange(from_value=float(self.lo), to_value=float(self.hi))]
        elif isinstance(self.default, int) and not isinstance(self.default, bool) and self.lo is not None \
                and self.hi is not None:
            desc.integer_range = [IntegerRange(from_value=int(self.lo), to_value=int(self.hi))]
        return desc


#: Parameters every node has (declared by RehabNode itself; `<node> --help` lists them too).
COMMON_PARAMS = (
    ParamSpec(name='realtime_priority', default=0, lo=0, hi=MAX_PRIORITY, read_only=True,
              description='SCHED_FIFO priority of the whole process (1-99; 0: normal scheduler). The session '
                          'sets it for the loop\'s nodes in real time (nodes/heap.py)'),
)


class RehabNode(Node):
    """An rclpy Node with validated parameters, throttled warnings and a ``close()`` hook."""

    def __init__(self, name: str, **kwargs):
        self.published: dict[str, int] = {}   # topic → messages published (logged at close)
        super().__init__(name, **kwargs)
        self._specs: dict[str, ParamSpec] = {}
        self._throttle: dict[str, tuple[float, int]] = {}
        self.add_on_set_parameters_callback(self._validate_changes)
        self.realtime_priority = int(self.declare_params(COMMON_PARAMS)['realtime_priority'])

    def apply_scheduling(self) -> None:
        """Switch the process to SCHED_FIFO when ``realtime_priority`` > 0 (a warning if the kernel refuses)."""
        why = set_fifo_priority(self.realtime_priority)
        if why:
            self.get_logger().warning(f'realtime_priority {self.realtime_priority}: {why}; '
                                      'running on the normal scheduler')
        elif self.realtime_priority:
            self.get_logger().info(f'SCHED_FIFO priority {self.realtime_priority} on every thread')

    def create_publisher(self, msg_type, topic, qos_profile, **kwargs):
        """rclpy's publisher, counting what it publishes (``published``, one log line at close): the
        number a recording is checked against, counted where the messages are made."""
        publisher = super().create_publisher(msg_type, topic, qos_profile, **kwargs)
        name = publisher.topic_name
        self.published.setdefault(name, 0)
        publish = publisher.publish
        counts = self.published

        def counted(msg) -> None:
            publish(msg)
            counts[name] += 1

        publisher.publish = counted
        return publisher

    @property
    def sim_time(self) -> bool:
        """True when the node runs on /clock (``use_sim_time``): the lockstep graph."""
        return bool(self.get_parameter('use_sim_time').value)

    def reader_qos(self, spec):
        """QoS for reading ``spec`` (a graph.TopicSpec): its contract depth, LOCKSTEP_DEPTH in sim time."""
        return spec.qos.reader(lockstep=self.sim_time)

    def declare_params(self, specs: tuple[ParamSpec, ...] | list[ParamSpec]) -> dict[str, Value]:
        """Declare and validate ``specs``; returns their start values. ConfigurationError names a bad one.

        An integer given for a float parameter (``rate: 2`` in YAML) is taken as that float.
        """
        values = {}
        overrides = getattr(self, '_parameter_overrides', None)
        for spec in specs:
            self._specs[spec.name] = spec
            given = overrides.get(spec.name) if overrides is not None else None
            value = spec.default if given is None else given.value
            if isinstance(spec.default, float) and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
                overrides[spec.name] = Parameter(spec.name, value=value)
            reason = spec.problem(value)
            if reason:
                raise ConfigurationError(spec.name, value, reason)
            try:
                self.declare_parameter(spec.name, spec.default, spec.descriptor())
            except ParameterException as exc:  # anything rclpy refuses that problem() did not foresee
                raise ConfigurationError(spec.name, value, str(exc)) from None
            values[spec.name] = value
        return values

    def param(self, name: str) -> Value:
        """The current value of a declared parameter."""
        return self.get_parameter(name).value

    def unknown_parameters(self) -> list[str]:
        """Parameters given to this node (params file, -p) that it never declared."""
        overrides = getattr(self, '_parameter_overrides', {}) or {}
        return sorted(n for n in overrides if not self.has_parameter(n) and n not in _BUILTIN_PARAMETERS
                      and not n.startswith('qos_overrides.'))

    def _validate_changes(self, params) -> SetParametersResult:
        for p in params:
            spec = self._specs.get(p.name)
            if spec is None:
                continue
            value = p.value
            if isinstance(spec.default, float) and p.type_ == ParameterType.PARAMETER_INTEGER:
                value = float(value)
            reason = spec.problem(value)
            if reason:
                return SetParametersResult(successful=False, reason=f'{p.name} = {p.value!r}: {reason}')
        return SetParametersResult(successful=True)

    def warn_throttled(self, key: str, msg: str, period: float = 1.0) -> bool:
        """Log ``msg`` as a warning unless ``key`` warned less than ``period`` [s] ago; True if logged."""
        now = time.monotonic()
        last, suppressed = self._throttle.get(key, (-math.inf, 0))
        if now - last < period:
            self._throttle[key] = (last, suppressed + 1)
            return False
        note = f' ({suppressed} similar suppressed)' if suppressed else ''
        self.get_logger().warning(msg + note)
        self._throttle[key] = (now, 0)
        return True

    def start(self) -> None:
        """Called by :func:`run_node` once the node is built and its parameters checked. Override as needed."""

    def close(self) -> None:
        """Release what the node holds (files, devices) before shutdown. Override as needed."""

    #: After SIGINT/SIGTERM, keep taking callbacks until none came for 50 ms, at most this long [s]
    #: (a recorder drains what is already queued for it; ``activity()`` counts callbacks done).
    drain_limit_s = 0.0

    def activity(self) -> int:
        """A counter that grows with every callback that did work (used to drain on stop)."""
        return 0

    def finish(self) -> None:
        """Ask :func:`run_node` to stop after the current callback (a node whose job is done)."""
        self.done = True

    done = False


class _StopFlag:
    """Set by SIGINT/SIGTERM; the spin loop checks it between callbacks (≤ 0.1 s latency)."""

    def __init__(self) -> None:
        self.signal: int | None = None

    def __call__(self, signum, frame) -> None:
        self.signal = signum

    def install(self) -> None:
        signal.signal(signal.SIGINT, self)
        signal.signal(signal.SIGTERM, self)


def make_executor(kind: str, context):
    """'single' → SingleThreadedExecutor; 'events' → rclpy's EventsExecutor (spin_once only!)."""
    if kind == 'single':
        return SingleThreadedExecutor(context=context)
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    raise InvalidInput('executor', kind, "must be 'single' or 'events'")


def run_node(factory: Callable[..., RehabNode], args: list[str] | None = None, *, executor: str = 'single',
             spin_period: float = 0.1) -> int:
    """Run the node ``factory(context=...)`` builds until SIGINT/SIGTERM; returns the process exit code.

    ``factory`` is typically the node class (its ``__init__`` passes ``**kwargs`` on to Node). The
    node may also end the run itself with :meth:`RehabNode.finish`.

    0 after a signal or an external shutdown, 2 when a parameter is invalid (the message names
    it), 1 on any other error (with its traceback). ``args`` default to sys.argv and may carry
    ``--ros-args`` (``-p name:=value``, ``--params-file FILE``, remappings).
    """
    stop = _StopFlag()
    stop.install()
    context = rclpy.Context()
    rclpy.init(args=sys.argv if args is None else args, context=context,
               signal_handler_options=SignalHandlerOptions.NO)
    node = None
    code = EXIT_OK
    try:
        node = _build(factory, context)
        spinner = make_executor(executor, context)
        spinner.add_node(node)
        freeze_heap()   # start-up's objects out of the collector's walks (nodes/heap.py)
        while stop.signal is None and context.ok() and not getattr(node, 'done', False):
            spinner.spin_once(timeout_sec=spin_period)
        if stop.signal is not None and context.ok():
            _drain(spinner, node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ConfigurationError, InvalidInput) as exc:
        _log(node, f'invalid parameter: {exc}')
        code = EXIT_BAD_PARAMETER
    except Exception:  # noqa: BLE001 - report, then shut down cleanly
        _log(node, f'stopped by an error:\n{traceback.format_exc()}')
        code = EXIT_ERROR
    finally:
        code = _close(node, code)
        rclpy.try_shutdown(context=context)
        _ignore_late_signals()
    return code


def _ignore_late_signals() -> None:
    """The node is down: ignore SIGINT/SIGTERM from now on. Python's finalisation restores the default
    handlers, so a second signal (a supervisor repeating itself) would otherwise end the process by
    the signal instead of with the clean exit code."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)


def _drain(spinner, node: RehabNode) -> None:
    deadline = time.monotonic() + getattr(node, 'drain_limit_s', 0.0)
    last = node.activity()
    while time.monotonic() < deadline:
        spinner.spin_once(timeout_sec=0.05)
        now = node.activity()
        if now == last:
            return
        last = now


def _build(factory: Callable[..., RehabNode], context) -> RehabNode:
    node = factory(context=context)
    unknown = node.unknown_parameters() if isinstance(node, RehabNode) else []
    if unknown:
        name = node.get_name()
        given = node._parameter_overrides[unknown[0]].value
        node.close()
        node.destroy_node()
        raise ConfigurationError(unknown[0], given, f'given to node {name} but not one of its parameters '
                                                   '(misspelt?)')
    if isinstance(node, RehabNode):
        node.apply_scheduling()
        node.start()
    return node


def _close(node: RehabNode | None, code: int) -> int:
    if node is None:
        return code
    try:
        if isinstance(node, RehabNode):
            node.close()
            node.get_logger().info(PUBLISHED_PREFIX + json.dumps(node.published, sort_keys=True))
        node.destroy_node()
    except Exception:  # noqa: BLE001 - a failing close must still shut down, but not look clean
        print(f'error while closing the node:\n{traceback.format_exc()}', file=sys.stderr)
        return code or EXIT_ERROR
    return code


def _log(node: Node | None, text: str) -> None:
    if node is not None:
        node.get_logger().error(text)
    else:
        print(f'[ERROR] {text}', file=sys.stderr)
