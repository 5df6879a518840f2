"""`rehab-robot session`: a whole rehabilitation session on the node graph, as a launch file would run it.

Starts every node as its own process (rehab_robot.launch.Supervisor) on one ROS domain, waits until the graph
is connected, lets the calibration window pass (EMG rest thresholds, force tare — the nodes do it on the first
``calibration_seconds`` of graph time), runs the task with a progress line, stops everything cleanly (the
recorder last, so the bag holds the end), and summarises: laps, wrist path error against the target circle
(RMS and max, mm), trigger activations, protective stops, the bag path, and any node that died (name, exit code).
"""
from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import convert, graph
from .config import geometry_for_patient, load_patient
from .core.circle_task import CircleTask
from .core.exo_model import ExoModel
from .core.human_points_fk import human_elbow_wrist
from .core.path_metrics import TRACKED_LAP_TOLERANCE, Circle, path_error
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
    fifo: bool = False                  # real time: SCHED_FIFO for the nodes (REALTIME_PRIORITY)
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
        return self.calibration_seconds + 0.5 + self.laps * self.period + 2.0 + SETTLE_SECONDS


@dataclass
class SessionResult:
    """What `rehab-robot session` prints at the end."""
    completed: bool
    laps: int = 0
    laps_target: int = 0
    rms_mm: float = math.nan
    max_mm: float = math.nan
    measured_rms_mm: float = math.nan   # the wrist as the robot measures it (encoders + FK)
    measured_max_mm: float = math.nan
    trigger_activations: int = 0
    protective_stops: list[str] = field(default_factory=list)
    bag: str | None = None
    died: dict[str, int] = field(default_factory=dict)
    exit_codes: dict[str, int] = field(default_factory=dict)
    wall_seconds: float = 0.0
    graph_seconds: float = 0.0
    cpu_cores: dict[str, float] = field(default_factory=dict)
    reason: str = ''
    path_samples: int = 0               # wrist samples in the path window
    published: dict[str, dict[str, int]] = field(default_factory=dict)   # node → topic → messages
    stop_received: list[float] = field(default_factory=list)   # time.monotonic() of each stop's arrival
    stop_seconds: float = 0.0           # [s wall] from the first SIGINT to the last node's exit
    exit_seconds: dict[str, float] = field(default_factory=dict)   # node → [s wall] SIGINT to exit (at most)

    def as_dict(self) -> dict:
        return {
            'completed': self.completed, 'laps': self.laps, 'laps_target': self.laps_target,
            'wrist_path_error_mm': {'rms': _round(self.rms_mm), 'max': _round(self.max_mm)},
            'measured_wrist_path_error_mm': {'rms': _round(self.measured_rms_mm), 'max': _round(self.measured_max_mm)},
            'trigger_activations': self.trigger_activations, 'protective_stops': self.protective_stops,
            'bag': self.bag, 'died': self.died, 'exit_codes': self.exit_codes,
            'wall_seconds': round(self.wall_seconds, 2), 'graph_seconds': round(self.graph_seconds, 3),
            'reason': self.reason, 'cpu_cores': {k: round(v, 3) for k, v in self.cpu_cores.items()},
            'path_samples': self.path_samples, 'stop_seconds': round(self.stop_seconds, 3),
        }


def _round(x: float) -> float | None:
    return None if not math.isfinite(x) else round(x, 3)


