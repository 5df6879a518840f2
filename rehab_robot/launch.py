"""Starting and supervising node processes, as a launch file would (launch/launch_ros are not installed).

Used by `rehab-robot session` and by the launch_testing-style tests. Each node runs as its own process:
``python -m rehab_robot.nodes.<executable> --ros-args -r __node:=<name> --params-file F -p k:=v``.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True, kw_only=True)
class NodeSpec:
    """One node process: executable (module in rehab_robot.nodes), node name, parameters."""
    executable: str
    name: str | None = None
    params: dict[str, object] = field(default_factory=dict)
    params_files: tuple[str, ...] = ()
    extra_args: tuple[str, ...] = ()
    #: scheduling priority change for the process (os.nice; < 0 = more CPU when the machine is busy,
    #: allowed to root or with CAP_SYS_NICE; silently kept at 0 where not allowed)
    nice: int = 0

    @property
    def node_name(self) -> str:
        return self.name or self.executable

    def command(self) -> list[str]:
        """The command line: the module run by this interpreter, then standard ROS arguments."""
        cmd = [sys.executable, '-m', f'rehab_robot.nodes.{self.executable}', *self.extra_args, '--ros-args',
               '-r', f'__node:={self.node_name}']
        for path in self.params_files:
            cmd += ['--params-file', str(path)]
        for key, value in self.params.items():
            cmd += ['-p', f'{key}:={param_text(value)}']
        return cmd


def param_text(value: object) -> str:
    """A parameter value as `-p name:=VALUE` text (YAML, as rcl parses it)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return json.dumps(list(value))
    return str(value)


def ros_environment(domain_id: int, *, base: dict[str, str] | None = None) -> dict[str, str]:
    """An environment for one isolated graph: its own ROS_DOMAIN_ID, discovery limited to this host."""
    if not 0 <= domain_id <= 232:
        raise ValueError(f'ROS_DOMAIN_ID {domain_id!r} must be within [0, 232]')
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('PYTHONUNBUFFERED', '1')
    env.setdefault('RCUTILS_LOGGING_BUFFERED_STREAM', '0')
    return env


def _niceness(increment: int):
    def apply() -> None:
        try:
            os.nice(increment)
        except OSError:   # not permitted: run at normal priority
            pass
    return apply


@dataclass
class RunningNode:
    """A started node process and where its output goes."""
    spec: NodeSpec
    process: subprocess.Popen
    log_path: Path | None

    @property
    def name(self) -> str:
        return self.spec.node_name

    def poll(self) -> int | None:
        return self.process.poll()

    def cpu_seconds(self) -> float | None:
        """CPU time [s] (user + system) the process has used so far; None once it has ended."""
        return process_cpu_seconds(self.process.pid)

    def log_tail(self, chars: int = 2000) -> str:
        if self.log_path is None or not self.log_path.exists():
            return ''
        return self.log_path.read_text(errors='replace')[-chars:]


def process_cpu_seconds(pid: int) -> float | None:
    """CPU time [s] (user + system) process ``pid`` has used so far; None if it is gone (Linux /proc)."""
    try:
        fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    except (OSError, IndexError):
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


class Supervisor:
    """Starts node processes, notices when one dies, and stops them all (SIGINT, then SIGTERM, SIGKILL)."""

    def __init__(self, env: dict[str, str], log_dir: Path | None = None):
        self.env = env
        self.log_dir = log_dir
        self.nodes: list[RunningNode] = []
        #: name → seconds from SIGINT to exit (at most; stop_all), for nodes that exited within the timeout
        self.exit_seconds: dict[str, float] = {}
        if log_dir is not None:
            log_dir.mkdir(parents=True, exist_ok=True)

    def start(self, spec: NodeSpec) -> RunningNode:
        log_path = None if self.log_dir is None else self.log_dir / f'{spec.node_name}.log'
        out = subprocess.DEVNULL if log_path is None else open(log_path, 'wb')  # noqa: SIM115
        try:
            proc = subprocess.Popen(spec.command(), env=self.env, stdout=out, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, start_new_session=True,
                                    preexec_fn=_niceness(spec.nice) if spec.nice else None)
        finally:
            if log_path is not None:
                out.close()
        node = RunningNode(spec=spec, process=proc, log_path=log_path)
        self.nodes.append(node)
        return node

    def dead(self) -> list[RunningNode]:
        """Nodes whose process has ended."""
        return [n for n in self.nodes if n.poll() is not None]

    def stop(self, node: RunningNode, *, timeout: float = 2.0) -> int:
        """Stop one node: SIGINT, then SIGTERM, then SIGKILL; returns its exit code."""
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)):
            if node.poll() is not None:
                break
            try:
                node.process.send_signal(sig)
            except ProcessLookupError:
                break
            try:
                node.process.wait(wait)
            except subprocess.TimeoutExpired:
                continue
        return node.process.wait()

    def stop_all(self, *, timeout: float = 2.0, order: list[str] | None = None,
                 last: tuple[str, ...] = ()) -> dict[str, int]:
        """Stop every node (in ``order`` first when given); name → exit code.

        All nodes get SIGINT at once and ``timeout`` [s] to exit (then SIGTERM, SIGKILL); the nodes
        named in ``last`` (e.g. the recorder) are signalled only once every other node has exited,
        so they see everything the others published up to their very end."""
        names = [n.name for n in self.nodes]
        rank = order or names
        ordered = sorted(self.nodes, key=lambda n: rank.index(n.name) if n.name in rank else len(names))
        codes = self._stop_group([n for n in ordered if n.name not in last], timeout)
        codes.update(self._stop_group([n for n in ordered if n.name in last], timeout))
        return {n.name: codes[n.name] for n in ordered}

    def _stop_group(self, nodes: list[RunningNode], timeout: float) -> dict[str, int]:
        for node in nodes:
            if node.poll() is None:
                node.process.send_signal(signal.SIGINT)
        signalled = time.monotonic()
        deadline = signalled + timeout
        codes = {}
        for node in nodes:
            try:
                node.process.wait(max(0.0, deadline - time.monotonic()))
                # an upper bound: every node of the group got SIGINT at `signalled`
                self.exit_seconds.setdefault(node.name, time.monotonic() - signalled)
            except subprocess.TimeoutExpired:
                pass
            codes[node.name] = self.stop(node, timeout=0.5) if node.poll() is None else node.poll()
        return codes
