"""From a session's recorded series to the therapist's numbers (metrics.json) and the series the figures draw.

All numerics are core calls (path_metrics, smoothness, arm_rom, step_signal, onset_latency,
tracking_error, human_points_fk); this module only chooses the data, the analysis window and the
units. A metric whose inputs are missing is None, with the reason in ``missing``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import graph
from ..core.arm_rom import ANGLE_NAMES, angle_range, arm_angle_series
from ..core.circle_task import CircleTask
from ..core.errors import InvalidInput, RehabRobotError
from ..core.onset_latency import DEFAULT_MAX_LATENCY, DEFAULT_THRESHOLD, onset_latencies
from ..core.path_metrics import (TRACKED_LAP_TOLERANCE, Circle, circularity, distance_to_circle, lap_index,
                                 path_error)
from ..core.smoothness import log_dimensionless_jerk, sparc, speed_profile
from ..core.step_signal import durations_by_value, entries_into, rising_edges, time_on
from ..core.tracking_error import distance_to_target, per_trial_error, progression
from ..core.uniform_resample import resample_uniform
from .session_data import ArmSeries, SessionData, lap_at, running_window

SCHEMA = 'rehab_robot.report/1'
ERROR_LEVEL = 2   # diagnostic_msgs ERROR = protective stop


@dataclass(frozen=True, kw_only=True)
class ReportOptions:
    """Target circle (diameter, depth in front of the shoulder [m]; CircleTask defaults), onset
    threshold [m/s] and window [s], analysis rate [Hz], and how far /task/target may be from that
    circle [m] before the session is judged not to be the circle task."""
    diameter: float = CircleTask().diameter
    depth: float = CircleTask().depth
    onset_speed: float = DEFAULT_THRESHOLD
    max_latency: float = DEFAULT_MAX_LATENCY
    rate: float = 100.0
    circle_tolerance: float = 0.002

    def __post_init__(self) -> None:
        CircleTask(diameter=self.diameter, depth=self.depth)   # same bounds as the task itself
        for name, lo, hi in (('onset_speed', 1e-4, 1.0), ('max_latency', 0.01, 60.0), ('rate', 10.0, 1000.0),
                             ('circle_tolerance', 1e-4, 0.1)):
            if not lo <= getattr(self, name) <= hi:
                raise ValueError(f'{name} = {getattr(self, name)!r} must be within [{lo}, {hi}]')


@dataclass(kw_only=True)
class Analysis:
    """One session's metrics (JSON-ready) and the derived series the figures use."""
    data: SessionData
    metrics: dict = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)
    arm: ArmSeries | None = None
    arm_source: str = ''
    window: tuple[float, float] | None = None
    circle: Circle | None = None
    angles: dict[str, np.ndarray] | None = None           # [rad] at arm.t
    desired_angles: tuple[np.ndarray, dict] | None = None  # (t, angles [rad]) of /human/arm_pose
    speed: tuple[np.ndarray, np.ndarray] | None = None     # (t [s], wrist speed [m/s]), whole record
    trials: list | None = None                             # core.tracking_error.TrialError per lap

    def null(self, key: str, why: str) -> None:
        self.metrics[key] = None
        self.missing[key] = why

    @property
    def mode(self) -> str:
        """The mode the session spent most time in outside 'hold' ('' if unknown)."""
        modes = {k: v for k, v in (self.metrics.get('modes') or {}).get('seconds', {}).items() if k != 'hold'}
        return max(modes, key=modes.get) if modes else ''


