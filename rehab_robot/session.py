"""`rehab-robot session`: a whole rehabilitation session on the node graph, as a launch file would run it.

Starts every node as its own process (rehab_robot.launch.Supervisor) on one ROS domain, waits until the graph
is connected, lets the calibration window pass (EMG rest thresholds, force tare — the nodes do it on the first
``calibration_seconds`` of graph time), runs the task with a progress line, stops everything cleanly (the
recorder last, so the bag holds the end), and summarises: laps, wrist path error against the target circle
(RMS and max, mm), trigger activations, protective stops, the bag path, and any node that died (name, exit code).
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import convert, graph
from .config import load_patient
from .core.circle_task import CircleTask
from .core.path_metrics import Circle, path_error
from .launch import NodeSpec, Supervisor, ros_environment

NODES = ('sim_hardware', 'emg_preprocessor', 'force_sensor_driver', 'human_robot_ik', 'controller',
         'circle_trajectory')
RECORDER = 'session_recorder'


@dataclass(frozen=True, kw_only=True)
class SessionConfig:
    """What to run: mode, task, patient, clock, recording, and the task's timing."""
    mode: str = 'active'
    task: str = 'circle'
    laps: int = 1
    period: float = 8.0                 # [s] per lap
    patient_file: str = ''
    clock: str = 'realtime'
    record_dir: str | None = None
    seed: int = 0
    intent: str = 'following'
    strength: float = -1.0              # −1: the patient profile's
    emg_trigger: bool = True
    calibration_seconds: float = 2.0    # [s of graph time]
    domain_id: int = 0
    connect_timeout: float = 60.0       # [s wall]
    timeout: float = 0.0                # [s wall], 0: derived from the task length
    log_dir: str | None = None
    quiet: bool = False

    def __post_init__(self) -> None:
        checks = ((self.mode in ('passive', 'active'), 'mode', "must be 'passive' or 'active'"),
                  (self.task in ('circle', 'reach'), 'task', "must be 'circle' or 'reach'"),
                  (self.clock in ('realtime', 'lockstep'), 'clock', "must be 'realtime' or 'lockstep'"),
                  (1 <= self.laps <= 100, 'laps', 'must be within [1, 100]'),
                  (1.0 <= self.period <= 120.0, 'period', 'must be within [1, 120] s'),
                  (0.5 <= self.calibration_seconds <= 60.0, 'calibration_seconds', 'must be within [0.5, 60] s'),
                  (0 <= self.domain_id <= 232, 'domain_id', 'must be within [0, 232]'))
        for ok, name, why in checks:
            if not ok:
                raise ValueError(f'{name} = {getattr(self, name)!r}: {why}')

    @property
    def task_seconds(self) -> float:
        """Graph time the whole session takes: calibration, start hold, laps, the stop ramp [s]."""
        return self.calibration_seconds + 0.5 + self.laps * self.period + 2.0


@dataclass
class SessionResult:
    """What `rehab-robot session` prints at the end."""
    completed: bool
    laps: int = 0
    laps_target: int = 0
    rms_mm: float = math.nan
    max_mm: float = math.nan
    trigger_activations: int = 0
    protective_stops: list[str] = field(default_factory=list)
    bag: str | None = None
    died: dict[str, int] = field(default_factory=dict)
    exit_codes: dict[str, int] = field(default_factory=dict)
    wall_seconds: float = 0.0
    graph_seconds: float = 0.0
    cpu_cores: dict[str, float] = field(default_factory=dict)
    reason: str = ''

    def as_dict(self) -> dict:
        return {
            'completed': self.completed, 'laps': self.laps, 'laps_target': self.laps_target,
            'wrist_path_error_mm': {'rms': _round(self.rms_mm), 'max': _round(self.max_mm)},
            'trigger_activations': self.trigger_activations, 'protective_stops': self.protective_stops,
            'bag': self.bag, 'died': self.died, 'exit_codes': self.exit_codes,
            'wall_seconds': round(self.wall_seconds, 2), 'graph_seconds': round(self.graph_seconds, 3),
            'reason': self.reason, 'cpu_cores': {k: round(v, 3) for k, v in self.cpu_cores.items()},
        }


