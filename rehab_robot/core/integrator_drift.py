"""How well an integrator conserves the energy of the free, undamped 2-DOF arm (a numerical check).

The free double compound pendulum conserves K + P exactly, so any change of energy along a
simulated swing is integration error. The figure is the largest |E(t) − E(0)| over the run divided
by E(0) (energy measured above the hanging rest pose, so E(0) > 0 for any swing).
"""
from __future__ import annotations

from collections.abc import Sequence

from .arm2_dynamics import state_derivative_fn, total_energy
from .arm2_params import Arm2Params
from .errors import InvalidInput
from .integrators import Stepper, integrate

DEFAULT_START = (1.2, -0.6, 0.0, 2.0)  # (q1, q2 [rad], q̇1, q̇2 [rad/s]): a chaotic-ish swing


def relative_energy_drift(step: Stepper, *, params: Arm2Params = Arm2Params(),
                          x0: Sequence[float] = DEFAULT_START, duration: float = 10.0,
                          dt: float = 1e-3) -> float:
    """max_t |E(t) − E(0)| / E(0) [1] of the free arm integrated by ``step`` from x0 for ``duration``
    [s] at step ``dt`` [s]."""
    if not 0 < dt <= duration < float('inf'):
        raise InvalidInput('dt, duration', (dt, duration), 'need 0 < dt <= duration, both finite [s]')
    zero = (0.0, 0.0)
    f_arm = state_derivative_fn(params)
    xs = integrate(lambda _t, x: f_arm(x, zero), x0, 0.0, dt, round(duration / dt), step)
    e0 = total_energy(params, x0[:2], x0[2:])
    if not e0 > 0:
        raise InvalidInput('x0', x0, 'the arm must start with positive energy (not at rest hanging down)')
    return max(abs(total_energy(params, x[:2], x[2:]) - e0) for x in xs) / e0
