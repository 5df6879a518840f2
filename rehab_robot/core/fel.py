"""Trial-based Feedback Error Learning as in the FEL paper (Shahar et al. §2.5, eqs. 3.24-3.27).

The same PCST reach (minimum-jerk, eq. 3.21) is repeated. Trial k applies τ = FF_k(t) + FB_k(t);
between trials the feed-forward learns from the feedback it needed:

    FF_{k+1}(t) = FF_k(t) + α · L[FB_k](t)        (DESIGN.md §5; FF_1 = 0, so trial 1 is PD alone)

on the trial's own time grid. L is an optional zero-phase low-pass (2nd-order Butterworth run
forwards and backwards over the recorded trial — legal because learning happens between trials):
the sensor noise in FB_k is white and would otherwise be written into FF and replayed, while the
torque the reach actually needs lives below a few hertz.

Padding matters: the filter extends the record by even reflection. scipy's default odd extension
pins the filtered end value to the raw end sample; at t = 0 that sample's feed-forward cannot act on
the error within its own step, so FF(0) then grows trial after trial (seen: −27 N·m by trial 30).

Why it converges (linearised, decoupled, per joint J q̈ = τ with PD): e_{k+1} = (1 − α L T) e_k, T
the closed loop (D s + P)/(J s² + D s + P). With L = 1, |1 − α T(jω)| < 1 at every frequency iff
Re(1/T) > α/2, i.e. D² > 2 J P / (2 − α); for α = 1 that is a damping ratio ζ > 1/√2. The default
gains meet it with margin (shoulder J ≤ 0.27 kg·m², elbow J = 0.036 kg·m²), and give a first-trial
(PD-only) error of the paper's order (~0.01-0.02 rad).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.signal import butter, filtfilt

from .arm2_params import Arm2Params
from .arm2_tracking import SensorNoise, TrialRecord, minimum_jerk_motion, simulate_trial
from .errors import ConfigurationError
from .pd_control import PDGains

DEFAULT_GAINS = PDGains(kp=(200.0, 60.0), kd=(15.0, 3.0))


@dataclass(frozen=True, kw_only=True)
class FelConfig:
    """The experiment: reach ``start`` → ``goal`` joint angles [rad] in ``duration`` [s], ``trials``
    times, plant and controller at ``dt`` [s]; learning gain ``alpha`` [1]; low-pass corner of the
    feedback before learning ``fb_cutoff`` [Hz] (None: learn the raw feedback); viscous joint damping of
    the plant [N·m·s/rad]; ``seed`` of the sensor noise."""
    start: tuple[float, float] = (0.0, 0.0)
    goal: tuple[float, float] = (math.pi / 4, math.pi / 2)  # θ1 = 45°, θ2 = 135° (paper Fig. 3.1c)
    duration: float = 2.0
    dt: float = 1e-3
    trials: int = 30
    gains: PDGains = DEFAULT_GAINS
    alpha: float = 1.0
    fb_cutoff: float | None = 5.0
    noise: SensorNoise = field(default_factory=SensorNoise)
    damping: tuple[float, float] = (0.0, 0.0)
    seed: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.trials, int) and self.trials >= 1):
            raise ConfigurationError('trials', self.trials, 'need at least 1 trial')
        if not (0 < self.dt <= self.duration < math.inf):
            raise ConfigurationError('duration', (self.duration, self.dt), 'need finite 0 < dt <= duration [s]')
        if not 0 <= self.alpha <= 2:
            raise ConfigurationError('alpha', self.alpha, 'learning gain must be within [0, 2] (else it diverges)')
        if self.fb_cutoff is not None and not 0 < self.fb_cutoff < 0.5 / self.dt:
            raise ConfigurationError('fb_cutoff', self.fb_cutoff,
                                     f'low-pass corner must be within (0, {0.5 / self.dt}) Hz (Nyquist)')


@dataclass(frozen=True, kw_only=True)
class FelRun:
    """Per-trial mean absolute error [rad] (trials × 2: shoulder, elbow), the last trial, and the
    feed-forward [N·m] learned for the next one."""
    mean_abs_error: np.ndarray
    last_trial: TrialRecord
    feedforward: np.ndarray

    def reduction(self) -> np.ndarray:
        """Per-joint fractional drop of the error from the first trial to the last [1]."""
        return 1.0 - self.mean_abs_error[-1] / self.mean_abs_error[0]


def low_pass(signal: np.ndarray, cutoff: float, dt: float) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass of ``signal`` (N × channels) at ``cutoff`` [Hz],
    edges extended by even reflection (see the module docstring for why not odd)."""
    b, a = butter(2, cutoff, fs=1.0 / dt)
    return filtfilt(b, a, signal, axis=0, padtype='even')


def run_fel(params: Arm2Params, config: FelConfig, *, learn: bool = True) -> FelRun:
    """Repeat the PCST trial ``config.trials`` times; with ``learn=False`` the feed-forward stays zero
    (PD alone, same noise draws) — the paper's Fig. 4.3 baseline."""
    desired = minimum_jerk_motion(config.start, config.goal, config.duration, config.dt)
    rng = np.random.default_rng(config.seed)
    ff = np.zeros((desired.steps, 2))
    errors = []
    for _ in range(config.trials):
        ff_rows = ff.tolist()
        trial = simulate_trial(params, desired, config.gains, noise=config.noise, rng=rng,
                               feedforward=ff_rows.__getitem__, damping=config.damping)
        errors.append(trial.mean_absolute_error())
        if learn:
            fb = trial.feedback if config.fb_cutoff is None else low_pass(trial.feedback, config.fb_cutoff,
                                                                         config.dt)
            ff = ff + config.alpha * fb
    return FelRun(mean_abs_error=np.array(errors), last_trial=trial, feedforward=ff)