def _round(x: float) -> float | None:
    return None if not math.isfinite(x) else round(x, 3)


def node_specs(cfg: SessionConfig, bag_path: Path | None) -> list[NodeSpec]:
    """The processes of a session and their parameters."""
    sim_time = cfg.clock == 'lockstep'
    common = {'use_sim_time': sim_time}
    patient = {'patient_file': cfg.patient_file} if cfg.patient_file else {}
    calib = {'calibration_seconds': cfg.calibration_seconds}
    specs = [
        NodeSpec(executable='sim_hardware', params={
            'clock_mode': cfg.clock, 'seed': cfg.seed, 'intent': cfg.intent, 'strength': cfg.strength,
            **patient, **calib}),
        NodeSpec(executable='emg_preprocessor', params={**common, **patient, **calib}),
        NodeSpec(executable='force_sensor_driver', params={**common, **calib}),
        NodeSpec(executable='human_robot_ik', params={**common, **patient}),
        NodeSpec(executable='controller', params={**common, **calib, 'mode': cfg.mode,
                                                  'emg_trigger': cfg.emg_trigger}),
        NodeSpec(executable='circle_trajectory', params={**common, **patient, **calib, 'task': cfg.task,
                                                         'laps': cfg.laps, 'period': cfg.period}),
    ]
    if bag_path is not None:
        specs.append(NodeSpec(executable=RECORDER, params={**common, 'bag_path': str(bag_path)}))
    return specs


class SessionMonitor:
    """The session's own rclpy node: what it watches to show progress and build the summary."""

    def __init__(self, cfg: SessionConfig, circle: Circle | None):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.cfg = cfg
        self.circle = circle
        self.context = rclpy.Context()
        rclpy.init(args=['rehab_session', '--ros-args', '-p', f'use_sim_time:={str(cfg.clock == "lockstep").lower()}'],
                   context=self.context, domain_id=cfg.domain_id)
        self.node = rclpy.create_node('rehab_session', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.task_status = ''
        self.controller_level = None
        self.stops: list[str] = []
        self.trigger_on: dict[str, bool] = {}
        self.activations = 0
        self.wrist: list[np.ndarray] = []
        self.first_graph_time: float | None = None
        self.last_graph_time = 0.0   # [s] since the first /sim/human_pose
        self._sub(graph.topic('/controller/status'), self._on_status)
        self._sub(graph.topic('/emg/trigger'), self._on_trigger)
        self._sub(graph.topic('/sim/human_pose'), self._on_pose)
        self._sub(graph.topic('/task/status'), self._on_task)
        self.recorder: dict[str, tuple[int, int]] | None = None
        self._sub(graph.topic('/recorder/status'), self._on_recorder)

    def _sub(self, spec, callback) -> None:
        self.node.create_subscription(spec.msg_class(), spec.name, callback, spec.qos.to_rclpy())

    def _on_recorder(self, msg) -> None:
        try:
            self.recorder = convert.recorder_status_from_msg(msg).topics
        except convert.InvalidInput:
            pass

    def _on_task(self, msg) -> None:
        try:
            self.task_status = convert.task_status_from_msg(msg).text()
        except convert.InvalidInput:
            pass

    def _on_status(self, msg) -> None:
        try:
            status = convert.status_from_msg(msg)
        except convert.InvalidInput:
            return
        stopped = status.level >= 2
        if stopped and self.controller_level != 2:
            reason = status.values.get('stop_reason') or status.message
            self.stops.append(reason)
        self.controller_level = status.level

    def _on_trigger(self, msg) -> None:
        try:
            state = convert.trigger_from_msg(msg)
        except convert.InvalidInput:
            return
        for name, on in zip(state.movements, state.triggered):
            if on and not self.trigger_on.get(name, False):
                self.activations += 1
            self.trigger_on[name] = bool(on)

    def _on_pose(self, msg) -> None:
        try:
            pose = convert.arm_pose_from_msg(msg)
        except convert.InvalidInput:
            return
        if self.first_graph_time is None:
            self.first_graph_time = pose.stamp
        self.last_graph_time = pose.stamp - self.first_graph_time
        if self.task_status.startswith('running'):
            self.wrist.append(np.asarray(pose.wrist, dtype=float))

    def connected(self, recording: bool) -> tuple[bool, str]:
        """Every node is on the graph and every stream it needs has a publisher; else what is missing."""
        names = set(self.node.get_node_names())
        missing = [n for n in (*NODES, *((RECORDER,) if recording else ())) if n not in names]
        if missing:
            return False, f'waiting for nodes: {", ".join(missing)}'
        for topic in ('/joint_states', '/joint_commands', '/robot/joint_targets', '/human/arm_pose',
                      '/force/interaction_torque', '/emg/trigger'):
            if self.node.count_publishers(topic) == 0 or self.node.count_subscribers(topic) == 0:
                return False, f'waiting for {topic} to connect'
        if recording:
            # A subscriber ignores what was published before it matched: wait until the recorder has.
            if self.recorder is None:
                return False, 'waiting for the recorder'
            unmatched = [t for t in ('/joint_states', '/joint_commands', '/emg/raw', '/force/raw')
                         if self.recorder.get(t, (0, 0))[1] == 0]
            if unmatched:
                return False, f'waiting for the recorder to match {", ".join(unmatched)}'
        return True, 'connected'

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=max(0.0, min(0.05, end - time.monotonic())))

    def close(self) -> None:
        import rclpy
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _circle_for(cfg: SessionConfig) -> Circle | None:
    if cfg.task != 'circle':
        return None
    patient = load_patient(cfg.patient_file or None)
    task = CircleTask(laps=cfg.laps, period=cfg.period)
    return Circle(centre=tuple(task.centre_for(patient.shoulder_position)), normal=(0.0, 1.0, 0.0),
                  radius=task.diameter / 2)