def analyse(data: SessionData, options: ReportOptions = ReportOptions()) -> Analysis:
    """Every metric of the report for one session."""
    a = Analysis(data=data)
    a.metrics.update(_header(data))
    steps = ((_arm, ('wrist_source',)), (_window, ('analysis_window',)), (_circle, ('target_circle',)),
             (_path_error, ('path_error',)), (_circularity, ('circularity',)),
             (_smoothness_and_speed, ('smoothness', 'wrist_speed')), (_rom, ('range_of_motion',)),
             (_triggers, ('emg_triggers', 'onset_latency')), (_modes, ('modes',)), (_stops, ('protective_stops',)),
             (_trials, ('trials',)), (_interaction, ('interaction',)))
    for step, keys in steps:
        try:
            step(a, options)
        except RehabRobotError as exc:   # data that cannot support a metric: say why, keep the others
            for key in keys:
                a.null(key, f'not computable: {exc}')
    a.metrics['missing'] = a.missing
    return a


def _header(data: SessionData) -> dict:
    return {
        'schema': SCHEMA, 'session': data.name, 'bag': str(data.bag), 'started_utc': data.started_utc,
        'duration_s': round(data.duration, 3),
        'read': {'complete': data.complete, 'truncated': not data.complete, 'reader': data.reader,
                 'note': data.read_note, 'messages_used': dict(sorted(data.counts.items())),
                 'skipped': data.skipped,
                 'topics_absent': sorted(t.name for t in graph.TOPICS if t.name not in data.topics_in_bag
                                         and t.name not in ('/clock', '/controller/command'))},
    }


# ------------------------------------------------------------------------------------------ arm

def _arm(a: Analysis, options: ReportOptions) -> None:
    d = a.data
    if d.sim_pose is not None and len(d.sim_pose.t) >= 3:
        arm, source = d.sim_pose, graph.SIM_HUMAN_POSE.name
    elif d.joints is not None and len(d.joints.t) >= 3:
        arm, source = _arm_from_fk(d, options), f'robot FK of {graph.JOINT_STATES.name}'
    else:
        a.null('wrist_source', f'needs {graph.SIM_HUMAN_POSE.name} or {graph.JOINT_STATES.name} (3 samples or more)')
        return
    a.angles = arm_angle_series(arm.shoulder, arm.elbow, arm.wrist)
    a.arm, a.arm_source = arm, source
    a.metrics['wrist_source'] = source
    if d.desired_pose is not None and len(d.desired_pose.t):
        p = d.desired_pose
        a.desired_angles = (p.t, arm_angle_series(p.shoulder, p.elbow, p.wrist))


def _arm_from_fk(d: SessionData, options: ReportOptions) -> ArmSeries:
    """The human elbow and wrist from the robot's joints (core.human_points_fk), at about ``rate``;
    the shoulder from /human/arm_pose, else the default patient profile."""
    from ..config import geometry_for_patient, load_geometry, load_patient
    from ..core.exo9_urdf import exo9_urdf
    from ..core.exo_model import ExoModel
    from ..core.human_points_fk import human_elbow_wrist
    t, q = d.joints.t, d.joints.values
    step = max(1, int(round((1.0 / options.rate) / max(float(np.median(np.diff(t))), 1e-6))))
    t, q = t[::step], q[::step]
    patient = load_patient()
    urdf = d.urdf or exo9_urdf(geometry_for_patient(patient))
    try:
        model = ExoModel(urdf)
    except (ValueError, RuntimeError) as exc:   # Pinocchio's URDF parser: a recorded description it refuses
        raise InvalidInput('/robot_description', urdf[:60], f'Pinocchio cannot build the robot from it: {exc}') from None
    E, W = human_elbow_wrist(model, q, load_geometry().l_hr)
    if d.desired_pose is not None and len(d.desired_pose.t):
        shoulder = np.column_stack([np.interp(t, d.desired_pose.t, d.desired_pose.shoulder[:, k]) for k in range(3)])
    else:
        shoulder = np.broadcast_to(np.asarray(patient.shoulder_position, float), W.shape).copy()
    return ArmSeries(t=t, shoulder=shoulder, elbow=E, wrist=W)


