"""`rehab-robot report BAG [BAG…]`: what a therapist looks at after a session.

Reads each session bag without a running graph (bag/reader.py; a damaged bag through bag/salvage.py,
as far as it is readable), computes the metrics (reporting/analysis.py) and writes, per session,
``metrics.json`` and the figures (reporting/figures.py); with several bags also a progress table
(``progress.csv``, ``progress.md``), ``progress.png`` and the trajectories side by side
(``trajectories.png``), sessions ordered by start time.

Output: one bag → DIR (default ``<bag>/report``); several → DIR (default ``./report``) with one
sub-directory per session plus the progress files.
"""
from __future__ import annotations

import csv
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from .reporting.analysis import Analysis, ReportOptions, analyse
from .reporting.session_data import ReportInputError, SessionData, load_session

SESSION_FIGURES = ('trajectory', 'arm_angles', 'emg', 'forces', 'trials')
PROGRESS_COLUMNS = ('session', 'started_utc', 'duration_s', 'mode', 'complete', 'wrist_source', 'path_rms_mm',
                    'path_max_mm', 'circularity', 'sparc', 'ldlj', 'rom_plane_deg', 'rom_elevation_deg',
                    'rom_rotation_deg', 'rom_flexion_deg', 'mean_speed_mm_s', 'triggers', 'time_triggered_s',
                    'onset_latency_ms', 'stops', 'trial_error_reduction_percent')


class TextProgress:
    """A one-line progress bar on a text stream (stderr), redrawn at most every ``period`` [s]."""

    def __init__(self, stream=None, *, period: float = 0.2, width: int = 30, enabled: bool = True):
        # sys.stderr looked up now, not at import: it may have been replaced since (tests, wrappers)
        self.stream = stream if stream is not None else sys.stderr
        self.period, self.width, self.enabled = period, width, enabled
        self._last = 0.0
        self._label = ''

    def start(self, label: str) -> None:
        self._label, self._last = label, 0.0

    def __call__(self, fraction: float, text: str) -> None:
        now = time.monotonic()
        if not self.enabled or (fraction < 1.0 and now - self._last < self.period):
            return
        self._last = now
        f = min(max(fraction, 0.0), 1.0)
        bar = '#' * int(round(f * self.width))
        self.stream.write(f'\r[report] {self._label} [{bar:<{self.width}}] {f * 100:5.1f} % {text}   ')
        if fraction >= 1.0:
            self.stream.write('\n')
        self.stream.flush()


@dataclass
class ReportResult:
    """Where the report went: per session its output directory and analysis; the progress files."""
    sessions: list[tuple[Path, Analysis]] = field(default_factory=list)
    progress_files: list[Path] = field(default_factory=list)


def make_report(bags: list[str], out: str | None = None, options: ReportOptions = ReportOptions(), *,
                progress: TextProgress | None = None) -> ReportResult:
    """Read every bag (all first, so a bad one stops the report before anything is written), analyse
    and write the report files. Raises ReportInputError naming the bag and the problem."""
    progress = progress or TextProgress(enabled=False)
    sessions: list[SessionData] = []
    for bag in bags:
        progress.start(Path(bag).name)
        sessions.append(load_session(bag, progress=progress))
    sessions.sort(key=lambda s: s.started_utc)
    analyses = [analyse(s, options) for s in sessions]
    result = ReportResult()
    single = len(analyses) == 1
    root = Path(out) if out else (sessions[0].bag / 'report' if single else Path('report'))
    names = _unique_names([a.data.name for a in analyses])
    for a, name in zip(analyses, names):
        directory = root if single else root / name
        directory.mkdir(parents=True, exist_ok=True)
        _write_session(a, directory)
        result.sessions.append((directory, a))
    if not single:
        result.progress_files = _write_progress(analyses, names, root)
    return result


def _unique_names(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f'{n}_{seen[n]}')
    return out


def _write_session(a: Analysis, directory: Path) -> None:
    from .reporting import figures
    written = {}
    for name in SESSION_FIGURES:
        draw = getattr(figures, name)
        path = directory / f'{name}.png'
        why = draw([a], path) if name == 'trajectory' else draw(a, path)
        written[path.name] = 'written' if why is None else f'skipped: {why}'
    a.metrics['figures'] = written
    (directory / 'metrics.json').write_text(json.dumps(_finite(a.metrics), indent=2, allow_nan=False) + '\n')


