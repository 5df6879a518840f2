"""launch_testing-style helpers: node processes on a private DDS domain, a test-side node, waits.

No launch_testing in these wheels, so tests do by hand what it does: start each node as a real
process (``python -m rehab_robot.nodes.<name>``), talk to it from a test-side rclpy node in its own
context, wait on conditions (never sleep), and on teardown stop every process with SIGINT and check
that it exited 0 within 2 s.

Isolation: every :class:`TestGraph` holds a ``ROS_DOMAIN_ID`` of its own, locked machine-wide with
``flock`` on ``/tmp/rehab_robot_domains/<id>.lock`` (released when the graph closes or its process
dies), so parallel pytest workers and other people's test runs on the same machine never share a
domain; discovery is limited to this host (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``).
"""
from __future__ import annotations

import fcntl
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .launch import param_text

#: Domain ids valid on Linux without port clashes with the ephemeral range (ROS 2 docs).
DOMAIN_IDS = tuple(range(1, 102)) + tuple(range(215, 233))
LOCK_DIR = Path(tempfile.gettempdir()) / 'rehab_robot_domains'
STOP_TIMEOUT_S = 2.0


class WaitTimeout(AssertionError):
    """A waited-for condition did not come true in time."""


def wait_for(condition: Callable[[], bool], timeout: float, *, poll: float = 0.01, what: str = '',
             spin: Callable[[float], None] | None = None) -> None:
    """Return once ``condition()`` is true; raise WaitTimeout after ``timeout`` [s].

    ``spin(dt)`` (e.g. :meth:`TestGraph.spin`) runs between checks instead of sleeping ``poll``.
    """
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise WaitTimeout(f'timed out after {timeout} s waiting for {what or condition}')
        if spin is None:
            time.sleep(poll)
        else:
            spin(poll)


class DomainLock:
    """An exclusive, machine-wide claim on one ROS_DOMAIN_ID."""

    def __init__(self) -> None:
        LOCK_DIR.mkdir(exist_ok=True)
        start = (os.getpid() * 7919 + time.monotonic_ns()) % len(DOMAIN_IDS)
        for i in range(len(DOMAIN_IDS)):
            domain = DOMAIN_IDS[(start + i) % len(DOMAIN_IDS)]
            fd = os.open(LOCK_DIR / f'{domain}.lock', os.O_CREAT | os.O_RDWR, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            self.domain_id, self._fd = domain, fd
            return
        raise RuntimeError(f'all {len(DOMAIN_IDS)} ROS domain ids are in use on this machine')

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


@dataclass
class NodeProcess:
    """A node running as a separate process; output goes to files (no pipe can fill and block it)."""
    name: str
    popen: subprocess.Popen
    stdout_path: Path
    stderr_path: Path
    expect_exit: int = 0
    returncode: int | None = None

    def output(self) -> str:
        """Everything the process wrote so far (stdout, then stderr)."""
        return (f'--- {self.name} stdout ---\n{_read(self.stdout_path)}'
                f'--- {self.name} stderr ---\n{_read(self.stderr_path)}')

    def running(self) -> bool:
        return self.popen.poll() is None

    def stop(self, sig: int = signal.SIGINT, timeout: float = STOP_TIMEOUT_S) -> int | None:
        """Send ``sig`` and wait up to ``timeout`` [s]; returns the exit code (None if still running)."""
        if self.popen.poll() is None and self.returncode is None:
            self.popen.send_signal(sig)
        try:
            self.returncode = self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            return None
        return self.returncode

    def kill(self) -> None:
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait()


def _read(path: Path) -> str:
    try:
        return path.read_text(errors='replace')
    except OSError:
        return ''


@dataclass
class TestGraph:
    """A private ROS graph for one test: its domain, its node processes and a test-side node."""
    workdir: Path
    lock: DomainLock = field(default_factory=DomainLock)
    processes: list[NodeProcess] = field(default_factory=list)

    def __post_init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.workdir = Path(self.workdir)
        self.env = dict(os.environ, ROS_DOMAIN_ID=str(self.domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                        PYTHONUNBUFFERED='1', RCUTILS_COLORIZED_OUTPUT='0')
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node(f'test_side_{os.getpid()}', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    __test__ = False   # not a pytest test class

    @property
    def domain_id(self) -> int:
        return self.lock.domain_id

    def start(self, module: str, *, params: dict | None = None, ros_args: list[str] = (), args: list[str] = (),
              name: str | None = None, expect_exit: int = 0) -> NodeProcess:
        """Start ``python -m <module> [args] --ros-args -p k:=v … [ros_args]`` on this graph's domain.

        ``module`` may also be the path of a script (ending in .py). ``expect_exit`` is the exit
        code the teardown check expects (0 unless the test makes the node fail on purpose).
        """
        target = [module] if module.endswith('.py') else ['-m', module]
        argv = [sys.executable, *target, *args, '--ros-args']
        for key, value in (params or {}).items():
            argv += ['-p', f'{key}:={param_text(value)}']
        argv += list(ros_args)
        name = name or Path(module).stem.rsplit('.', 1)[-1]
        n = len(self.processes)
        out, err = self.workdir / f'{name}_{n}.out', self.workdir / f'{name}_{n}.err'
        popen = subprocess.Popen(argv, env=self.env, cwd=self.workdir, stdout=open(out, 'wb'),
                                 stderr=open(err, 'wb'), start_new_session=True)
        proc = NodeProcess(name=name, popen=popen, stdout_path=out, stderr_path=err, expect_exit=expect_exit)
        self.processes.append(proc)
        return proc

    def spin(self, timeout: float = 0.01) -> None:
        """Run the test-side node's callbacks for up to ``timeout`` [s]."""
        self.executor.spin_once(timeout_sec=timeout)

    def wait_for(self, condition: Callable[[], bool], timeout: float, what: str = '') -> None:
        """wait_for() while spinning the test-side node."""
        wait_for(condition, timeout, what=what, spin=self.spin)

    def wait_for_publisher(self, topic: str, timeout: float = 10.0) -> None:
        self.wait_for(lambda: self.node.count_publishers(topic) > 0, timeout, f'a publisher on {topic}')

    def wait_for_subscriber(self, publisher, timeout: float = 10.0) -> None:
        self.wait_for(lambda: publisher.get_subscription_count() > 0, timeout,
                      f'a subscriber on {publisher.topic_name}')

    def collect(self, topic: str, msg_type, qos, *, raw: bool = False) -> list:
        """Subscribe on the test side; returns the list (msg, receive time.monotonic() [s]) fills."""
        got: list = []
        self.node.create_subscription(msg_type, topic, lambda m: got.append((m, time.monotonic())), qos, raw=raw)
        return got

    def stop_all(self, sig: int = signal.SIGINT) -> dict[str, tuple[int | None, int]]:
        """Stop every process still running (all signalled at once, then each given 2 s).

        Returns name#i → (exit code or None if it did not stop in time, the expected code) for
        every process whose code differs from what was expected.
        """
        for proc in self.processes:
            if proc.running():
                proc.popen.send_signal(sig)
        bad = {}
        for i, proc in enumerate(self.processes):
            code = proc.stop(sig)
            if code != proc.expect_exit:
                bad[f'{proc.name}#{i}'] = (code, proc.expect_exit)
        return bad

    def close(self) -> None:
        """Kill whatever is left, shut the test-side node down, release the domain."""
        import rclpy
        for proc in self.processes:
            proc.kill()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.lock.release()