#: Queue depth of the session monitor's subscriptions [messages] (10 s of /joint_states).
MONITOR_DEPTH = 5000
#: Graph time the session keeps running after the task is done [s]: the wrist settles on the end of
#: its last lap (it trails the target), and the summary's path window ends here.
SETTLE_SECONDS = 0.5
#: Lockstep: the controller's wall-clock /joint_states watchdog [s]. Sim time stands still while any
#: node is slow (the plant waits for its inputs), so 50 ms of wall without a state is no danger there
#: (lockstep is simulation only); a killed simulator is caught at once by its publisher count, and by
#: this watchdog after this long. 1 s fired on a loaded 2-core machine (a CI run saw a stale stop).
LOCKSTEP_JOINT_STATE_TIMEOUT = 5.0
#: Lockstep: how long the controller waits for the inputs of t, and the simulator for the command
#: answering t [s wall], before going on without them. A timeout that fires makes the run depend
#: on the machine's load (the lead's defaults, 0.25 s and 0.5 s, fire on a loaded 2-core machine),
#: so a session waits long: a slow node slows the session down instead of changing its result.
LOCKSTEP_INPUT_TIMEOUT = 5.0
#: Real time: the control loop's processes (plant, force driver, controller) get this nice value
#: (more CPU than the rest when the machine is busy, as a launch file would give them real-time
#: priority): a starved simulator or controller for > 50 ms is a protective stop, and starting a
#: Python node (imports) or another user's job can starve them that long on 2 cores.
REALTIME_NICE = -10
REALTIME_LOOP = ('sim_hardware', 'force_sensor_driver', 'controller')
#: Real time: SCHED_FIFO at these priorities (nodes/scheduling.py; where the kernel refuses, the nice
#: value above is what is left). The simulator is the hardware: highest; the controller answers its
#: states; the force driver's τ may be one tick old without harm; then the controller's 100 Hz inputs
#: (triggers, targets: with the loop under FIFO, a normal-priority EMG node was starved past the
#: 100 ms trigger timeout). The recorder stays on the normal scheduler: its deep queues absorb delay.
REALTIME_PRIORITY = {'sim_hardware': 80, 'controller': 75, 'force_sensor_driver': 70, 'emg_preprocessor': 65,
                     'human_robot_ik': 60, 'circle_trajectory': 60}
LOCKSTEP_COMMAND_TIMEOUT = 10.0


#: Lockstep: who must be listening to the simulator's streams before the controller starts. Sim time
#: leaves 0 with the controller's first command and every stream is published once per instant, so
#: a processing node that has not matched yet would miss its first blocks for good (the first EMG
#: block's trigger is what the controller waits for at t = 10 ms).
LOCKSTEP_LISTENERS = tuple((spec.name, node) for spec, node in (
    (graph.EMG_RAW, 'emg_preprocessor'), (graph.FORCE_RAW, 'force_sensor_driver'),
    (graph.JOINT_STATES, 'force_sensor_driver'), (graph.CLOCK, 'circle_trajectory'),
    (graph.HUMAN_ARM_POSE, 'sim_hardware'), (graph.HUMAN_ARM_POSE, 'human_robot_ik')))
#: … and, when recording, what the recorder must have matched of the simulator's streams by then.
RECORDER_LISTENS = tuple((spec.name, RECORDER) for spec in (
    graph.JOINT_STATES, graph.FORCE_RAW, graph.EMG_RAW, graph.CLOCK, graph.SIM_HUMAN_POSE))


def start_stages(cfg: SessionConfig) -> tuple[tuple[str, ...], ...]:
    """The order the nodes start in, in stages (each stage waits until the previous one is on the graph).

    What defines the session's time must start last, so that every other node hears it from its
    first message: in real time the simulator's clock starts with its first tick, so it starts after
    every other node is up and listening (circle_trajectory waits for its /robot_description to start
    the task's clock; no node's start-up — seconds of imports on 2 cores — then starves the running
    loop); in lockstep sim time stands at
    0 until the controller's first command, so the controller comes last (by then every node has the
    simulator's first messages and circle_trajectory waits on /clock 0)."""
    rest = ('emg_preprocessor', 'force_sensor_driver', 'human_robot_ik')
    recorder = ((RECORDER,),) if cfg.record_dir is not None else ()
    if cfg.clock == 'lockstep':
        return (*recorder, (*rest, 'circle_trajectory'), ('sim_hardware',), ('controller',))
    return (*recorder, (*rest, 'controller', 'circle_trajectory'), ('sim_hardware',))


