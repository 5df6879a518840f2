"""Feedback Error Learning of an inverse-dynamics model (Gomi & Kawato 1993, cited by the FEL paper).

The feed-forward is a model of the arm's inverse dynamics evaluated on the *desired* motion,
τ_ff = Φ(q_d, q̇_d, q̈_d)·w, and the feedback torque is its teaching signal, applied online at every
control step: dw/dt = η Φᵀ FB. Unlike the trial-based FF(t) of :mod:`rehab_robot.core.fel`, which
is a torque profile tied to one reach, w is a model, so it carries over to motions never trained on.

Features: the double compound pendulum's linear-in-parameters regressor (rigid-body dynamics are
linear in the lumped constants a, b, d, g1, g2 of :mod:`rehab_robot.core.arm2_dynamics`), plus one
viscous-friction column per joint. Why not RBF features (the ANN of Gomi & Kawato): RBFs generalise
only near the (q, q̇, q̈) they were trained on and need hundreds of centres over a 6-D input, while the
regressor has 7 weights and is exact everywhere once they are right — what we want for unseen
reaches. What it assumes: the structure (a two-link arm), not the values; w starts at zero.

    Φ = [[q̈1, 2c q̈1 + c q̈2 − s(2q̇1q̇2 + q̇2²), q̈1 + q̈2, sin q1, sin(q1+q2), q̇1, 0 ],
         [0,   c q̈1 + s q̇1²,                  q̈1 + q̈2, 0,      sin(q1+q2), 0,   q̇2]]
    w = (a, b, d, g1, g2, b1, b2),  c = cos q2, s = sin q2
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .arm2_params import Arm2Params
from .arm2_tracking import DesiredMotion, SensorNoise, minimum_jerk_motion, simulate_trial
from .errors import ConfigurationError
from .fel import DEFAULT_GAINS
from .pd_control import PDGains

PARAMETER_NAMES = ('a', 'b', 'd', 'g1', 'g2', 'b1', 'b2')


def regressor(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Φ(q, q̇, q̈) of shape (..., 2, 7) for joint arrays of shape (..., 2) [rad, rad/s, rad/s²];
    inverse dynamics τ = Φ·w [N·m] with w as in the module docstring."""
    q1, q2 = q[..., 0], q[..., 1]
    v1, v2 = qd[..., 0], qd[..., 1]
    a1, a2 = qdd[..., 0], qdd[..., 1]
    c, s = np.cos(q2), np.sin(q2)
    s12 = np.sin(q1 + q2)
    zero = np.zeros_like(q1)
    row1 = (a1, 2 * c * a1 + c * a2 - s * (2 * v1 * v2 + v2 * v2), a1 + a2, np.sin(q1), s12, v1, zero)
    row2 = (zero, c * a1 + s * v1 * v1, a1 + a2, zero, s12, zero, v2)
    return np.stack([np.stack(row1, axis=-1), np.stack(row2, axis=-1)], axis=-2)


@dataclass(frozen=True, kw_only=True)
class Reach:
    """A minimum-jerk reach between joint angles [rad] in ``duration`` [s]."""
    start: tuple[float, float]
    goal: tuple[float, float]
    duration: float

    def motion(self, dt: float) -> DesiredMotion:
        return minimum_jerk_motion(self.start, self.goal, self.duration, dt)


# A session of reaches over the arm's working range, chained (each starts where the last ended).
_POSTURES = ((0.0, 0.0), (0.6, 1.2), (1.2, 0.3), (0.3, 1.8), (0.9, 1.5), (-0.3, 0.6), (0.0, 0.0))
TRAINING_REACHES = tuple(Reach(start=a, goal=b, duration=d)
                         for a, b, d in zip(_POSTURES, _POSTURES[1:], (1.5, 1.0, 1.2, 1.8, 1.0, 1.4)))
UNSEEN_REACH = Reach(start=(0.2, 0.4), goal=(1.0, 1.0), duration=1.3)


