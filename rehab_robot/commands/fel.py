"""`rehab-robot fel`: the FEL paper's experiment (Shahar et al.) with sensor noise on.

Repeats the PCST reach with PD alone and with trial-based FEL, prints the per-trial mean absolute
error per joint and its reduction (the paper: 25.5 % upper arm, 74.4 % forearm), plots the error
progression (the paper's Fig. 4.3) to a PNG, runs the learned-model FEL (Gomi & Kawato) on a reach it
was not trained on, and reports the integrator's energy drift against explicit Euler.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict
from pathlib import Path

from rehab_robot.core.arm2_dynamics import coefficients
from rehab_robot.core.arm2_params import Arm2Params
from rehab_robot.core.errors import RehabRobotError
from rehab_robot.core.fel import FelConfig, FelRun, run_fel
from rehab_robot.core.fel_model import (PARAMETER_NAMES, UNSEEN_REACH, ModelFelConfig, TransferResult,
                                        evaluate_transfer, train)
from rehab_robot.core.integrator_drift import relative_energy_drift
from rehab_robot.core.integrators import euler_step, rk4_step

HELP = "reproduce the FEL paper's 2-DOF arm experiment (PD vs. feedback error learning, noisy sensors)"
JOINTS = ('shoulder', 'elbow')
PAPER_REDUCTION = {'shoulder': 0.2553, 'elbow': 0.7442}  # Shahar et al. §3, after 30 trials
DRIFT_DURATION, DRIFT_DT = 10.0, 1e-3  # [s]


def _trial_count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'must be a whole number of trials, got {text!r}') from None
    if value < 1:
        raise argparse.ArgumentTypeError(f'must be at least 1, got {value}')
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'must be a number, got {text!r}') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'must be finite, got {text!r}')
    return value


def add_arguments(parser) -> None:
    parser.add_argument('--trials', type=_trial_count, default=30, help='number of PCST trials (default 30)')
    parser.add_argument('--seed', type=int, default=0, help='seed of the sensor noise (default 0)')
    parser.add_argument('--alpha', type=_finite_float, default=FelConfig().alpha,
                        help='FEL learning gain α in FF_{k+1} = FF_k + α·FB_k, within [0, 2] (default 1)')
    parser.add_argument('--fb-cutoff', type=_finite_float, default=FelConfig().fb_cutoff,
                        help='low-pass corner [Hz] applied to the feedback before learning; 0 learns the '
                             'raw feedback (default 5)')
    parser.add_argument('--json', action='store_true', help='print the results as JSON')
    parser.add_argument('--png', type=Path, default=Path('fel_error.png'),
                        help='where to write the error-progression plot (default ./fel_error.png)')


def _per_joint(values) -> dict[str, float]:
    return {j: float(v) for j, v in zip(JOINTS, values)}


def _plot(path: Path, fel: FelRun, pd: FelRun, config: FelConfig) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    trials = range(1, len(fel.mean_abs_error) + 1)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for i, (ax, name) in enumerate(zip(axes, ('Upper arm (shoulder)', 'Forearm (elbow)'))):
        ax.semilogy(trials, pd.mean_abs_error[:, i], 'o-', ms=3, label='PD feedback only')
        ax.semilogy(trials, fel.mean_abs_error[:, i], 's-', ms=3, label='PD + FEL feed-forward')
        ax.set_title(f'{name}: {100 * fel.reduction()[i]:.1f} % lower after {len(trials)} trials')
        ax.set_xlabel('trial')
        ax.grid(True, which='both', alpha=0.3)
        ax.legend()
    axes[0].set_ylabel('mean absolute joint error [rad]')
    fig.suptitle(f'FEL error progression (cf. paper Fig. 4.3); sensor noise {1e3 * config.noise.angle_std:g} mrad, '
                 f'{1e3 * config.noise.velocity_std:g} mrad/s, α = {config.alpha:g}')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _experiment(args) -> dict:
    t0 = time.perf_counter()
    params = Arm2Params()
    config = FelConfig(trials=args.trials, seed=args.seed, alpha=args.alpha,
                       fb_cutoff=None if args.fb_cutoff == 0 else args.fb_cutoff)
    fel = run_fel(params, config)
    pd = run_fel(params, config, learn=False)
    model_config = ModelFelConfig(seed=args.seed)
    weights, _ = train(params, model_config)
    transfer = evaluate_transfer(params, model_config, weights)
    drift = {s.__name__.removesuffix('_step'): relative_energy_drift(s, params=params, duration=DRIFT_DURATION,
                                                                     dt=DRIFT_DT)
             for s in (rk4_step, euler_step)}
    _plot(args.png, fel, pd, config)
    return {
        'trials': config.trials, 'seed': config.seed, 'joints': list(JOINTS),
        'plant': {**asdict(params), 'integrator': 'RK4', 'dt_s': config.dt, 'damping': list(config.damping)},
        'task': {'start_rad': list(config.start), 'goal_rad': list(config.goal), 'duration_s': config.duration,
                 'trajectory': 'minimum jerk (eq. 3.21)'},
        'controller': {'kp': list(config.gains.kp), 'kd': list(config.gains.kd), 'alpha': config.alpha,
                       'fb_cutoff_hz': config.fb_cutoff},
        'sensor_noise': {'angle_std_rad': config.noise.angle_std,
                         'velocity_std_rad_s': config.noise.velocity_std},
        'fel_mean_abs_error_rad': fel.mean_abs_error.tolist(),
        'pd_mean_abs_error_rad': pd.mean_abs_error.tolist(),
        'reduction': _per_joint(fel.reduction()),
        'paper_reduction': PAPER_REDUCTION,
        'model_fel': _transfer_json(transfer, model_config, params),
        'integrator_energy_drift': {**drift, 'duration_s': DRIFT_DURATION, 'dt_s': DRIFT_DT},
        'png': str(args.png),
        'runtime_s': round(time.perf_counter() - t0, 2),
    }


def _transfer_json(result: TransferResult, config: ModelFelConfig, params: Arm2Params) -> dict:
    true = list(coefficients(params).as_vector()) + [0.0, 0.0]
    return {
        'features': 'linear-in-parameters regressor of the double compound pendulum',
        'eta': config.eta, 'epochs': config.epochs,
        'unseen_reach': {'start_rad': list(UNSEEN_REACH.start), 'goal_rad': list(UNSEEN_REACH.goal),
                         'duration_s': UNSEEN_REACH.duration},
        'pd_error_rad': _per_joint(result.pd_error),
        'fel_error_rad': _per_joint(result.fel_error),
        'reduction': _per_joint(result.reduction()),
        'weights': {n: float(w) for n, w in zip(PARAMETER_NAMES, result.weights)},
        'true_weights': {n: float(w) for n, w in zip(PARAMETER_NAMES, true)},
    }


def _print_table(r: dict) -> None:
    print(f"FEL, 2-DOF arm: {r['trials']} trials of a {r['task']['duration_s']} s minimum-jerk reach "
          f"{r['task']['start_rad']} -> {[round(g, 4) for g in r['task']['goal_rad']]} rad, "
          f"sensor noise {r['sensor_noise']['angle_std_rad']} rad / {r['sensor_noise']['velocity_std_rad_s']} rad/s")
    print(f"{'trial':>5}  {'PD shoulder':>12} {'PD elbow':>12}  {'FEL shoulder':>12} {'FEL elbow':>12}   [rad]")
    for k, (pd, fel) in enumerate(zip(r['pd_mean_abs_error_rad'], r['fel_mean_abs_error_rad']), start=1):
        print(f'{k:>5}  {pd[0]:>12.3e} {pd[1]:>12.3e}  {fel[0]:>12.3e} {fel[1]:>12.3e}')
    red, paper = r['reduction'], r['paper_reduction']
    print(f"error reduction after {r['trials']} trials: shoulder {100 * red['shoulder']:.2f} %, "
          f"elbow {100 * red['elbow']:.2f} %  (paper: {100 * paper['shoulder']:.1f} %, {100 * paper['elbow']:.1f} %)")
    m = r['model_fel']
    print(f"model FEL on an unseen reach {m['unseen_reach']['start_rad']} -> {m['unseen_reach']['goal_rad']} rad "
          f"in {m['unseen_reach']['duration_s']} s: error PD {m['pd_error_rad']['shoulder']:.3e} / "
          f"{m['pd_error_rad']['elbow']:.3e} rad, learned FF {m['fel_error_rad']['shoulder']:.3e} / "
          f"{m['fel_error_rad']['elbow']:.3e} rad, cut {100 * m['reduction']['shoulder']:.1f} % / "
          f"{100 * m['reduction']['elbow']:.1f} %")
    d = r['integrator_energy_drift']
    print(f"energy drift of the free arm over {d['duration_s']} s at {1 / d['dt_s']:g} Hz: "
          f"RK4 {d['rk4']:.2e}, explicit Euler {d['euler']:.2e} (relative)")
    print(f"plot: {r['png']}   ({r['runtime_s']} s)")


def run(args) -> int:
    if not args.png.parent.is_dir():  # fail before the 4 s of simulation, not after
        print(f'rehab-robot fel: cannot write the plot to {args.png}: no directory {args.png.parent}',
              file=sys.stderr)
        return 2
    try:
        result = _experiment(args)
    except RehabRobotError as exc:
        print(f'rehab-robot fel: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:
        print(f'rehab-robot fel: cannot write the plot to {args.png}: {exc.strerror or exc}', file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        _print_table(result)
    return 0
