"""`rehab-robot bench loop`: the whole graph's control loop with the recorder running.

Two recorded passive circle sessions (session.run_session, private domain):

* real time — a subscriber in this process takes /joint_states and /joint_commands raw (never
  deserialised: the stamp is read from the CDR header) and keeps each message's arrival time
  (time.monotonic). From them: the controller's period error (|interval between consecutive
  /joint_commands − 2 ms|, p50/p99 [ms]), missed periods (/joint_states stamps no /joint_commands
  answered [%]), and the latency from a /joint_states arriving to the /joint_commands carrying its
  stamp arriving (p50/p99 [ms]; both measured at the same subscriber, so it includes the
  controller's work and one DDS hop each way, not the simulator's);
* lockstep — the real-time factor: graph seconds / wall seconds over the task's running phase.

CPU: cores per node over the running phase (RunningNode.cpu_seconds, /proc), and the whole graph's
sum (this process's subscriber is not part of the graph and not counted). The JSON lists the
issue's targets next to what was measured.
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from .. import convert

TARGETS = {'period_error_p99_ms': 1.0, 'missed_percent': 0.5, 'real_time_factor': 1.5, 'latency_p99_ms': 3.0,
           'graph_cores': 1.5}
PERIOD_S = 0.002


class _Probe:
    """The session hook: raw subscriptions on the monitor's node, CPU samples over the running phase."""

    def __init__(self, *, listen: bool):
        self.listen = listen
        self.js: dict[int, float] = {}
        self.cmd: list[tuple[int, float]] = []
        self.cpu_start: dict[str, float] | None = None
        self.cpu_end: dict[str, float] = {}
        self.wall: list[float] = []
        self.graph_ns: list[int] = []

    def __call__(self, sup, monitor) -> None:
        now = time.monotonic()
        cpu = {n.name: n.cpu_seconds() for n in sup.nodes}
        if self.cpu_start is None:
            self.cpu_start = cpu
            if self.listen:
                self._subscribe(monitor.node)
        self.cpu_end = cpu
        self.wall.append(now)
        self.graph_ns.append(monitor.last_graph_ns or 0)

    def _subscribe(self, node) -> None:
        from .. import graph
        qos = graph.JOINT_STATES.qos.to_rclpy(depth=100)
        node.create_subscription(graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.name,
                                 lambda raw: self.js.setdefault(convert.header_stamp_ns(raw), time.monotonic()), qos, raw=True)
        node.create_subscription(graph.JOINT_COMMANDS.msg_class(), graph.JOINT_COMMANDS.name,
                                 lambda raw: self.cmd.append((convert.header_stamp_ns(raw), time.monotonic())),
                                 graph.JOINT_COMMANDS.qos.to_rclpy(depth=100), raw=True)

    def cores(self) -> dict[str, float]:
        span = self.wall[-1] - self.wall[0] if len(self.wall) > 1 else 0.0
        out = {}
        for name, end in self.cpu_end.items():
            start = (self.cpu_start or {}).get(name)
            if span > 0 and start is not None and end is not None:
                out[name] = round((end - start) / span, 3)
        out['graph_total'] = round(sum(out.values()), 3)
        return out


def _percentiles(x, unit: float) -> dict[str, float | None]:
    if len(x) == 0:
        return {'p50': None, 'p99': None, 'max': None}
    x = np.asarray(x) / unit
    return {'p50': round(float(np.percentile(x, 50)), 3), 'p99': round(float(np.percentile(x, 99)), 3),
            'max': round(float(x.max()), 3)}


def _session(clock: str, period: float, probe: _Probe, workdir: Path):
    from ..session import SessionConfig, run_session
    from ..testing import DomainLock
    lock = DomainLock()
    try:
        cfg = SessionConfig(mode='passive', laps=1, period=period, clock=clock, quiet=True, domain_id=lock.domain_id,
                            record_dir=str(workdir / f'bags_{clock}'), log_dir=str(workdir / f'logs_{clock}'))
        return run_session(cfg, during=probe)
    finally:
        lock.release()


def _realtime_figures(probe: _Probe) -> dict:
    cmd = sorted(probe.cmd, key=lambda c: c[1])
    # the running phase only (the probe subscribed at its start); the first second lets discovery settle
    t0 = cmd[0][1] + 1.0 if cmd else 0.0
    cmd = [c for c in cmd if c[1] >= t0]
    arrivals = np.array([t for _, t in cmd])
    intervals = np.diff(arrivals)
    answered = {s for s, _ in cmd}
    stamps = sorted(s for s, t in probe.js.items() if t >= t0)
    if stamps:   # up to the last answered stamp (the end of the window is still in flight)
        stamps = [s for s in stamps if s <= max(answered, default=0)]
    missed = sum(1 for s in stamps if s not in answered)
    latency = [t - probe.js[s] for s, t in cmd if s in probe.js]
    return {'commands': len(cmd), 'joint_states': len(stamps),
            'period_error_ms': _percentiles(np.abs(intervals - PERIOD_S), 1e-3),
            'missed_periods': missed, 'missed_percent': round(100.0 * missed / max(1, len(stamps)), 3),
            'latency_ms': _percentiles(latency, 1e-3)}


def run(quick: bool) -> dict:
    period = 4.0 if quick else 8.0
    with tempfile.TemporaryDirectory(prefix='bench_loop_') as tmp:
        rt_probe, ls_probe = _Probe(listen=True), _Probe(listen=False)
        rt = _session('realtime', period, rt_probe, Path(tmp))
        ls = _session('lockstep', period, ls_probe, Path(tmp))
    realtime = _realtime_figures(rt_probe)
    wall = ls_probe.wall[-1] - ls_probe.wall[0] if len(ls_probe.wall) > 1 else 0.0
    graph_s = (ls_probe.graph_ns[-1] - ls_probe.graph_ns[0]) / 1e9 if ls_probe.graph_ns else 0.0
    rtf = graph_s / wall if wall > 0 else None
    cores = rt_probe.cores()
    measured = {'period_error_p99_ms': realtime['period_error_ms']['p99'], 'missed_percent': realtime['missed_percent'],
                'real_time_factor': None if rtf is None else round(rtf, 3),
                'latency_p99_ms': realtime['latency_ms']['p99'], 'graph_cores': cores['graph_total']}
    higher_is_better = {'real_time_factor'}
    met = {k: (v is not None and (v >= TARGETS[k] if k in higher_is_better else v <= TARGETS[k]))
           for k, v in measured.items()}
    return {
        'realtime': {**realtime, 'session': rt.as_dict()['wrist_path_error_mm'], 'completed': rt.completed,
                     'protective_stops': rt.protective_stops, 'cpu_cores_running': cores},
        'lockstep': {'graph_seconds': round(graph_s, 3), 'wall_seconds': round(wall, 3),
                     'real_time_factor': measured['real_time_factor'], 'completed': ls.completed,
                     'session': ls.as_dict()['wrist_path_error_mm'], 'cpu_cores_running': ls_probe.cores()},
        'targets': TARGETS, 'measured': measured, 'met': met,
        'note': 'period error and latency are measured at a raw subscriber in the bench process (arrival times), '
                'CPU over the task running phase from /proc; the machine is shared, so load from other '
                'processes shows up in every figure',
    }