@dataclass(frozen=True, kw_only=True)
class ModelFelConfig:
    """Online learning rate η (dw/dt = η Φᵀ FB; w's units per N·m·s), epochs over the training reaches,
    and the simulation settings (as in :class:`rehab_robot.core.fel.FelConfig`).

    η = 0.5 was chosen by sweeping: η ≥ 1 lets the inertia weights (whose columns carry q̈, up to
    ~10 rad/s²) swing wildly and at η = 1.5 the arm diverges; η = 0.3 learns more slowly to the same
    result."""
    eta: float = 0.5
    epochs: int = 8
    dt: float = 1e-3
    gains: PDGains = DEFAULT_GAINS
    noise: SensorNoise = field(default_factory=SensorNoise)
    damping: tuple[float, float] = (0.0, 0.0)
    seed: int = 0

    def __post_init__(self) -> None:
        if not 0 < self.eta < math.inf:
            raise ConfigurationError('eta', self.eta, 'learning rate must be finite and > 0')
        if not (isinstance(self.epochs, int) and self.epochs >= 1):
            raise ConfigurationError('epochs', self.epochs, 'need at least 1 epoch')


def _track(params: Arm2Params, motion: DesiredMotion, config: ModelFelConfig, rng: np.random.Generator,
           w: np.ndarray | None, eta: float) -> np.ndarray:
    """One reach with τ_ff = Φ(desired)·w (w is None: PD alone); learns w in place if eta > 0.
    Returns the per-joint mean absolute error [rad]."""
    if w is None:
        trial = simulate_trial(params, motion, config.gains, noise=config.noise, rng=rng,
                               damping=config.damping)
        return trial.mean_absolute_error()
    phi = regressor(motion.position, motion.velocity, motion.acceleration)
    step = eta * motion.dt

    def feedforward(k: int) -> tuple[float, float]:
        tau = phi[k] @ w
        return (float(tau[0]), float(tau[1]))

    def learn(k: int, fb: tuple[float, float]) -> None:
        w[:] += step * (phi[k, 0] * fb[0] + phi[k, 1] * fb[1])  # η dt Φᵀ FB

    trial = simulate_trial(params, motion, config.gains, noise=config.noise, rng=rng,
                           feedforward=feedforward, on_feedback=learn if eta > 0 else None,
                           damping=config.damping)
    return trial.mean_absolute_error()


def train(params: Arm2Params, config: ModelFelConfig,
          reaches: Sequence[Reach] = TRAINING_REACHES) -> tuple[np.ndarray, np.ndarray]:
    """Learn w online from w = 0 over ``config.epochs`` passes through ``reaches``.
    Returns (w, per-reach mean absolute error [rad] of shape (epochs·len(reaches), 2))."""
    rng = np.random.default_rng(config.seed)
    w = np.zeros(len(PARAMETER_NAMES))
    motions = [r.motion(config.dt) for r in reaches]
    errors = [_track(params, m, config, rng, w, config.eta) for _ in range(config.epochs) for m in motions]
    return w, np.array(errors)


@dataclass(frozen=True, kw_only=True)
class TransferResult:
    """Mean absolute error [rad] per joint on a reach, with PD alone and with the learned model
    (frozen), and the learned weights."""
    pd_error: np.ndarray
    fel_error: np.ndarray
    weights: np.ndarray

    def reduction(self) -> np.ndarray:
        """Per-joint fraction of the PD-alone error the learned feed-forward removes [1]."""
        return 1.0 - self.fel_error / self.pd_error


def evaluate_transfer(params: Arm2Params, config: ModelFelConfig, weights: np.ndarray,
                      reach: Reach = UNSEEN_REACH) -> TransferResult:
    """Run ``reach`` with PD alone and with the frozen learned model (same noise draws)."""
    motion = reach.motion(config.dt)
    pd = _track(params, motion, config, np.random.default_rng(config.seed + 1), None, 0.0)
    fel = _track(params, motion, config, np.random.default_rng(config.seed + 1), weights.copy(), 0.0)
    return TransferResult(pd_error=pd, fel_error=fel, weights=weights.copy())