def _say(cfg: SessionConfig, text: str, *, end: str = '\n') -> None:
    if not cfg.quiet:
        print(text, end=end, file=sys.stderr, flush=True)


def run_session(cfg: SessionConfig) -> SessionResult:
    """Run one session end to end and return its summary (the caller prints it)."""
    started = time.monotonic()
    bag_path = None
    if cfg.record_dir is not None:
        stamp = time.strftime('%Y%m%d_%H%M%S', time.gmtime())
        bag_path = Path(cfg.record_dir) / f'session_{cfg.mode}_{cfg.task}_{stamp}'
    env = ros_environment(cfg.domain_id)
    log_dir = Path(cfg.log_dir) if cfg.log_dir else None
    sup = Supervisor(env, log_dir=log_dir)
    result = SessionResult(completed=False, laps_target=cfg.laps, bag=str(bag_path) if bag_path else None)
    monitor = None
    try:
        monitor = SessionMonitor(cfg, _circle_for(cfg))
        specs = node_specs(cfg, bag_path)
        for spec in sorted(specs, key=lambda sp: sp.node_name != RECORDER):  # the recorder first
            sup.start(spec)
        result.reason = _supervise(cfg, sup, monitor, result)
    except KeyboardInterrupt:
        result.reason = 'interrupted'
    finally:
        _measure_cpu(sup, result, time.monotonic() - started)
        codes = sup.stop_all(order=[*NODES[::-1], RECORDER])
        result.exit_codes = codes
        if monitor is not None:
            _summarise(monitor, result)
            monitor.close()
        result.wall_seconds = time.monotonic() - started
    return result


