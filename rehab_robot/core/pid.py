"""Local PID joint control (paper §IV.A), vectorised over the joints.

Per joint:  u = clip(K_p·e + I + D + u_ff, ±u_max),  e = r − y.

* Derivative on measurement, not on error (a setpoint step gives no derivative kick), through a
  first-order filter of time constant T_f = T_d / N, T_d = K_d / K_p, discretised by backward
  Euler (stable for every dt): D = −K_d·v_f, v_f ← (T_f·v_f + dt·v) / (T_f + dt), where v is the
  measured velocity when given, else the backward difference of y.
* Anti-windup by conditional integration (clamping): the integrator does not grow while the
  output is saturated in the direction the error would push it, and it is always clamped to
  ±integrator_limit. The integrator is stored in torque units, so changing gains is bumpless.
* Bumpless switching: ``reset(..., output=u)`` sets the integrator so that the next output with
  the same inputs equals u.
* ``feedforward`` is added before saturation (gravity compensation, FEL feed-forward).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import control_defaults as defaults
from .errors import ConfigurationError, InvalidInput
from .joint_vector import N_JOINTS, check_dt, joint_vector


def pole_placement_gains(inertia, bandwidth) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """PID gains placing a triple closed-loop pole at −ω for a joint of inertia J (pure J·s² plant).

    J·s³ + K_d·s² + K_p·s + K_i = J·(s + ω)³  ⇒  K_p = 3Jω², K_i = Jω³, K_d = 3Jω.
    ``inertia`` [kg | kg·m²] and ``bandwidth`` ω [rad/s] per joint; returns (kp, ki, kd).
    """
    J = np.asarray(inertia, dtype=float)
    w = np.asarray(bandwidth, dtype=float)
    return 3.0 * J * w**2, J * w**3, 3.0 * J * w


def faster(gains: 'PidGains', factor) -> 'PidGains':
    """The gains with each joint's closed-loop bandwidth ω multiplied by ``factor`` [1] (one number,
    or one per joint): the pole placement's K_p ∝ ω², K_i ∝ ω³, K_d ∝ ω (``pole_placement_gains``);
    limits unchanged."""
    f = np.broadcast_to(np.asarray(factor, dtype=float), (N_JOINTS,))
    if not (np.all(np.isfinite(f)) and np.all(f > 0.0)):
        raise ConfigurationError('bandwidth factor', factor, 'must be finite and > 0 (one number or one per joint)')
    scale = lambda values, p: tuple(float(k * x ** p) for k, x in zip(values, f))  # noqa: E731
    return replace(gains, kp=scale(gains.kp, 2), ki=scale(gains.ki, 3), kd=scale(gains.kd, 1))


def _default_gain(index: int) -> tuple[float, ...]:
    gains = pole_placement_gains(defaults.JOINT_INERTIA, defaults.JOINT_BANDWIDTH)
    return tuple(float(g) for g in gains[index])


def _check_per_joint(name: str, values, positive: bool) -> None:
    if len(values) != N_JOINTS:
        raise ConfigurationError(name, values, f'needs {N_JOINTS} values, one per joint')
    for v in values:
        ok = v > 0.0 if positive else v >= 0.0
        if not (ok and np.isfinite(v)):
            raise ConfigurationError(name, values, 'values must be finite and ' + ('> 0' if positive else '>= 0'))


@dataclass(frozen=True, kw_only=True)
class PidGains:
    """Per-joint PID gains and limits (joint 1 in N/m, N/(m·s), N·s/m, N; the others in N·m/rad …).

    Defaults: pole placement (``pole_placement_gains``) on control_defaults.JOINT_INERTIA and
    JOINT_BANDWIDTH. ``integrator_limit`` defaults to ``output_limit``.
    """
    kp: tuple[float, ...] = _default_gain(0)
    ki: tuple[float, ...] = _default_gain(1)
    kd: tuple[float, ...] = _default_gain(2)
    derivative_filter_n: float = defaults.DERIVATIVE_FILTER_N
    output_limit: tuple[float, ...] = defaults.EFFORT_LIMITS
    integrator_limit: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        for name in ('kp', 'ki', 'kd'):
            _check_per_joint(name, getattr(self, name), positive=False)
        _check_per_joint('output_limit', self.output_limit, positive=True)
        if self.integrator_limit is not None:
            _check_per_joint('integrator_limit', self.integrator_limit, positive=False)
        if not (np.isfinite(self.derivative_filter_n) and self.derivative_filter_n > 0.0):
            raise ConfigurationError('derivative_filter_n', self.derivative_filter_n, 'must be finite and > 0')
        for i, (kp, kd) in enumerate(zip(self.kp, self.kd)):
            if kd > 0.0 and not kp > 0.0:
                raise ConfigurationError(f'kp[{i}]', kp, 'must be > 0 where kd > 0 (the filter uses T_d = kd/kp)')

    def filter_time_constant(self) -> np.ndarray:
        """T_f = K_d / (K_p·N) per joint [s] (0 where K_d = 0)."""
        kp, kd = np.asarray(self.kp), np.asarray(self.kd)
        with np.errstate(divide='ignore', invalid='ignore'):
            tf = np.where(kd > 0.0, kd / (kp * self.derivative_filter_n), 0.0)
        return tf

    def integrator_bounds(self) -> np.ndarray:
        return np.asarray(self.output_limit if self.integrator_limit is None else self.integrator_limit, dtype=float)


def _coupling(c) -> np.ndarray:
    m = np.asarray(c, dtype=float)
    if m.shape != (N_JOINTS, N_JOINTS) or not np.all(np.isfinite(m)):
        raise InvalidInput('coupling', m.shape, f'must be a finite {N_JOINTS}×{N_JOINTS} matrix')
    return m


@dataclass(frozen=True, kw_only=True)
class PidOutput:
    """One PID step: the saturated torque [N | N·m], the demand before saturation, and which joints saturated."""
    torque: np.ndarray
    demand: np.ndarray
    saturated: np.ndarray


class JointPid:
    """The PID of every joint at once. Call ``reset`` when (re)enabling; ``step`` once per period."""

    def __init__(self, gains: PidGains | None = None):
        self.gains = gains or PidGains()
        self._kp = np.asarray(self.gains.kp, dtype=float)
        self._ki = np.asarray(self.gains.ki, dtype=float)
        self._kd = np.asarray(self.gains.kd, dtype=float)
        self._tf = self.gains.filter_time_constant()
        self._u_max = np.asarray(self.gains.output_limit, dtype=float)
        self._i_max = self.gains.integrator_bounds()
        self.integral = np.zeros(N_JOINTS)      # [N·m] the integrator, in output units
        self._v_filtered = np.zeros(N_JOINTS)   # filtered velocity of the measurement
        self._y_prev: np.ndarray | None = None

    def set_gains(self, gains: PidGains) -> None:
        """Switch to ``gains`` keeping the state: the integrator is stored in torque units, so the
        output changes only by the new proportional and derivative terms (small where the error is)."""
        self.gains = gains
        self._kp = np.asarray(gains.kp, dtype=float)
        self._ki = np.asarray(gains.ki, dtype=float)
        self._kd = np.asarray(gains.kd, dtype=float)
        self._tf = gains.filter_time_constant()
        self._u_max = np.asarray(gains.output_limit, dtype=float)
        self._i_max = gains.integrator_bounds()
        self.integral = np.clip(self.integral, -self._i_max, self._i_max)

    @property
    def initialised(self) -> bool:
        return self._y_prev is not None

    def reset(self, measurement, *, setpoint=None, output=None, feedforward=None, velocity=None,
              coupling=None) -> None:
        """Start (or restart) from ``measurement`` [m | rad].

        Without ``output`` the integrator is zeroed. With ``output`` [N·m] (the torque currently
        applied, e.g. by the previous controller), the integrator is set so that a step with this
        setpoint, measurement, velocity and feed-forward returns that torque (bumpless transfer),
        as far as the integrator limit allows. ``coupling``: the C(q) the next step will use (``step``).
        """
        y = joint_vector('measurement', measurement)
        v = np.zeros(N_JOINTS) if velocity is None else joint_vector('velocity', velocity)
        self._y_prev = y
        self._v_filtered = v
        self.integral = np.zeros(N_JOINTS)
        if output is not None:
            u = joint_vector('output', output)
            r = y if setpoint is None else joint_vector('setpoint', setpoint)
            ff = np.zeros(N_JOINTS) if feedforward is None else joint_vector('feedforward', feedforward)
            feedback = u - ff if coupling is None else np.linalg.solve(_coupling(coupling), u - ff)
            wanted = feedback - self._kp * (r - y) + self._kd * v
            self.integral = np.clip(wanted, -self._i_max, self._i_max)

    def step(self, setpoint, measurement, dt: float, *, feedforward=None, velocity=None,
             setpoint_velocity=None, coupling=None) -> PidOutput:
        """One control period: torque [N | N·m] from setpoint and measurement [m | rad] after ``dt`` [s].

        ``velocity`` [m/s | rad/s] is the measured joint velocity (used instead of differencing
        the measurement when given). ``setpoint_velocity`` [m/s | rad/s], when the setpoint moves
        along a known trajectory, makes the derivative act on the velocity error, D = K_d·(ṙ − v_f):
        derivative on measurement alone would drag a tracked motion by T_d·ṙ. Raises InvalidInput
        for dt ≤ 0, NaN or wrong sizes, without changing the controller's state. ``coupling`` C (9×9,
        inertia_coupling.InertiaCoupling): the feedback is applied as C·(P + I + D) — computed-torque
        control, each joint's loop then the one its gains were placed for; None: C = identity.
        """
        dt = check_dt(dt)
        c = None if coupling is None else _coupling(coupling)
        r = joint_vector('setpoint', setpoint)
        y = joint_vector('measurement', measurement)
        ff = np.zeros(N_JOINTS) if feedforward is None else joint_vector('feedforward', feedforward)
        v_meas = None if velocity is None else joint_vector('velocity', velocity)
        r_dot = None if setpoint_velocity is None else joint_vector('setpoint_velocity', setpoint_velocity)
        if self._y_prev is None:
            self.reset(y, velocity=v_meas)
        v = (y - self._y_prev) / dt if v_meas is None else v_meas
        self._v_filtered = (self._tf * self._v_filtered + dt * v) / (self._tf + dt)
        self._y_prev = y

        error = r - y
        fixed = self._kp * error - self._kd * self._v_filtered
        if r_dot is not None:
            fixed = fixed + self._kd * r_dot
        out = (lambda fb: fb + ff) if c is None else (lambda fb: c @ fb + ff)  # noqa: E731
        candidate = self.integral + self._ki * error * dt
        demand = out(fixed + candidate)
        # Conditional integration: freeze the integrator while saturated and the error pushes further out.
        winding_up = (np.abs(demand) > self._u_max) & (np.sign(error * self._ki) == np.sign(demand))
        self.integral = np.clip(np.where(winding_up, self.integral, candidate), -self._i_max, self._i_max)
        demand = out(fixed + self.integral)
        torque = np.clip(demand, -self._u_max, self._u_max)
        return PidOutput(torque=torque, demand=demand, saturated=np.abs(demand) > self._u_max)
