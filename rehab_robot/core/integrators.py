"""Fixed-step ODE integrators, generic over a state-derivative function ``f(t, x) -> ẋ``.

The state is any sequence of floats; the step returns a tuple of floats. Plain floats rather than
numpy arrays because the states here are small (the 2-DOF arm has 4) and numpy's per-call overhead
would dominate: one RK4 step of the arm costs a few µs this way.

:func:`rk4_step` (classical 4th-order Runge-Kutta) is the integrator the simulations use. Why RK4
and not a symplectic scheme: the controlled arm is not a conservative system (PD torque, learned
feed-forward, damping), so a symplectic method's long-run energy guarantee does not apply, while
RK4's O(h⁴) global error does; and the double pendulum's kinetic energy depends on q, so the cheap
semi-implicit Euler is not symplectic in (q, q̇) anyway. At 1 kHz RK4's energy drift on the free
arm is a few 1e-9 of its energy over 10 s, against explicit Euler's (the paper's eq. 3.20) tens
of percent — see :mod:`rehab_robot.core.integrator_drift`.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence

from .errors import InvalidInput

StateDerivative = Callable[[float, Sequence[float]], Sequence[float]]
Stepper = Callable[[StateDerivative, float, Sequence[float], float], tuple[float, ...]]


def euler_step(f: StateDerivative, t: float, x: Sequence[float], h: float) -> tuple[float, ...]:
    """One explicit Euler step x + h·f(t, x) (the paper's eq. 3.20) [state units; t, h in s]."""
    return tuple(xi + h * ki for xi, ki in zip(x, f(t, x)))


def rk4_step(f: StateDerivative, t: float, x: Sequence[float], h: float) -> tuple[float, ...]:
    """One classical 4th-order Runge-Kutta step from (t [s], x) over h [s]."""
    h2 = 0.5 * h
    k1 = f(t, x)
    k2 = f(t + h2, tuple(xi + h2 * ki for xi, ki in zip(x, k1)))
    k3 = f(t + h2, tuple(xi + h2 * ki for xi, ki in zip(x, k2)))
    k4 = f(t + h, tuple(xi + h * ki for xi, ki in zip(x, k3)))
    h6 = h / 6.0
    return tuple(xi + h6 * (a + 2.0 * (b + c) + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4))


def integrate(f: StateDerivative, x0: Sequence[float], t0: float, h: float, steps: int,
              step: Stepper = rk4_step) -> list[tuple[float, ...]]:
    """States at t0, t0 + h, …, t0 + steps·h [s] (steps + 1 of them) from x0 with fixed step h."""
    if not (h > 0 and h < float('inf')):
        raise InvalidInput('h', h, 'step must be a positive finite number of seconds')
    if not (isinstance(steps, int) and steps >= 0):
        raise InvalidInput('steps', steps, 'must be a non-negative integer')
    xs = [tuple(float(v) for v in x0)]
    x, t = xs[0], t0
    for k in range(steps):
        x = step(f, t, x, h)
        t = t0 + (k + 1) * h
        xs.append(x)
    return xs
