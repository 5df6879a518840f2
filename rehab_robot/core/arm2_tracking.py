"""One closed-loop trial of the 2-DOF arm: PD feedback plus a feed-forward torque, noisy sensors.

The controller runs at the plant's step dt (1 kHz by default): at sample k it reads the angles and
velocities with additive Gaussian sensor noise, computes FB_k = P·e + D·ė (eq. 3.24) on the
*measured* state, adds the feed-forward FF_k and holds the sum over [t_k, t_k+1) while RK4 integrates
the true plant (eqs. 3.25-3.26, corrected). Errors are judged on the *true* angles, never the measured
ones.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .arm2_dynamics import state_derivative_fn
from .arm2_params import Arm2Params
from .errors import ConfigurationError, InvalidInput, RehabRobotError
from .integrators import rk4_step
from .minimum_jerk import minimum_jerk
from .pd_control import PDGains, pd_torque

Feedforward = Callable[[int], tuple[float, float]]
FeedbackObserver = Callable[[int, tuple[float, float]], None]


@dataclass(frozen=True, kw_only=True)
class SensorNoise:
    """Standard deviations of the white Gaussian noise on each measured joint angle [rad] and joint
    velocity [rad/s], drawn independently at every control sample. Defaults: 0.5 mrad (about a 12-bit
    encoder's quantisation noise, 1.53 mrad step / √12 = 0.44 mrad) and 5 mrad/s (a filtered
    differentiator of that encoder)."""
    angle_std: float = 5e-4
    velocity_std: float = 5e-3

    def __post_init__(self) -> None:
        for name in ('angle_std', 'velocity_std'):
            v = getattr(self, name)
            if not 0 <= v < math.inf:
                raise ConfigurationError(name, v, 'noise standard deviation must be finite and ≥ 0')


@dataclass(frozen=True, kw_only=True)
class DesiredMotion:
    """Desired joint angles [rad], velocities [rad/s] and accelerations [rad/s²] on a uniform grid
    t_k = k·dt, k = 0..N (arrays of shape (N + 1, 2))."""
    dt: float
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    @property
    def steps(self) -> int:
        return len(self.position) - 1


@dataclass(frozen=True, kw_only=True)
class TrialRecord:
    """What one trial did: true angles q [rad] at t_0..t_N (N + 1, 2); feedback and feed-forward
    torques [N·m] held over each step (N, 2)."""
    desired: DesiredMotion
    position: np.ndarray
    feedback: np.ndarray
    feedforward: np.ndarray

    def mean_absolute_error(self) -> np.ndarray:
        """Per-joint mean |q_d − q| [rad] over the trial, on the true angles."""
        return np.mean(np.abs(self.desired.position - self.position), axis=0)


class TrackingDiverged(RehabRobotError):
    """The simulated arm left any sensible state (gains or learning rate unstable)."""

    def __init__(self, step: int, state: tuple[float, ...]):
        self.step = step
        self.state = state
        super().__init__(f'the simulated arm diverged at step {step} (state {state}): '
                         'lower the learning rate or change the gains')


DIVERGENCE_SPEED = 1e3  # [rad/s] no arm moves this fast; past it the simulation is meaningless


def zero_feedforward(_k: int) -> tuple[float, float]:
    return (0.0, 0.0)


def simulate_trial(params: Arm2Params, desired: DesiredMotion, gains: PDGains, *,
                   noise: SensorNoise, rng: np.random.Generator,
                   feedforward: Feedforward = zero_feedforward,
                   on_feedback: FeedbackObserver | None = None,
                   damping: tuple[float, float] = (0.0, 0.0)) -> TrialRecord:
    """Run one trial from rest at the desired start. ``feedforward(k)`` gives FF_k [N·m];
    ``on_feedback(k, FB_k)`` (optional) sees each feedback torque as it is applied (online learning).

    Raises TrackingDiverged if a joint speed exceeds DIVERGENCE_SPEED or the state is not finite."""
    n = desired.steps
    if n < 1:
        raise InvalidInput('desired', n, 'a trial needs at least one step')
    f = state_derivative_fn(params, damping)
    dt = desired.dt
    q_des = desired.position.tolist()
    v_des = desired.velocity.tolist()
    nq = (rng.standard_normal((n, 2)) * noise.angle_std).tolist()
    nv = (rng.standard_normal((n, 2)) * noise.velocity_std).tolist()
    x = (q_des[0][0], q_des[0][1], v_des[0][0], v_des[0][1])
    position = [x[:2]]
    fb_log, ff_log = [], []
    for k in range(n):
        qd, vd, eq, ev = q_des[k], v_des[k], nq[k], nv[k]
        fb = pd_torque(gains, (qd[0] - x[0] - eq[0], qd[1] - x[1] - eq[1]),
                       (vd[0] - x[2] - ev[0], vd[1] - x[3] - ev[1]))
        ff = feedforward(k)
        tau = (fb[0] + ff[0], fb[1] + ff[1])
        if on_feedback is not None:
            on_feedback(k, fb)
        x = rk4_step(lambda _t, s: f(s, tau), k * dt, x, dt)
        if not (abs(x[2]) < DIVERGENCE_SPEED and abs(x[3]) < DIVERGENCE_SPEED):
            raise TrackingDiverged(k, x)
        position.append(x[:2])
        fb_log.append(fb)
        ff_log.append(ff)
    return TrialRecord(desired=desired, position=np.array(position), feedback=np.array(fb_log),
                       feedforward=np.array(ff_log))


def minimum_jerk_motion(start: tuple[float, float], goal: tuple[float, float], duration: float,
                        dt: float) -> DesiredMotion:
    """The PCST trial: a minimum-jerk reach (eq. 3.21, corrected) from ``start`` to ``goal`` joint
    angles [rad] in ``duration`` [s], sampled every ``dt`` [s] (duration must be a whole number of
    steps)."""
    if not (0 < dt < math.inf and dt <= duration < math.inf):
        raise InvalidInput('duration, dt', (duration, dt), 'need finite 0 < dt <= duration [s]')
    n = round(duration / dt)
    if abs(n * dt - duration) > 1e-9 * duration:
        raise InvalidInput('duration', duration, f'must be a whole number of steps of {dt} s')
    samples = minimum_jerk(np.asarray(start, dtype=float), np.asarray(goal, dtype=float), duration,
                           np.minimum(np.arange(n + 1) * dt, duration))
    return DesiredMotion(dt=dt, position=samples.position, velocity=samples.velocity,
                         acceleration=samples.acceleration)
