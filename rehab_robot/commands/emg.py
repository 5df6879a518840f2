"""`rehab-robot emg IN.csv --rate HZ`: the EMG pipeline (paper eqs. 21-22) offline on a recording.

IN.csv has a header row: a time column [s] first, then one column per channel [µV]. Thresholds come
from the first ``--rest-seconds`` of the file (the patient relaxed), then the whole recording runs
through the same streaming pipeline as the ``emg_preprocessor`` node. Output columns: ``t``,
``envelope:<channel>`` [µV] per channel, ``trigger:<movement>`` (0/1) per movement — to --out or
stdout. A summary (thresholds, trigger time, electrode faults) goes to stderr.
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

from rehab_robot.core.emg_calibration import CalibrationError
from rehab_robot.core.emg_faults import ChannelFault, FaultConfig
from rehab_robot.core.emg_filter import EmgFilterConfig
from rehab_robot.core.emg_pipeline import EmgPipeline, EmgPipelineConfig
from rehab_robot.core.emg_trigger import EmgMuscleMap, Movement
from rehab_robot.core.errors import RehabRobotError

HELP = 'run the EMG pipeline (band-pass, RMS envelope, rest thresholds, movement triggers) on a CSV recording'
NODE_BLOCK = 0.01  # [s] the node's block: 20 samples at 2 kHz, one output per 100 Hz period


class UsageError(Exception):
    """A problem with the user's input file or options; the message says which."""


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'must be a number, got {text!r}') from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f'must be a finite number > 0, got {text!r}')
    return value


def add_arguments(parser) -> None:
    parser.add_argument('input', metavar='IN.csv', help='recording: header row, time [s] column, then one column per channel [µV]')
    parser.add_argument('--rate', type=_positive_float, required=True, metavar='HZ',
                        help='sampling rate [Hz] (the time column must agree within 5 %%)')
    parser.add_argument('--rest-seconds', type=_positive_float, default=2.0, metavar='S',
                        help='the first S seconds are relaxed muscle: thresholds come from them (default 2)')
    parser.add_argument('--movement', action='append', default=[], metavar='NAME=COL[,COL...]',
                        help='a movement and the channel columns that must all be active (repeatable); '
                             'default: the movements of config/emg_muscles.yaml whose muscles are all columns')
    parser.add_argument('--out', metavar='OUT.csv', help='output file (default: stdout)')
    parser.add_argument('--notch', type=_positive_float, default=None, metavar='HZ',
                        help='mains notch frequency, e.g. 50 or 60 [Hz] (default: no notch)')
    parser.add_argument('--window', type=_positive_float, default=0.1, metavar='S',
                        help='RMS envelope window T of eq. 21 [s] (default 0.1)')
    parser.add_argument('--full-scale', type=_positive_float, default=FaultConfig().full_scale, metavar='UV',
                        help='amplifier input range ± [µV], for rail detection (default 5000)')


def read_recording(path: Path) -> tuple[list[str], np.ndarray, np.ndarray]:
    """(column names, data (n_rows, n_columns), file line number of each row) of a CSV with a header;
    UsageError names any problem. Blank lines are skipped."""
    try:
        with path.open(newline='') as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise UsageError(f'{path}: no such file') from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f'{path}: cannot read: {exc}') from None
    lines = [k + 1 for k, r in enumerate(rows) if any(cell.strip() for cell in r)]
    rows = [rows[k - 1] for k in lines]
    if not rows:
        raise UsageError(f'{path}: the file is empty')
    header = [cell.strip() for cell in rows[0]]
    if all(_is_number(cell) for cell in header):
        raise UsageError(f'{path}: no header row: the first line must name the columns '
                         '(time, then one per channel), found numbers')
    if len(header) < 2:
        raise UsageError(f'{path}: needs a time column and at least one channel column, found {header}')
    if any(not name for name in header) or len(set(header)) != len(header):
        raise UsageError(f'{path}: column names must be non-empty and unique, found {header}')
    data = np.empty((len(rows) - 1, len(header)))
    for i, (line, row) in enumerate(zip(lines[1:], rows[1:])):
        if len(row) != len(header):
            raise UsageError(f'{path}: row {line} has {len(row)} cells, the header has {len(header)}')
        for j, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                raise UsageError(f'{path}: row {line}, column {header[j]!r}: {cell!r} is not a number') from None
            if not math.isfinite(value):
                raise UsageError(f'{path}: row {line}, column {header[j]!r}: {cell!r} is not finite')
            data[i, j] = value
    if data.shape[0] == 0:
        raise UsageError(f'{path}: the header has no data rows under it')
    return header, data, np.array(lines[1:])


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def check_time(path: Path, name: str, t: np.ndarray, lines: np.ndarray, rate: float) -> None:
    """The time column must increase strictly, in steps of 1/rate (within 5 %)."""
    steps = np.diff(t)
    bad = np.flatnonzero(~(steps > 0.0))
    if bad.size:
        k = int(bad[0])
        raise UsageError(f'{path}: time column {name!r} is not increasing at row {lines[k + 1]} '
                         f'({t[k + 1]:g} s after {t[k]:g} s)')
    if steps.size and not abs(np.median(steps) * rate - 1.0) <= 0.05:
        raise UsageError(f'{path}: time column {name!r} steps by {np.median(steps):.6g} s, but --rate {rate:g} Hz '
                         f'means {1.0 / rate:.6g} s (the time column must be in seconds)')


