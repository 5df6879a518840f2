"""`rehab-robot bench loop`: the whole graph's control loop with the recorder running.

Two recorded passive circle sessions (session.run_session, private domain):

* real time — measured by the robot itself: sim_hardware notes when it published each /joint_states
  and when the /joint_commands carrying that stamp arrived (core.loop_timing; its closing log line).
  From them: the latency state → answer (p50/p99 [ms]: both DDS hops, the controller's work and its
  scheduling), the controller's period error (|interval between consecutive answers − 2 ms|,
  p50/p99 [ms]) and missed periods (states no command answered [%]), from 1 s after the first
  answer. (An earlier version measured at a subscriber in this process, which the session loop
  spins every 50 ms: its arrival times were its own delays, not the loop's.)
* lockstep — the real-time factor: graph seconds / wall seconds over the task's running phase.

CPU: cores per node over the running phase (RunningNode.cpu_seconds, /proc), and the whole graph's
sum (this process's subscriber is not part of the graph and not counted). The JSON lists the
issue's targets next to what was measured.
"""
from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

TARGETS = {'period_error_p99_ms': 1.0, 'missed_percent': 0.5, 'real_time_factor': 1.5, 'latency_p99_ms': 3.0,
           'graph_cores': 1.5}


class _Probe:
    """The session hook: CPU samples and graph time over the running phase."""

    def __init__(self) -> None:
        self.cpu_start: dict[str, float] | None = None
        self.cpu_end: dict[str, float] = {}
        self.wall: list[float] = []
        self.graph_ns: list[int] = []

    def __call__(self, sup, monitor) -> None:
        now = time.monotonic()
        cpu = {n.name: n.cpu_seconds() for n in sup.nodes}
        if self.cpu_start is None:
            self.cpu_start = cpu
        self.cpu_end = cpu
        self.wall.append(now)
        self.graph_ns.append(monitor.last_graph_ns or 0)

    def cores(self) -> dict[str, float]:
        span = self.wall[-1] - self.wall[0] if len(self.wall) > 1 else 0.0
        out = {}
        for name, end in self.cpu_end.items():
            start = (self.cpu_start or {}).get(name)
            if span > 0 and start is not None and end is not None:
                out[name] = round((end - start) / span, 3)
        out['graph_total'] = round(sum(out.values()), 3)
        return out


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


def _realtime_figures(log_dir: Path) -> dict:
    """The loop timing sim_hardware logged at close (core.loop_timing.LoopTiming.summary)."""
    from ..nodes.sim_hardware import LOOP_TIMING_PREFIX
    text = (log_dir / 'sim_hardware.log').read_text()
    lines = [line.split(LOOP_TIMING_PREFIX, 1)[1] for line in text.splitlines() if LOOP_TIMING_PREFIX in line]
    if not lines:
        raise RuntimeError(f'sim_hardware logged no loop timing in {log_dir / "sim_hardware.log"}')
    t = json.loads(lines[-1])
    return {'commands': t['commands'], 'joint_states': t['states'], 'period_error_ms': t['period_error_ms'],
            'missed_periods': t['unanswered'], 'missed_percent': t['unanswered_percent'],
            'latency_ms': t['latency_ms']}


def run(quick: bool) -> dict:
    period = 4.0 if quick else 8.0
    with tempfile.TemporaryDirectory(prefix='bench_loop_') as tmp:
        rt_probe, ls_probe = _Probe(), _Probe()
        rt = _session('realtime', period, rt_probe, Path(tmp))
        ls = _session('lockstep', period, ls_probe, Path(tmp))
        realtime = _realtime_figures(Path(tmp) / 'logs_realtime')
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
        'note': 'period error, misses and latency are measured by sim_hardware (publication of each state, '
                'arrival of its answer), CPU over the task running phase from /proc; the machine is shared, so '
                'load from other processes shows up in every figure',
    }
