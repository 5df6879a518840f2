"""`rehab-robot emg`: the EMG pipeline offline on a CSV recording, through the CLI entry point."""
import csv

import numpy as np
import pytest

from rehab_robot.cli import main
from rehab_robot.core.emg_synth import EmgSynthesizer

FS = 2000.0
MUSCLES = ['deltoid_anterior', 'biceps', 'brachioradialis', 'triceps']


def write_csv(path, columns, seconds=4.0, bursts=(), seed=0, flat=(), time_name='time'):
    """Rest EMG (5 µV) with bursts [(column, t0, t1)] at 30 µV; ``flat`` columns are disconnected."""
    n = int(seconds * FS)
    profile = np.full((n, len(columns)), 5.0)
    for col, t0, t1 in bursts:
        profile[int(t0 * FS):int(t1 * FS), columns.index(col)] = 30.0
    x = EmgSynthesizer(n_channels=len(columns), seed=seed, dc_offset=80.0).generate(profile)
    for col in flat:
        x[:, columns.index(col)] = 0.0
    with open(path, 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow([time_name] + columns)
        for i in range(n):
            w.writerow([f'{i / FS:.4f}'] + [f'{v:.4f}' for v in x[i]])
    return path


def read_output(path):
    with open(path, newline='') as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def column(header, data, name):
    return data[:, header.index(name)]


def test_configured_muscle_names_give_their_movements(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', MUSCLES, bursts=[('biceps', 2.5, 3.0), ('brachioradialis', 2.5, 3.0)])
    out = tmp_path / 'out.csv'
    assert main(['emg', str(src), '--rate', '2000', '--out', str(out)]) == 0
    header, data = read_output(out)
    assert header == (['t'] + [f'envelope:{m}' for m in MUSCLES]
                      + ['trigger:shoulder_flexion', 'trigger:elbow_flexion', 'trigger:elbow_extension'])
    assert data.shape[0] == 8000
    assert np.allclose(data[:, 0], np.arange(8000) / FS)
    t = data[:, 0]
    elbow = column(header, data, 'trigger:elbow_flexion')
    assert elbow[(t > 2.55) & (t < 3.0)].all() and not elbow[t < 2.5].any() and not elbow[t > 3.3].any()
    assert not column(header, data, 'trigger:shoulder_flexion').any()
    biceps = column(header, data, 'envelope:biceps')
    assert 4.0 < np.median(biceps[(t > 0.5) & (t < 2.4)]) < 6.0          # µV, the rest level
    assert 25.0 < np.median(biceps[(t > 2.65) & (t < 3.0)]) < 35.0
    assert 'thresholds' in capsys.readouterr().err


def test_movement_option_and_stdout(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1', 'ch2'], bursts=[('ch1', 2.5, 3.0), ('ch2', 2.7, 3.5)])
    assert main(['emg', str(src), '--rate', '2000', '--movement', 'both=ch1,ch2', '--movement', 'one=ch2']) == 0
    lines = capsys.readouterr().out.splitlines()
    header = lines[0].split(',')
    assert header == ['t', 'envelope:ch1', 'envelope:ch2', 'trigger:both', 'trigger:one']
    data = np.array([line.split(',') for line in lines[1:]], dtype=float)
    t, both, one = data[:, 0], data[:, 3], data[:, 4]
    assert both[(t > 2.75) & (t < 3.0)].all() and not both[(t > 2.3) & (t < 2.69)].any()
    assert one[(t > 3.0) & (t < 3.5)].all()


def test_flat_channel_is_reported_and_blocks_its_movement(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1', 'ch2'], bursts=[('ch1', 2.5, 3.0)])
    data = np.loadtxt(src, delimiter=',', skiprows=1)
    data[int(2.2 * FS):, 2] = 0.0                      # ch2 (column 2 after time) disconnected after calibration
    np.savetxt(src, data, delimiter=',', header='time,ch1,ch2', comments='', fmt='%.4f')
    out = tmp_path / 'out.csv'
    assert main(['emg', str(src), '--rate', '2000', '--movement', 'a=ch1', '--movement', 'b=ch1,ch2',
                 '--out', str(out)]) == 0
    header, result = read_output(out)
    assert column(header, result, 'trigger:a').any() and not column(header, result, 'trigger:b').any()
    assert 'ch2: flat' in capsys.readouterr().err


def expect_error(capsys, argv, *fragments):
    assert main(argv) == 2
    err = capsys.readouterr().err
    for fragment in fragments:
        assert fragment in err
    return err


def test_missing_file_is_a_clear_error(tmp_path, capsys):
    expect_error(capsys, ['emg', str(tmp_path / 'nope.csv'), '--rate', '2000'], 'nope.csv', 'no such file')


def test_file_without_header_is_a_clear_error(tmp_path, capsys):
    src = tmp_path / 'in.csv'
    src.write_text('0.0,1.0,2.0\n0.0005,1.5,2.5\n')
    expect_error(capsys, ['emg', str(src), '--rate', '2000'], 'no header')


def test_non_numeric_cell_names_row_and_column(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1', 'ch2'], seconds=0.1)
    lines = src.read_text().splitlines()
    cells = lines[5].split(',')
    cells[2] = 'oops'
    lines[5] = ','.join(cells)
    src.write_text('\n'.join(lines) + '\n')
    expect_error(capsys, ['emg', str(src), '--rate', '2000'], 'row 6', "'ch2'", "'oops'")


def test_unknown_column_in_movement_is_a_clear_error(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1', 'ch2'], seconds=3.0)
    expect_error(capsys, ['emg', str(src), '--rate', '2000', '--movement', 'grip=ch1,ch9'],
                 'grip', "'ch9'", 'ch1, ch2')


def test_recording_shorter_than_the_rest_window_is_a_clear_error(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1'], seconds=1.5)
    expect_error(capsys, ['emg', str(src), '--rate', '2000', '--rest-seconds', '2'], 'shorter than the rest window')


def test_rest_window_too_short_to_calibrate_is_a_clear_error(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1'], seconds=2.0)
    expect_error(capsys, ['emg', str(src), '--rate', '2000', '--rest-seconds', '0.5'], 'rest calibration', 'too short')


def test_non_monotonic_time_names_the_row(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1'], seconds=0.1)
    lines = src.read_text().splitlines()
    lines[10], lines[11] = lines[11], lines[10]
    src.write_text('\n'.join(lines) + '\n')
    expect_error(capsys, ['emg', str(src), '--rate', '2000'], 'not increasing', 'row 12')


def test_time_column_disagreeing_with_rate_is_a_clear_error(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1'], seconds=3.0)
    expect_error(capsys, ['emg', str(src), '--rate', '1000'], '--rate 1000', 'seconds')


def test_contraction_during_rest_is_a_clear_error(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1', 'ch2'], bursts=[('ch2', 1.5, 2.0)])
    expect_error(capsys, ['emg', str(src), '--rate', '2000'], 'ch2', 'not at rest')


def test_bad_rate_is_refused_by_the_parser(tmp_path, capsys):
    src = write_csv(tmp_path / 'in.csv', ['ch1'], seconds=0.1)
    with pytest.raises(SystemExit) as exc:
        main(['emg', str(src), '--rate', 'fast'])
    assert exc.value.code == 2
    assert '--rate' in capsys.readouterr().err