def node_specs(cfg: SessionConfig, bag_path: Path | None) -> list[NodeSpec]:
    """The processes of a session and their parameters."""
    sim_time = cfg.clock == 'lockstep'
    common = {'use_sim_time': sim_time}
    patient = {'patient_file': cfg.patient_file} if cfg.patient_file else {}
    calib = {'calibration_seconds': cfg.calibration_seconds}
    controller = {**common, **patient, **calib, 'mode': cfg.mode, 'emg_trigger': cfg.emg_trigger}
    sim = {} if sim_time else {'hold_until_command': True}
    if sim_time:
        controller.update(joint_state_timeout=LOCKSTEP_JOINT_STATE_TIMEOUT, lockstep_timeout=LOCKSTEP_INPUT_TIMEOUT,
                          command_subscribers=1 + (bag_path is not None))
        sim['command_timeout'] = LOCKSTEP_COMMAND_TIMEOUT
    specs = [
        NodeSpec(executable='sim_hardware', params={
            'clock_mode': cfg.clock, 'seed': cfg.seed, 'intent': cfg.intent, 'strength': cfg.strength,
            **patient, **calib, **sim}),
        NodeSpec(executable='emg_preprocessor', params={**common, **patient, **calib}),
        NodeSpec(executable='force_sensor_driver', params={**common, **calib,
                                                           'tare_settle': min(1.0, cfg.calibration_seconds / 2)}),
        NodeSpec(executable='human_robot_ik', params={**common, **patient}),
        NodeSpec(executable='controller', params=controller),
        NodeSpec(executable='circle_trajectory', params={**common, **patient, **calib, 'task': cfg.task,
                                                         'laps': cfg.laps, 'period': cfg.period,
                                                         'wait_for_robot': not sim_time}),
    ]
    if bag_path is not None:
        specs.append(NodeSpec(executable=RECORDER, params={**common, 'bag_path': str(bag_path)}))
    if not sim_time:
        specs = [replace(s, nice=REALTIME_NICE) if s.node_name in REALTIME_LOOP else s for s in specs]
        if cfg.fifo:
            specs = [replace(s, params={**s.params, 'realtime_priority': REALTIME_PRIORITY[s.node_name]})
                     if s.node_name in REALTIME_PRIORITY else s for s in specs]
    return specs