def _finite(value):
    """The metrics with every non-finite float as null (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def progress_row(a: Analysis, name: str) -> dict:
    """One session's line of the progress table (None where a metric is missing)."""
    m = a.metrics

    def get(*keys):
        v = m
        for k in keys:
            v = v.get(k) if isinstance(v, dict) else None
        return v
    return {
        'session': name, 'started_utc': a.data.started_utc, 'duration_s': m['duration_s'], 'mode': a.mode,
        'complete': a.data.complete, 'wrist_source': a.arm_source, 'path_rms_mm': get('path_error', 'rms_mm'),
        'path_max_mm': get('path_error', 'max_mm'), 'circularity': get('circularity', 'mean'),
        'sparc': get('smoothness', 'sparc'), 'ldlj': get('smoothness', 'log_dimensionless_jerk'),
        **{f'rom_{n}_deg': get('range_of_motion', n, 'span_deg') for n in ('plane', 'elevation', 'rotation', 'flexion')},
        'mean_speed_mm_s': get('wrist_speed', 'mean_mm_s'), 'triggers': get('emg_triggers', 'any', 'triggers'),
        'time_triggered_s': get('emg_triggers', 'any', 'time_triggered_s'),
        'onset_latency_ms': get('onset_latency', 'median_ms'), 'stops': get('protective_stops', 'count'),
        'trial_error_reduction_percent': get('trials', 'progression', 'reduction_percent'),
    }


def _write_progress(analyses: list[Analysis], names: list[str], root: Path) -> list[Path]:
    from .reporting import figures
    rows = [progress_row(a, n) for a, n in zip(analyses, names)]
    root.mkdir(parents=True, exist_ok=True)
    csv_path, md_path, png_path, traj_path = (root / f for f in ('progress.csv', 'progress.md', 'progress.png',
                                                                 'trajectories.png'))
    with open(csv_path, 'w', newline='', encoding='utf8') as f:
        writer = csv.DictWriter(f, fieldnames=PROGRESS_COLUMNS)
        writer.writeheader()
        writer.writerows({k: '' if v is None else v for k, v in r.items()} for r in rows)
    lines = ['# Progress across sessions', '', 'Sessions ordered by start time; – = not available (see that '
             "session's metrics.json, key `missing`).", '',
             '| ' + ' | '.join(PROGRESS_COLUMNS) + ' |', '|' + '---|' * len(PROGRESS_COLUMNS)]
    lines += ['| ' + ' | '.join('–' if r[c] is None or r[c] == '' else str(r[c]) for c in PROGRESS_COLUMNS) + ' |'
              for r in rows]
    md_path.write_text('\n'.join(lines) + '\n', encoding='utf8')
    figures.progress(rows, png_path)
    written = [csv_path, md_path, png_path]
    if figures.trajectory(analyses, traj_path) is None:
        written.append(traj_path)
    return written


def summary_text(result: ReportResult) -> str:
    """A few lines per session for the terminal."""
    lines = []
    for directory, a in result.sessions:
        m = a.metrics
        pe, sm = m.get('path_error') or {}, m.get('smoothness') or {}
        trig, stops = (m.get('emg_triggers') or {}).get('any') or {}, m.get('protective_stops') or {}
        lines.append(f'{a.data.name}: {m["duration_s"]:.1f} s' + (f', mode {a.mode}' if a.mode else '')
                     + ('' if a.data.complete else '  ** PARTIAL: ' + a.data.read_note))
        lines.append(f'  wrist path error: RMS {pe.get("rms_mm", "–")} mm, max {pe.get("max_mm", "–")} mm; '
                     f'SPARC {sm.get("sparc", "–")}; triggers {trig.get("triggers", "–")}; '
                     f'protective stops {stops.get("count", "–")}')
        if m.get('missing'):
            lines.append(f'  not available: {", ".join(sorted(m["missing"]))} (reasons in metrics.json)')
        lines.append(f'  report: {directory}')
    for p in result.progress_files:
        lines.append(f'progress: {p}')
    return '\n'.join(lines)


__all__ = ['make_report', 'ReportInputError', 'ReportOptions', 'ReportResult', 'TextProgress', 'summary_text']