def _window(a: Analysis, options: ReportOptions) -> None:
    """The task's running phase (from /task/status), else the whole arm record."""
    running = running_window(a.data)
    if a.arm is None:
        a.window = running
        source = 'task running phase (/task/status)' if running else 'none'
    elif running is not None:
        a.window, source = running, 'task running phase (/task/status)'
    else:
        a.window, source = (float(a.arm.t[0]), float(a.arm.t[-1])), 'whole recording (no running phase in /task/status)'
    a.metrics['analysis_window'] = None if a.window is None else {
        'start_s': round(a.window[0], 3), 'end_s': round(a.window[1], 3), 'source': source}


def _in_window(a: Analysis, t) -> np.ndarray:
    t = np.asarray(t)
    return (t >= a.window[0]) & (t <= a.window[1])


def _circle(a: Analysis, options: ReportOptions) -> None:
    if a.arm is None:
        a.null('target_circle', 'needs the shoulder position (no arm record)')
        return
    shoulder = np.median(a.arm.shoulder[_in_window(a, a.arm.t)] if np.any(_in_window(a, a.arm.t))
                         else a.arm.shoulder, axis=0)
    task = CircleTask(diameter=options.diameter, depth=options.depth)
    circle = Circle(centre=tuple(float(v) for v in task.centre_for(shoulder)), normal=(0.0, 1.0, 0.0),
                    radius=task.diameter / 2.0)
    info = {'centre_m': [round(v, 5) for v in circle.centre], 'normal': list(circle.normal),
            'radius_m': circle.radius, 'source': f'CircleTask (diameter {task.diameter} m, {task.depth} m in '
                                                  f'front of the recorded shoulder)'}
    target = a.data.target
    if target is not None and np.any(_in_window(a, target.t)):
        off = float(distance_to_circle(target.values[_in_window(a, target.t)], circle).max())
        info['target_max_distance_mm'] = round(off * 1e3, 3)
        if not off <= options.circle_tolerance:
            a.metrics['target_circle'] = info
            a.missing['target_circle'] = (f'/task/target lies up to {off * 1e3:.1f} mm off this circle: the task is not '
                                          'the circle (a reach task?) or has another diameter/depth (--diameter, --depth)')
            return
    a.circle = circle
    a.metrics['target_circle'] = info


# ------------------------------------------------------------------------------------ metrics

def _window_wrist(a: Analysis) -> np.ndarray:
    return a.arm.wrist[_in_window(a, a.arm.t)]


def _needs_circle(a: Analysis, key: str) -> bool:
    if a.arm is None:
        a.null(key, a.missing['wrist_source'])
    elif a.circle is None:
        a.null(key, a.missing.get('target_circle', 'no target circle'))
    elif len(_window_wrist(a)) < 3:
        a.null(key, 'fewer than 3 wrist samples in the analysis window')
    else:
        return True
    return False


def _mm(x: float) -> float:
    return round(float(x) * 1e3, 3)


def _path_error(a: Analysis, options: ReportOptions) -> None:
    if not _needs_circle(a, 'path_error'):
        return
    err = path_error(_window_wrist(a), a.circle, lap_tolerance=TRACKED_LAP_TOLERANCE)
    a.metrics['path_error'] = {'rms_mm': _mm(err.rms), 'max_mm': _mm(err.max), 'laps': err.laps,
                               'per_lap_rms_mm': [_mm(v) for v in err.per_lap_rms]}


def _circularity(a: Analysis, options: ReportOptions) -> None:
    if not _needs_circle(a, 'circularity'):
        return
    w = _window_wrist(a)
    laps = lap_index(w, a.circle, tolerance=TRACKED_LAP_TOLERANCE)
    per_lap = [circularity(w[laps == k], a.circle) for k in range(int(laps[-1])) if np.sum(laps == k) >= 3]
    if not per_lap:
        a.null('circularity', 'needs at least one complete lap in the analysis window')
        return
    a.metrics['circularity'] = {'mean': round(float(np.mean(per_lap)), 5),
                                'per_lap': [round(float(c), 5) for c in per_lap]}