class SessionMonitor:
    """The session's own rclpy node: what it watches to show progress and build the summary.

    Everything the summary counts is kept with its header stamp and selected by stamp, never by
    arrival order, so a lockstep session gives the same summary on every run: the path window runs
    from the first /task/target that moved to the last one that moved, plus SETTLE_SECONDS.
    """

    def __init__(self, cfg: SessionConfig, circle: Circle | None):
        import rclpy
        from rclpy.experimental import EventsExecutor
        self.cfg = cfg
        self.circle = circle
        self.context = rclpy.Context()
        rclpy.init(args=['rehab_session', '--ros-args', '-p', f'use_sim_time:={str(cfg.clock == "lockstep").lower()}'],
                   context=self.context, domain_id=cfg.domain_id)
        self.node = rclpy.create_node('rehab_session', context=self.context)
        # Events, through spin_once (its spin() burns a core here): this process shares the 2 cores with
        # the loop; measured 0.16 of a core on SingleThreadedExecutor for a real-time session.
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.task_status = ''
        self.controller_level = None
        self.stops: list[tuple[int, str]] = []          # (status stamp [ns], reason)
        self.stop_received: list[float] = []            # time.monotonic() each stop arrived [s]
        self.trigger_on: dict[str, bool] = {}
        self.activations: list[int] = []                # stamps [ns] of trigger rising edges
        self.wrist: list[tuple[int, np.ndarray]] = []   # (stamp [ns], true wrist [m])
        self.joints: list[tuple[int, bytes]] = []       # (stamp [ns], serialised message) of every /joint_states
        self._last_target: np.ndarray | None = None
        self.moving: tuple[int, int] | None = None      # first and last stamp [ns] the target moved
        self.done_at: int | None = None                 # newest wrist stamp when 'done' came [ns]
        self.first_graph_ns: int | None = None
        self.last_graph_ns: int | None = None
        self._sub(graph.topic('/controller/status'), self._on_status)
        self._sub(graph.topic('/emg/trigger'), self._on_trigger)
        self._sub(graph.topic('/sim/human_pose'), self._on_pose)
        # Lockstep only (in real time 500 Hz more here costs the loop's cores and delays this process's other
        # callbacks); raw: only the wrist's ticks are deserialised, at the end.
        if cfg.clock == 'lockstep':
            self.node.create_subscription(graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.name,
                                          self._on_joint_states, graph.JOINT_STATES.qos.to_rclpy(depth=MONITOR_DEPTH),
                                          raw=True)
        self._sub(graph.topic('/task/target'), self._on_target)
        self._sub(graph.topic('/task/status'), self._on_task)
        self.recorder: dict[str, tuple[int, int]] | None = None
        self._sub(graph.topic('/recorder/status'), self._on_recorder)

    def _sub(self, spec, callback) -> None:
        # A deep queue, as the recorder has: the summary counts every sample, and this process is not in
        # the lockstep loop (nothing waits for it), so under load it would otherwise lose the oldest.
        self.node.create_subscription(spec.msg_class(), spec.name, callback, spec.qos.to_rclpy(depth=MONITOR_DEPTH))

    @property
    def last_graph_time(self) -> float:
        """Graph time [s] since the first /sim/human_pose."""
        if self.first_graph_ns is None:
            return 0.0
        return (self.last_graph_ns - self.first_graph_ns) / 1e9

    def _on_recorder(self, msg) -> None:
        try:
            self.recorder = convert.recorder_status_from_msg(msg).topics
        except convert.InvalidInput:
            pass

    def _on_task(self, msg) -> None:
        try:
            self.task_status = convert.task_status_from_msg(msg).text()
        except convert.InvalidInput:
            return
        if self.task_status == 'done' and self.done_at is None:
            self.done_at = self.last_graph_ns if self.last_graph_ns is not None else 0

    def _on_status(self, msg) -> None:
        try:
            status = convert.status_from_msg(msg)
        except convert.InvalidInput:
            return
        stopped = status.level >= 2
        if stopped and self.controller_level != 2:
            self.stops.append((convert.stamp_to_ns(msg.header.stamp),
                               status.values.get('stop_reason') or status.message))
            self.stop_received.append(time.monotonic())
        self.controller_level = status.level

    def _on_trigger(self, msg) -> None:
        try:
            state = convert.trigger_from_msg(msg)
        except convert.InvalidInput:
            return
        stamp = convert.stamp_to_ns(msg.header.stamp)
        for name, on in zip(state.movements, state.triggered):
            if on and not self.trigger_on.get(name, False):
                self.activations.append(stamp)
            self.trigger_on[name] = bool(on)

    def _on_target(self, msg) -> None:
        try:
            _, point = convert.point_from_msg(msg)
        except convert.InvalidInput:
            return
        stamp = convert.stamp_to_ns(msg.header.stamp)
        if self._last_target is not None and not np.array_equal(point, self._last_target):
            self.moving = (stamp if self.moving is None else self.moving[0], stamp)
        self._last_target = point

    def _on_pose(self, msg) -> None:
        try:
            pose = convert.arm_pose_from_msg(msg)
        except convert.InvalidInput:
            return
        stamp = convert.stamp_to_ns(msg.header.stamp)
        if self.first_graph_ns is None:
            self.first_graph_ns = stamp
        self.last_graph_ns = stamp
        self.wrist.append((stamp, np.asarray(pose.wrist, dtype=float)))

    def _on_joint_states(self, raw: bytes) -> None:
        self.joints.append((convert.header_stamp_ns(raw), raw))

    def measured_wrist(self, lo: int, hi: int) -> np.ndarray:
        """The human wrist [m] as the robot measures it (core.human_points_fk: W = O7 + l_hr·z6 from the
        FK of the encoders — what a lab without motion capture sees; the straps' give is invisible to
        it), at the /joint_states stamped like a /sim/human_pose (the simulator publishes both on the
        same ticks, every 10 ms) in [lo, hi]."""
        from rclpy.serialization import deserialize_message
        poses, js_type, q = {t for t, _ in self.wrist}, graph.JOINT_STATES.msg_class(), []
        for t, raw in self.joints:
            if lo <= t <= hi and t in poses:
                try:
                    q.append(convert.joint_state_from_msg(deserialize_message(raw, js_type)).position)
                except convert.InvalidInput:
                    continue
        if not q:
            return np.zeros((0, 3))
        geometry = geometry_for_patient(load_patient(self.cfg.patient_file or None))
        return human_elbow_wrist(ExoModel.from_geometry(geometry), np.array(q), geometry.l_hr)[1]

    def window(self) -> tuple[int, int] | None:
        """Stamps [ns] of the path window: the task's motion plus SETTLE_SECONDS (None before it moved)."""
        if self.moving is None:
            return None
        return self.moving[0], self.moving[1] + round(SETTLE_SECONDS * 1e9)

    def settled(self) -> bool:
        """The task is done and the graph has run SETTLE_SECONDS past its last motion."""
        end = self.window()
        return self.task_status == 'done' and end is not None and self.last_graph_ns is not None \
            and self.last_graph_ns >= end[1]

    def connected(self, recording: bool, nodes=(*NODES,)) -> tuple[bool, str]:
        """Every node is on the graph and every stream it needs has a publisher; else what is missing."""
        names = set(self.node.get_node_names())
        missing = [n for n in (*nodes, *((RECORDER,) if recording else ())) if n not in names]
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

    def unheard(self, links) -> list[str]:
        """Which (topic, subscribing node) pairs of ``links`` are not on the graph yet, as 'node ← topic'."""
        return [f'{node} ← {topic}' for topic, node in links
                if not any(info.node_name == node for info in self.node.get_subscriptions_info_by_topic(topic))]

    def present(self, nodes) -> list[str]:
        """Which of ``nodes`` are not on the graph yet."""
        names = set(self.node.get_node_names())
        return [n for n in nodes if n not in names]

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while True:
            self.executor.spin_once(timeout_sec=max(0.0, min(0.05, end - time.monotonic())))
            if time.monotonic() >= end:
                return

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


