"""The report's figures (PNG, matplotlib Agg): each has a title, labelled axes with units and a legend.

Every function draws one figure file and returns None, or a one-line reason why it could not (data
absent); the caller lists both in metrics.json. Time axes are seconds since the recording began;
protective stops are marked as red vertical lines on every time plot.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import graph  # noqa: E402
from ..core.arm_rom import ANGLE_NAMES  # noqa: E402
from ..core.step_signal import on_intervals  # noqa: E402
from .analysis import Analysis  # noqa: E402

DPI = 110
AXIS_MEANING = {'x': "to the patient's right", 'y': 'forward'}
ANGLE_LABELS = {'plane': 'plane of elevation', 'elevation': 'shoulder elevation',
                'rotation': 'humeral rotation (+ internal)', 'flexion': 'elbow flexion'}


def _save(fig, path: Path) -> None:
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _label(a: Analysis) -> str:
    mode = a.mode
    return f'{a.data.name}' + (f' ({mode})' if mode else '')


def _legend_outside(ax) -> None:
    ax.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)


def _min_span(ax, span: float) -> None:
    """Show at least ``span`` of the y axis, so a steady signal reads as steady, not as noise."""
    lo, hi = ax.get_ylim()
    if hi - lo < span:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - span / 2, mid + span / 2)
    ax.ticklabel_format(axis='y', useOffset=False, style='plain')


def _mark_stops(ax, a: Analysis) -> None:
    stops = (a.metrics.get('protective_stops') or {}).get('stops', [])
    for i, s in enumerate(stops):
        ax.axvline(s['t_s'], color='red', lw=1.2, ls='-', alpha=0.8, label='protective stop' if i == 0 else None)


def trajectory(analyses: list[Analysis], path: Path) -> str | None:
    """Wrist path in the x-z (frontal) and y-z (sagittal) planes against the target circle [mm]
    (the exoskeleton paper's Fig. 9); one column per session."""
    shown = [a for a in analyses if a.arm is not None]
    if not shown:
        return 'no wrist record'
    fig, axes = plt.subplots(2, len(shown), figsize=(4.6 * len(shown), 8.4), squeeze=False)
    for col, a in enumerate(shown):
        inside = np.ones(len(a.arm.t), bool) if a.window is None else \
            (a.arm.t >= a.window[0]) & (a.arm.t <= a.window[1])
        w = a.arm.wrist[inside] * 1e3
        for row, (k, plane) in enumerate(((0, 'x'), (1, 'y'))):
            ax = axes[row, col]
            ax.plot(w[:, k], w[:, 2], color='tab:blue', lw=1.2, label=f'wrist ({a.arm_source})')
            if a.circle is not None:
                c, r = np.asarray(a.circle.centre) * 1e3, a.circle.radius * 1e3
                if plane == 'x':
                    phi = np.linspace(0, 2 * math.pi, 361)
                    ax.plot(c[0] + r * np.sin(phi), c[2] + r * np.cos(phi), 'k--', lw=1.0, label='target circle')
                else:
                    ax.plot([c[1], c[1]], [c[2] - r, c[2] + r], 'k--', lw=1.0, label='target circle (edge on)')
            if len(w):
                ax.plot(w[0, k], w[0, 2], 'go', ms=6, label='start')
            ax.set_aspect('equal', adjustable='datalim')
            ax.set_xlabel(f'{plane} [mm] ({AXIS_MEANING[plane]})')
            ax.set_ylabel('z [mm] (up)')
            ax.set_title(f'{_label(a)}\n' + ('frontal x-z plane' if plane == 'x' else
                                              'sagittal y-z plane (dashed: the circle seen edge-on)'))
            ax.grid(alpha=0.3)
            if plane == 'x':
                ax.legend(loc='center', fontsize=8)
    fig.suptitle('Wrist trajectory against the target circle (world frame)')
    fig.tight_layout()
    _save(fig, path)
    return None


def arm_angles(a: Analysis, path: Path) -> str | None:
    """Human upper-limb angles against time [deg] (Fig. 10), measured and (dashed) desired."""
    if a.angles is None:
        return 'no arm record'
    fig, axes = plt.subplots(len(ANGLE_NAMES), 1, figsize=(11, 9), sharex=True)
    for ax, name in zip(axes, ANGLE_NAMES):
        ax.plot(a.arm.t, np.degrees(a.angles[name]), color='tab:blue', lw=1.2, label=f'measured ({a.arm_source})')
        if a.desired_angles is not None:
            t, ang = a.desired_angles
            ax.plot(t, np.degrees(ang[name]), color='tab:orange', ls='--', lw=1.0,
                    label=f'desired ({graph.HUMAN_ARM_POSE.name})')
        if a.window is not None:
            ax.axvspan(*a.window, color='0.9', zorder=0, label='analysis window')
        _mark_stops(ax, a)
        ax.set_ylabel(f'{ANGLE_LABELS[name]}\n[deg]')
        ax.grid(alpha=0.3)
        _min_span(ax, 10.0)
    _legend_outside(axes[0])
    axes[-1].set_xlabel('time [s]')
    fig.suptitle(f'Upper-limb joint angles — {_label(a)}')
    fig.tight_layout()
    _save(fig, path)
    return None


def emg(a: Analysis, path: Path) -> str | None:
    """EMG envelopes [µV] with their thresholds (dashed), trigger periods shaded; the triggers per movement."""
    env, trig = a.data.envelope, a.data.triggers
    if env is None and trig is None:
        return f'neither {graph.EMG_ENVELOPE.name} nor {graph.EMG_TRIGGER.name} recorded'
    rows = (env is not None) + (trig is not None)
    fig, axes = plt.subplots(rows, 1, figsize=(11, 3.6 * rows + 0.6), sharex=True, squeeze=False)
    axes = axes[:, 0]
    end = a.data.duration
    any_on = [] if trig is None else on_intervals(trig.t, np.any(trig.values > 0.5, axis=1), max(end, trig.t[-1]))
    if env is not None:
        ax = axes[0]
        colours = plt.rcParams['axes.prop_cycle'].by_key()['color']
        for k, ch in enumerate(env.names):
            c = colours[k % len(colours)]
            ax.plot(env.t, env.values[:, k], color=c, lw=1.0, label=ch)
            if ch in a.data.emg_thresholds:
                ax.axhline(a.data.emg_thresholds[ch], color=c, ls='--', lw=0.8)
        for i, (s, e) in enumerate(any_on):
            ax.axvspan(s, e, color='gold', alpha=0.25, zorder=0, label='triggered (any movement)' if i == 0 else None)
        ax.set_ylabel('RMS envelope [µV]')
        ax.set_title('EMG envelopes' + (' (dashed: thresholds from /emg/status)' if a.data.emg_thresholds
                                        else ' (no thresholds recorded)'))
        ax.grid(alpha=0.3)
        _legend_outside(ax)
    if trig is not None:
        ax = axes[-1]
        for k, name in enumerate(trig.names):
            spans = [(s, e - s) for s, e in on_intervals(trig.t, trig.values[:, k] > 0.5, max(end, trig.t[-1]))]
            ax.broken_barh(spans, (k - 0.35, 0.7), color='tab:green', label='triggered' if k == 0 else None)
        ax.set_yticks(range(len(trig.names)), trig.names)
        ax.set_ylim(-0.6, len(trig.names) - 0.4)
        ax.set_ylabel('movement')
        ax.set_title('EMG triggers per movement (eq. 22)')
        _mark_stops(ax, a)
        ax.grid(alpha=0.3, axis='x')
        _legend_outside(ax)
    axes[-1].set_xlabel('time [s]')
    fig.suptitle(f'EMG — {_label(a)}')
    fig.tight_layout()
    _save(fig, path)
    return None


def forces(a: Analysis, path: Path) -> str | None:
    """Cuff interaction forces [N], interaction torques and commanded joint torques [N·m] against time."""
    d = a.data
    panels = []
    if d.forces:
        panels.append('forces')
    for s, what in ((d.interaction_torque, 'interaction torque'), (d.joint_commands, 'commanded joint torque')):
        if s is not None:
            panels.append((s, what))
    if not panels:
        return f'no /force/<sensor>, {graph.FORCE_INTERACTION_TORQUE.name} or {graph.JOINT_COMMANDS.name} recorded'
    fig, axes = plt.subplots(len(panels), 1, figsize=(11, 3.4 * len(panels) + 0.6), sharex=True, squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        if panel == 'forces':
            for sensor, s in d.forces.items():
                ax.plot(s.t, np.linalg.norm(s.values, axis=1), lw=1.0, label=sensor.replace('_', ' '))
            ax.set_ylabel('|F| [N]')
            ax.set_title('Cuff interaction force magnitude per sensor')
        else:
            s, what = panel
            for k, name in enumerate(s.names):
                ax.plot(s.t, s.values[:, k], lw=0.9, label=name + (' [N]' if name == 'joint1' else ''))
            ax.set_ylabel(f'{what}\n[N·m] (joint1: N)')
            ax.set_title(what[0].upper() + what[1:] + ' per joint')
        _mark_stops(ax, a)
        ax.grid(alpha=0.3)
        _min_span(ax, 1.0)
        _legend_outside(ax)
    axes[-1, 0].set_xlabel('time [s]')
    fig.suptitle(f'Interaction forces and joint torques — {_label(a)}')
    fig.tight_layout()
    _save(fig, path)
    return None


def trials(a: Analysis, path: Path) -> str | None:
    """Per-trial (lap) tracking error [mm]: RMS and max of the wrist's distance from the target."""
    if not a.trials:
        return a.missing.get('trials', 'no trials')
    n = [e.trial for e in a.trials]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(n, [e.rms * 1e3 for e in a.trials], 'o-', color='tab:blue', label='RMS tracking error')
    ax.plot(n, [e.max * 1e3 for e in a.trials], 's:', color='tab:red', label='max tracking error')
    per_lap = (a.metrics.get('path_error') or {}).get('per_lap_rms_mm') or []
    if per_lap:
        ax.plot(range(1, len(per_lap) + 1), per_lap, 'd--', color='tab:green', label='RMS path error vs circle')
    ax.set_xticks(n)
    ax.set_xlabel('trial (lap) number')
    ax.set_ylabel('error [mm]')
    ax.set_ylim(bottom=0)
    ax.set_title(f'Error progression over trials — {_label(a)}')
    ax.grid(alpha=0.3)
    ax.legend(loc='best', fontsize=8)
    fig.tight_layout()
    _save(fig, path)
    return None


def progress(rows: list[dict], path: Path) -> None:
    """Across sessions (ordered by start time): path error, smoothness, ROM spans, triggers."""
    x = np.arange(1, len(rows) + 1)
    labels = [f'{i}: {r["session"]}' for i, r in zip(x, rows)]

    def col(key):
        return np.array([np.nan if r.get(key) is None else float(r[key]) for r in rows])

    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    ax = axes[0, 0]
    ax.plot(x, col('path_rms_mm'), 'o-', label='RMS')
    ax.plot(x, col('path_max_mm'), 's--', label='max')
    ax.set_ylabel('wrist path error [mm]')
    ax.set_title('Path error against the target circle')
    ax = axes[0, 1]
    ax.plot(x, col('sparc'), 'o-', color='tab:blue', label='SPARC (left axis)')
    ax.set_ylabel('SPARC [1] (closer to 0 = smoother)')
    ax.set_title('Smoothness of the wrist movement')
    jerk = ax.twinx()
    jerk.plot(x, col('ldlj'), 's--', color='tab:orange', label='log dimensionless jerk (right axis)')
    jerk.set_ylabel('log dimensionless jerk [1]')
    jerk.legend(loc='lower right', fontsize=8)
    ax = axes[1, 0]
    for name in ANGLE_NAMES:
        ax.plot(x, col(f'rom_{name}_deg'), 'o-', label=ANGLE_LABELS[name])
    ax.set_ylabel('range of motion (span) [deg]')
    ax.set_title('Range of motion')
    ax = axes[1, 1]
    ax.bar(x, np.nan_to_num(col('triggers')), color='tab:green', label='EMG triggers')
    ax.plot(x, col('stops'), 'rx', ms=9, label='protective stops')
    ax.set_ylabel('count')
    ax.set_title('EMG triggers and protective stops')
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
        ax.legend(loc='best', fontsize=8)
    for ax in axes[1]:
        ax.set_xticks(x, labels, rotation=20, ha='right', fontsize=8)
        ax.set_xlabel('session (by start time)')
    fig.suptitle('Progress across sessions')
    fig.tight_layout()
    _save(fig, path)