def _smoothness_and_speed(a: Analysis, options: ReportOptions) -> None:
    if a.arm is None:
        for key in ('smoothness', 'wrist_speed'):
            a.null(key, a.missing['wrist_source'])
        return
    t_all, w_all = resample_uniform(a.arm.t, a.arm.wrist, options.rate, max_gap=1.0)
    a.speed = (t_all, speed_profile(w_all, 1.0 / options.rate))
    inside = _in_window(a, a.arm.t)
    if np.sum(inside) < 3:
        for key in ('smoothness', 'wrist_speed'):
            a.null(key, 'fewer than 3 wrist samples in the analysis window')
        return
    t, w = resample_uniform(a.arm.t[inside], a.arm.wrist[inside], options.rate, max_gap=0.25)
    dt = 1.0 / options.rate
    v = speed_profile(w, dt)
    a.metrics['wrist_speed'] = {'mean_mm_s': _mm(v.mean()), 'peak_mm_s': _mm(v.max())}
    a.metrics['smoothness'] = {'sparc': round(sparc(v, options.rate), 4),
                               'log_dimensionless_jerk': round(log_dimensionless_jerk(w, dt), 4),
                               'rate_hz': options.rate}


def _rom(a: Analysis, options: ReportOptions) -> None:
    if a.arm is None:
        a.null('range_of_motion', a.missing['wrist_source'])
        return
    inside = _in_window(a, a.arm.t)
    if not np.any(inside):
        a.null('range_of_motion', 'no arm samples in the analysis window')
        return
    rom = {}
    for name in ANGLE_NAMES:
        r = angle_range(a.angles[name][inside])
        rom[name] = {'min_deg': round(math.degrees(r.min), 2), 'max_deg': round(math.degrees(r.max), 2),
                     'span_deg': round(math.degrees(r.span), 2)}
    rom['source'] = a.arm_source
    a.metrics['range_of_motion'] = rom


def _triggers(a: Analysis, options: ReportOptions) -> None:
    trig = a.data.triggers
    if trig is None or not len(trig.t):
        a.null('emg_triggers', f'needs {graph.EMG_TRIGGER.name}')
        a.null('onset_latency', f'needs {graph.EMG_TRIGGER.name}')
        return
    end = max(a.data.duration, float(trig.t[-1]))
    per = {}
    for k, name in enumerate(trig.names):
        on = trig.values[:, k] > 0.5
        per[name] = {'triggers': int(len(rising_edges(trig.t, on))), 'time_triggered_s': round(time_on(trig.t, on, end), 3)}
    any_on = np.any(trig.values > 0.5, axis=1)
    edges = rising_edges(trig.t, any_on)
    a.metrics['emg_triggers'] = {'per_movement': per, 'any': {
        'triggers': int(len(edges)), 'time_triggered_s': round(time_on(trig.t, any_on, end), 3)}}
    if a.speed is None:
        a.null('onset_latency', a.missing.get('smoothness') or a.missing.get('wrist_source', 'no wrist speed'))
        return
    got = onset_latencies(edges, *a.speed, threshold=options.onset_speed, max_latency=options.max_latency)
    lat = np.asarray(got.latencies)
    a.metrics['onset_latency'] = {
        'definition': (f'trigger rising edge (any movement) → first upward crossing of wrist speed '
                       f'{options.onset_speed * 1e3:g} mm/s within {options.max_latency:g} s; edges with the '
                       'wrist already above it are counted, not timed'),
        'threshold_mm_s': options.onset_speed * 1e3, 'measured': int(len(lat)),
        'already_moving': got.already_moving, 'no_onset': got.no_onset,
        'mean_ms': round(float(lat.mean()) * 1e3, 1) if len(lat) else None,
        'median_ms': round(float(np.median(lat)) * 1e3, 1) if len(lat) else None,
        'latencies_ms': [round(float(x) * 1e3, 1) for x in lat]}