#: While the task runs, ``during(supervisor, monitor)`` is called every supervision period (tests
#: use it to break the graph on purpose, e.g. SIGKILL a node).
During = Callable[[Supervisor, 'SessionMonitor'], None]


def run_session(cfg: SessionConfig, *, during: During | None = None) -> SessionResult:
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
        result.reason = _start(cfg, sup, monitor, node_specs(cfg, bag_path), result)
        if not result.reason:
            result.reason = _supervise(cfg, sup, monitor, result, during)
    except KeyboardInterrupt:
        result.reason = 'interrupted'
    finally:
        _measure_cpu(sup, result, time.monotonic() - started)
        stop_started = time.monotonic()
        codes = sup.stop_all(order=[*NODES[::-1], RECORDER], last=(RECORDER,))
        result.stop_seconds = time.monotonic() - stop_started
        result.exit_codes = codes
        result.exit_seconds = dict(sup.exit_seconds)
        result.published = _published_counts(sup)
        if monitor is not None:
            _summarise(monitor, result)
            monitor.close()
        result.wall_seconds = time.monotonic() - started
    return result


def _start(cfg: SessionConfig, sup: Supervisor, monitor: SessionMonitor, specs: list[NodeSpec],
           result: SessionResult) -> str:
    """Start the nodes stage by stage (start_stages); '' once all are connected, else why not."""
    by_name = {spec.node_name: spec for spec in specs}
    deadline = time.monotonic() + cfg.connect_timeout
    started: list[str] = []
    for stage in start_stages(cfg):
        for name in stage:
            sup.start(by_name[name])
        started += stage
        links = ()
        if cfg.clock == 'lockstep' and 'sim_hardware' in started:
            links = LOCKSTEP_LISTENERS + (RECORDER_LISTENS if cfg.record_dir is not None else ())
        while (missing := monitor.present(started) + monitor.unheard(links)):
            if (reason := _deaths(sup, result)):
                return reason
            if time.monotonic() > deadline:
                return f'graph did not connect within {cfg.connect_timeout:g} s (waiting for {", ".join(missing)})'
            monitor.spin(0.05)
    while True:
        if (reason := _deaths(sup, result)):
            return reason
        ok, why = monitor.connected(cfg.record_dir is not None)
        if ok:
            return ''
        if time.monotonic() > deadline:
            return f'graph did not connect within {cfg.connect_timeout:g} s ({why})'
        monitor.spin(0.05)


def _supervise(cfg: SessionConfig, sup: Supervisor, monitor: SessionMonitor, result: SessionResult,
               during: During | None) -> str:
    _say(cfg, f'[session] graph connected on ROS_DOMAIN_ID={cfg.domain_id}; calibrating at rest '
              f'({cfg.calibration_seconds:g} s)')
    timeout = cfg.timeout or (cfg.task_seconds * (4.0 if cfg.clock == 'lockstep' else 1.5) + 30.0)
    deadline = time.monotonic() + timeout
    last_print = 0.0
    while True:
        if (reason := _deaths(sup, result)):
            _await_stop(monitor)
            return reason
        if monitor.settled():
            result.completed = True
            return 'task done'
        if time.monotonic() > deadline:
            return f'task did not finish within {timeout:.0f} s wall'
        if during is not None and monitor.task_status.startswith('running'):
            during(sup, monitor)
        now = time.monotonic()
        if now - last_print >= 1.0:
            last_print = now
            _say(cfg, f'[session] t={monitor.last_graph_time:6.1f} s  {monitor.task_status or "starting"}  '
                      f'triggers={len(monitor.activations)}  stops={len(monitor.stops)}')
        monitor.spin(0.05)


