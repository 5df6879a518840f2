"""Tests of `rehab-robot circle`, `rehab-robot ik` and `rehab-robot run`, run through cli.main."""
import io
import json
import math

import numpy as np

from rehab_robot import cli
from rehab_robot.core.dh import JOINT_NAMES


def _run(argv, capsys, monkeypatch, stdin=''):
    monkeypatch.setattr('sys.stdin', io.StringIO(stdin))
    code = cli.main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_circle_jsonl_prints_one_pose_per_sample_with_the_arm_lengths(capsys, monkeypatch):
    code, out, _ = _run(['circle', '--jsonl', '--rate', '20', '--laps', '1', '--ramp', '1'], capsys, monkeypatch)
    lines = [json.loads(x) for x in out.splitlines()]
    assert code == 0 and len(lines) == 9 * 20 + 1
    assert lines[0]['t'] == 0.0 and lines[-1]['t'] == 9.0
    for rec in lines:
        S, E, W = (np.array(rec[k]) for k in ('shoulder', 'elbow', 'wrist'))
        assert math.isclose(np.linalg.norm(E - S), 0.30, abs_tol=1e-9)
        assert math.isclose(np.linalg.norm(W - E), 0.26, abs_tol=1e-9)
        assert math.isclose(W[1], S[1] + 0.45, abs_tol=1e-12)


def test_circle_options_change_the_circle(capsys, monkeypatch):
    _, out, _ = _run(['circle', '--jsonl', '--rate', '10', '--diameter', '0.2', '--depth', '0.4'], capsys, monkeypatch)
    W = np.array([json.loads(x)['wrist'] for x in out.splitlines()])
    assert math.isclose(W[:, 2].max() - W[:, 2].min(), 0.2, rel_tol=1e-3)
    assert math.isclose(W[0, 1], 0.3 + 0.4, abs_tol=1e-12)


def test_circle_rejects_an_unreachable_circle_with_a_message(capsys, monkeypatch):
    code, _, err = _run(['circle', '--jsonl', '--depth', '0.9'], capsys, monkeypatch)
    assert code == 2 and 'reach' in err


def test_ik_solves_the_circle_lines_and_keeps_going_after_bad_lines(capsys, monkeypatch):
    _, circle, _ = _run(['circle', '--jsonl', '--rate', '2'], capsys, monkeypatch)
    good = circle.splitlines()
    bad = ['not json', '{"t": 1.0, "shoulder": [0, 0], "elbow": [0, 0, 0], "wrist": [0, 0, 0]}',
           '{"t": 2.0, "shoulder": [NaN, 0.3, 1.1], "elbow": [0, 0.3, 0.8], "wrist": [0, 0.5, 0.8]}',
           '{"t": 3.0, "elbow": [0, 0, 0], "wrist": [0, 0, 0]}', '[1, 2, 3]']
    stdin = '\n'.join(good[:3] + bad + good[3:]) + '\n'
    code, out, _ = _run(['ik'], capsys, monkeypatch, stdin)
    replies = [json.loads(x) for x in out.splitlines()]
    assert code == 0 and len(replies) == len(good) + len(bad)
    errors = replies[3:3 + len(bad)]
    assert all('error' in r and 'joints' not in r for r in errors)
    assert [r['t'] for r in errors] == [None, 1.0, 2.0, 3.0, None]
    assert 'three numbers' in errors[1]['error'] and 'finite' in errors[2]['error'] and 'shoulder' in errors[3]['error']
    solved = replies[:3] + replies[3 + len(bad):]
    assert all(list(r['joints']) == list(JOINT_NAMES) for r in solved)
    q = np.array([[r['joints'][j] for j in JOINT_NAMES] for r in solved])
    assert np.all(np.abs(np.diff(q, axis=0)) < 0.5)       # tracked continuously across the bad lines


def test_ik_reports_an_unreachable_pose_as_an_error_line(capsys, monkeypatch):
    line = json.dumps({'t': 0.5, 'shoulder': [-0.3, 0.3, 1.1], 'elbow': [-0.3, 0.6, 1.1], 'wrist': [-0.3, 0.86, 1.1]})
    _, out, _ = _run(['ik'], capsys, monkeypatch, line + '\n')
    reply = json.loads(out)
    assert reply['t'] == 0.5 and 'elbow axis is undefined' in reply['error']


def test_run_reports_the_circle_solved_and_the_coverage(capsys, monkeypatch):
    code, out, _ = _run(['run'], capsys, monkeypatch)
    assert code == 0
    assert '1001 poses over 10.0 s, 1001 solved' in out
    assert 'human range of motion covered' in out and 'joint9' in out