def _modes(a: Analysis, options: ReportOptions) -> None:
    status = a.data.controller
    if not status:
        a.null('modes', f'needs {graph.CONTROLLER_STATUS.name}')
        return
    t = [s.t for s in status]
    end = max(a.data.duration, t[-1])
    seconds = durations_by_value(t, [s.values.get('mode', 'unknown') for s in status], end)
    armed = durations_by_value(t, [s.values.get('armed', '') == 'true' for s in status], end)
    a.metrics['modes'] = {'seconds': {k: round(v, 3) for k, v in sorted(seconds.items())},
                          'armed_s': round(armed.get(True, 0.0), 3), 'from_s': round(t[0], 3), 'to_s': round(end, 3)}


def _stops(a: Analysis, options: ReportOptions) -> None:
    status = a.data.controller
    if not status:
        a.null('protective_stops', f'needs {graph.CONTROLLER_STATUS.name}')
        return
    levels = [s.level for s in status]
    stops = []
    for i in entries_into([s.t for s in status], levels, ERROR_LEVEL):
        s = status[i]
        cleared = next((x.t for x in status[i:] if x.level != ERROR_LEVEL), None)
        stops.append({'t_s': round(s.t, 3), 'reason': s.values.get('stop_reason') or s.message or 'unknown',
                      'mode': s.values.get('mode', ''),
                      'duration_s': None if cleared is None else round(cleared - s.t, 3)})
    a.metrics['protective_stops'] = {'count': len(stops), 'stops': stops}


def _trials(a: Analysis, options: ReportOptions) -> None:
    laps = a.data.running_laps
    if laps < 1:
        a.null('trials', f'needs laps/trials announced on {graph.TASK_STATUS.name}')
        return
    if a.arm is None or a.data.target is None:
        a.null('trials', f'needs the wrist ({a.missing.get("wrist_source", "ok")}) and {graph.TASK_TARGET.name}')
        return
    lap = lap_at(a.data, a.arm.t)
    running = lap > 0
    if np.sum(running) < 1:
        a.null('trials', 'no wrist samples while the task was running')
        return
    inside, d = distance_to_target(a.arm.t[running], a.arm.wrist[running], a.data.target.t, a.data.target.values)
    a.trials = per_trial_error(d, lap[running][inside])
    out = {'trials_announced': laps, 'error': 'wrist distance from /task/target at the same time',
           'per_trial': [{'trial': e.trial, 'rms_mm': _mm(e.rms), 'mean_mm': _mm(e.mean), 'max_mm': _mm(e.max)}
                         for e in a.trials]}
    if len(a.trials) >= 2 and a.trials[0].rms > 0.0:
        p = progression([e.rms for e in a.trials])
        out['progression'] = {'first_rms_mm': _mm(p.first), 'last_rms_mm': _mm(p.last),
                              'reduction_percent': round(p.reduction_percent, 2),
                              'slope_mm_per_trial': _mm(p.slope)}
    else:
        out['progression'] = None
    a.metrics['trials'] = out


def _interaction(a: Analysis, options: ReportOptions) -> None:
    d = a.data
    if not d.forces and d.interaction_torque is None:
        a.null('interaction', f'needs /force/<sensor> or {graph.FORCE_INTERACTION_TORQUE.name}')
        return
    out = {}
    for sensor, s in d.forces.items():
        mag = np.linalg.norm(s.values, axis=1)
        out[sensor] = {'peak_N': round(float(mag.max()), 3), 'rms_N': round(float(np.sqrt(np.mean(mag ** 2))), 3)}
    if d.interaction_torque is not None:
        tau = d.interaction_torque.values
        out['interaction_torque_peak'] = {n: round(float(np.abs(tau[:, k]).max()), 3)
                                          for k, n in enumerate(d.interaction_torque.names)}
    a.metrics['interaction'] = out