def parse_movements(specs: list[str], channels: list[str]) -> tuple[Movement, ...]:
    """--movement NAME=COL[,COL…] options as Movement records; UsageError for unknown columns."""
    movements = []
    for spec in specs:
        name, sep, cols = spec.partition('=')
        name = name.strip()
        muscles = [c.strip() for c in cols.split(',') if c.strip()]
        if not sep or not name or not muscles:
            raise UsageError(f'--movement {spec!r}: expected NAME=COL[,COL...]')
        unknown = [c for c in muscles if c not in channels]
        if unknown:
            raise UsageError(f'--movement {name}: unknown column {unknown[0]!r} '
                             f'(channel columns: {", ".join(channels)})')
        if any(m.name == name for m in movements):
            raise UsageError(f'--movement {name}: given twice')
        movements.append(Movement(name=name, channels=tuple(muscles)))
    return tuple(movements)


def configured_movements(channels: list[str]) -> tuple[Movement, ...]:
    """The configured movements (config/emg_muscles.yaml) whose muscles are all among the columns."""
    from rehab_robot.config import load_emg_muscles
    return tuple(m for m in load_emg_muscles().movements if all(c in channels for c in m.channels))


def write_output(out, t: np.ndarray, channels, movements, envelope: np.ndarray, trigger: np.ndarray) -> None:
    writer = csv.writer(out, lineterminator='\n')
    writer.writerow(['t'] + [f'envelope:{c}' for c in channels] + [f'trigger:{m}' for m in movements])
    for i in range(t.shape[0]):
        writer.writerow([f'{t[i]:.9g}'] + [f'{v:.6g}' for v in envelope[i]] + [int(v) for v in trigger[i]])


def summarise(pipeline: EmgPipeline, t: np.ndarray, trigger: np.ndarray, fault_log: dict) -> str:
    lines = ['thresholds [µV]: ' + ', '.join(f'{c}={v:.3g}' for c, v in zip(pipeline.channels, pipeline.thresholds))]
    if pipeline.movements:
        dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
        lines.append('triggered [s]: ' + ', '.join(f'{m}={trigger[:, j].sum() * dt:.3g}'
                                                   for j, m in enumerate(pipeline.movements)))
    for channel, (fault, since) in fault_log.items():
        lines.append(f'electrode fault: {channel}: {fault.name.lower()} from t = {since:.3f} s')
    return '\n'.join(lines)


def run(args) -> int:
    try:
        return _run(args)
    except (UsageError, CalibrationError, RehabRobotError) as exc:
        print(f'rehab-robot emg: error: {exc}', file=sys.stderr)
        return 2


def _run(args) -> int:
    path = Path(args.input)
    header, data, lines = read_recording(path)
    t, x = data[:, 0], data[:, 1:]
    channels = header[1:]
    check_time(path, header[0], t, lines, args.rate)
    n_rest = int(round(args.rest_seconds * args.rate))
    if x.shape[0] < n_rest:
        raise UsageError(f'{path}: the recording lasts {x.shape[0] / args.rate:.3g} s, shorter than the '
                         f'rest window --rest-seconds {args.rest_seconds:g} s')
    movements = parse_movements(args.movement, channels) if args.movement else configured_movements(channels)
    if not movements:
        print('rehab-robot emg: note: no movements (give --movement NAME=COL,... or name the columns after '
              'config/emg_muscles.yaml): writing envelopes only', file=sys.stderr)
    notch = args.notch
    config = EmgPipelineConfig(
        muscle_map=EmgMuscleMap(channels=tuple(channels), movements=movements),
        filter=EmgFilterConfig(sample_rate=args.rate, notch_hz=notch),
        envelope_window=args.window,
        faults=FaultConfig(mains_hz=notch if notch is not None else FaultConfig().mains_hz,
                           full_scale=args.full_scale))
    pipeline = EmgPipeline(config)
    pipeline.calibrate(x[:n_rest])
    block = max(1, int(round(NODE_BLOCK * args.rate)))
    envelopes, triggers, fault_log = [], [], {}
    for start in range(0, x.shape[0], block):
        result = pipeline.process(x[start:start + block])
        envelopes.append(result.envelope)
        triggers.append(result.trigger)
        for c, fault in zip(channels, result.faults):
            if fault is not ChannelFault.OK and c not in fault_log:
                fault_log[c] = (fault, float(t[min(start + block, x.shape[0]) - 1]))
    envelope, trigger = np.concatenate(envelopes), np.concatenate(triggers)
    if args.out:
        try:
            with open(args.out, 'w', newline='') as out:
                write_output(out, t, channels, pipeline.movements, envelope, trigger)
        except OSError as exc:
            raise UsageError(f'{args.out}: cannot write: {exc.strerror}') from None
    else:
        write_output(sys.stdout, t, channels, pipeline.movements, envelope, trigger)
    print(summarise(pipeline, t, trigger, fault_log), file=sys.stderr)
    return 0
