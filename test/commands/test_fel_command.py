"""`rehab-robot fel`: valid PNG, parseable JSON with the paper's figures, clear errors on bad arguments."""
from __future__ import annotations

import contextlib
import io
import json

import pytest

from rehab_robot.cli import main

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


@pytest.fixture(scope='module')
def json_run(tmp_path_factory):
    """One full default run (30 trials), shared by the tests that read its output."""
    png = tmp_path_factory.mktemp('fel') / 'error.png'
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(['fel', '--json', '--png', str(png)])
    return rc, json.loads(out.getvalue()), png


def test_json_run_succeeds_and_writes_a_png(json_run):
    rc, _, png = json_run
    assert rc == 0
    data = png.read_bytes()
    assert data.startswith(PNG_SIGNATURE) and len(data) > 10_000


def test_json_reports_per_trial_errors_per_joint_and_a_95_percent_reduction(json_run):
    _, result, _ = json_run
    assert result['trials'] == 30 and result['joints'] == ['shoulder', 'elbow']
    assert len(result['fel_mean_abs_error_rad']) == len(result['pd_mean_abs_error_rad']) == 30
    assert all(len(row) == 2 for row in result['fel_mean_abs_error_rad'])
    assert all(v >= 0.95 for v in result['reduction'].values())


def test_json_reports_model_fel_transfer_and_integrator_drift(json_run):
    _, result, _ = json_run
    assert all(v >= 0.80 for v in result['model_fel']['reduction'].values())
    drift = result['integrator_energy_drift']
    assert drift['rk4'] < 1e-7 < drift['euler']


def test_table_output_names_the_reduction_and_the_plot(tmp_path, capsys):
    png = tmp_path / 'p.png'
    assert main(['fel', '--trials', '2', '--png', str(png)]) == 0
    out = capsys.readouterr().out
    assert 'error reduction after 2 trials' in out and str(png) in out
    assert png.read_bytes().startswith(PNG_SIGNATURE)


@pytest.mark.parametrize('argv, message', [(['--trials', '0'], 'at least 1'), (['--trials', 'x'], 'whole number'),
                                           (['--alpha', 'nan'], 'finite'), (['--fb-cutoff', 'inf'], 'finite')])
def test_bad_arguments_exit_with_a_clear_message(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        main(['fel', *argv])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_out_of_range_learning_gain_is_a_clear_error(tmp_path, capsys):
    assert main(['fel', '--trials', '1', '--alpha', '3', '--png', str(tmp_path / 'p.png')]) == 2
    assert 'alpha' in capsys.readouterr().err


def test_unwritable_plot_path_fails_before_simulating(tmp_path, capsys):
    assert main(['fel', '--png', str(tmp_path / 'missing' / 'p.png')]) == 2
    assert 'cannot write the plot' in capsys.readouterr().err