def _await_stop(monitor: SessionMonitor, seconds: float = 1.0) -> None:
    """After a node died: give the controller's protective stop time to reach the summary."""
    end = time.monotonic() + seconds
    while monitor.controller_level != 2 and time.monotonic() < end:
        monitor.spin(0.02)


def _measure_cpu(sup: Supervisor, result: SessionResult, wall: float) -> None:
    """Average cores each node used over the session (CPU time / wall time), and the graph's total."""
    if wall <= 0:
        return
    for node in sup.nodes:
        cpu = node.cpu_seconds()
        if cpu is not None:
            result.cpu_cores[node.name] = cpu / wall
    result.cpu_cores['total'] = sum(result.cpu_cores.values())


def _published_counts(sup: Supervisor) -> dict[str, dict[str, int]]:
    """Each node's publish counts, from the line runtime.run_node logs at close (needs log_dir)."""
    from .nodes.runtime import PUBLISHED_PREFIX
    counts = {}
    for node in sup.nodes:
        for line in node.log_tail(20000).splitlines():
            if PUBLISHED_PREFIX in line:
                try:
                    counts[node.name] = json.loads(line.split(PUBLISHED_PREFIX, 1)[1])
                except ValueError:
                    pass
    return counts


def _deaths(sup: Supervisor, result: SessionResult) -> str:
    dead = sup.dead()
    if not dead:
        return ''
    for node in dead:
        result.died[node.name] = node.poll()
    names = ', '.join(f'{n.name} (exit code {n.poll()})' for n in dead)
    return f'node died: {names}; session ended safely'


def _summarise(monitor: SessionMonitor, result: SessionResult) -> None:
    """The summary from what the monitor kept, selected by stamp (the path window, SessionMonitor)."""
    monitor.spin(0.0)
    window = monitor.window()
    last = monitor.last_graph_ns
    if window is not None:
        lo, hi = window
    else:
        lo, hi = (monitor.first_graph_ns or 0), (last or 0)
    if monitor.done_at is None or window is None:   # ended early: count up to where the graph got
        hi = last or hi
    # During the task only: /emg/trigger's first messages (the rest calibration) reach this process or not
    # depending on when its reader matched the EMG node's writer (two lockstep runs of one seed counted 5
    # and 8), and the rest is not what a session's trigger count is about.
    first = lo if window is not None else 0
    result.trigger_activations = sum(1 for t in monitor.activations if first <= t <= hi)
    result.protective_stops = [reason for t, reason in monitor.stops if t <= hi or result.died]
    result.graph_seconds = monitor.last_graph_time
    result.stop_received = list(monitor.stop_received)
    wrist = [w for t, w in monitor.wrist if lo <= t <= hi]
    if monitor.circle is not None and len(wrist) >= 3:
        err = path_error(np.array(wrist), monitor.circle, lap_tolerance=TRACKED_LAP_TOLERANCE)
        result.rms_mm, result.max_mm, result.laps = err.rms * 1e3, err.max * 1e3, err.laps
        result.path_samples = len(wrist)
        measured = monitor.measured_wrist(lo, hi)
        if len(measured) >= 3:
            m = path_error(measured, monitor.circle, lap_tolerance=TRACKED_LAP_TOLERANCE)
            result.measured_rms_mm, result.measured_max_mm = m.rms * 1e3, m.max * 1e3


def format_summary(result: SessionResult) -> str:
    """The human-readable summary block."""
    lines = ['session summary',
             f'  completed:            {"yes" if result.completed else "no"} ({result.reason})',
             f'  laps:                 {result.laps} of {result.laps_target}',
             f'  wrist path error:     RMS {result.rms_mm:.2f} mm, max {result.max_mm:.2f} mm (true wrist, simulation)',
             f'  measured by robot:    RMS {result.measured_rms_mm:.2f} mm, max {result.measured_max_mm:.2f} mm '
             '(encoders + FK; the straps\' give is invisible to it)',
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