def _supervise(cfg: SessionConfig, sup: Supervisor, monitor: SessionMonitor, result: SessionResult) -> str:
    deadline = time.monotonic() + cfg.connect_timeout
    why = ''
    while True:
        if (reason := _deaths(sup, result)):
            return reason
        ok, why = monitor.connected(cfg.record_dir is not None)
        if ok:
            break
        if time.monotonic() > deadline:
            return f'graph did not connect within {cfg.connect_timeout:g} s ({why})'
        monitor.spin(0.1)
    _say(cfg, f'[session] graph connected on ROS_DOMAIN_ID={cfg.domain_id}; calibrating at rest '
              f'({cfg.calibration_seconds:g} s)')
    timeout = cfg.timeout or (cfg.task_seconds * (4.0 if cfg.clock == 'lockstep' else 1.5) + 30.0)
    deadline = time.monotonic() + timeout
    last_print = 0.0
    while True:
        if (reason := _deaths(sup, result)):
            return reason
        if monitor.task_status == 'done':
            result.completed = True
            return 'task done'
        if time.monotonic() > deadline:
            return f'task did not finish within {timeout:.0f} s wall'
        now = time.monotonic()
        if now - last_print >= 1.0:
            last_print = now
            _say(cfg, f'[session] t={monitor.last_graph_time:6.1f} s  {monitor.task_status or "starting"}  '
                      f'triggers={monitor.activations}  stops={len(monitor.stops)}')
        monitor.spin(0.1)


def _measure_cpu(sup: Supervisor, result: SessionResult, wall: float) -> None:
    """Average cores each node used over the session (CPU time / wall time), and the graph's total."""
    if wall <= 0:
        return
    for node in sup.nodes:
        cpu = node.cpu_seconds()
        if cpu is not None:
            result.cpu_cores[node.name] = cpu / wall
    result.cpu_cores['total'] = sum(result.cpu_cores.values())


def _deaths(sup: Supervisor, result: SessionResult) -> str:
    dead = sup.dead()
    if not dead:
        return ''
    for node in dead:
        result.died[node.name] = node.poll()
    names = ', '.join(f'{n.name} (exit code {n.poll()})' for n in dead)
    return f'node died: {names}; session ended safely'


def _summarise(monitor: SessionMonitor, result: SessionResult) -> None:
    monitor.spin(0.0)
    result.trigger_activations = monitor.activations
    result.protective_stops = list(monitor.stops)
    result.graph_seconds = monitor.last_graph_time
    if monitor.circle is not None and len(monitor.wrist) >= 3:
        err = path_error(np.array(monitor.wrist), monitor.circle)
        result.rms_mm, result.max_mm, result.laps = err.rms * 1e3, err.max * 1e3, err.laps


def format_summary(result: SessionResult) -> str:
    """The human-readable summary block."""
    lines = ['session summary',
             f'  completed:            {"yes" if result.completed else "no"} ({result.reason})',
             f'  laps:                 {result.laps} of {result.laps_target}',
             f'  wrist path error:     RMS {result.rms_mm:.2f} mm, max {result.max_mm:.2f} mm',
             f'  trigger activations:  {result.trigger_activations}',
             f'  protective stops:     {len(result.protective_stops)}'
             + (f' ({"; ".join(result.protective_stops)})' if result.protective_stops else ''),
             f'  bag:                  {result.bag or "(not recorded)"}',
             f'  time:                 {result.graph_seconds:.1f} s of session in {result.wall_seconds:.1f} s wall',
             f'  CPU (cores):          {result.cpu_cores.get("total", float("nan")):.2f} for the whole graph']
    if result.died:
        lines.append('  died:                 ' + ', '.join(f'{k} (exit code {v})' for k, v in result.died.items()))
    bad = {k: v for k, v in result.exit_codes.items() if v != 0 and k not in result.died}
    if bad:
        lines.append('  unclean exits:        ' + ', '.join(f'{k} ({v})' for k, v in bad.items()))
    return '\n'.join(lines)


def default_domain_id() -> int:
    """ROS_DOMAIN_ID from the environment, else 0."""
    try:
        return int(os.environ.get('ROS_DOMAIN_ID', '0'))
    except ValueError:
        return 0
