"""core/inertia_coupling.py: the joint PIDs mapped through C(q) = M(q)·J⁻¹ tolerate command delay."""
from __future__ import annotations

import collections

import numpy as np
import pytest

from rehab_robot.core import control_defaults as defaults
from rehab_robot.core.controller import Controller, ControllerInputs
from rehab_robot.core.dh import ExoGeometry, home_q
from rehab_robot.core.errors import ConfigurationError
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.inertia_coupling import InertiaCoupling
from rehab_robot.core.modes import Mode
from rehab_robot.core.safety import InputAges, StopReason

N = 9
DT = defaults.CONTROL_PERIOD
FRESH = InputAges(joint_state=0.002, interaction=0.002, targets=0.01, triggers=0.01)


def pose():
    q = home_q()
    q[6] = -1.0            # the elbow bent
    return q


def inputs(q, *, qd, targets):
    return ControllerInputs(q=q, qd=qd, interaction_torque=np.zeros(N), targets=targets, triggers={}, ages=FRESH, dt=DT)


def test_a_diagonal_robot_of_the_placed_inertia_gives_the_identity():
    j = np.asarray(defaults.JOINT_INERTIA)
    c = InertiaCoupling(lambda q: np.diag(j), armature=(0.0,) * N)
    np.testing.assert_allclose(c(home_q()), np.eye(N))


def test_the_coupled_loop_has_the_placed_damping_on_every_mode():
    """M(q)⁻¹·(C·K_d) = J⁻¹·K_d: the coupled robot's damping rates are the placed ones (3ω), whatever
    M(q) is — with the PID's torques applied directly, max eig(M⁻¹·K_d) reaches ~650 1/s."""
    from rehab_robot.core.pid import pole_placement_gains
    model = ExoModel.from_geometry(ExoGeometry())
    coupling = InertiaCoupling(model.mass_matrix)
    _, _, kd = pole_placement_gains(defaults.JOINT_INERTIA, defaults.JOINT_BANDWIDTH)
    rng = np.random.default_rng(1)
    q = home_q() + rng.uniform(-0.4, 0.4, N) * (np.arange(N) > 0)
    m = np.asarray(model.mass_matrix(q)) + np.diag(defaults.DRIVE_ARMATURE)
    direct = np.linalg.eigvals(np.linalg.solve(m, np.diag(kd))).real.max()
    coupled = np.sort(np.linalg.eigvals(np.linalg.solve(m, coupling(q) @ np.diag(kd))).real)
    np.testing.assert_allclose(coupled, np.sort(kd / np.asarray(defaults.JOINT_INERTIA)), rtol=1e-6)
    assert coupled.max() <= 3.0 * max(defaults.JOINT_BANDWIDTH) * 1.000001 < 200.0 < direct


def _step_with_delay(*, coupled: bool, delay_ticks: int, seconds: float = 4.0):
    """Passive step to a target on the rigid-body exoskeleton, each command applied ``delay_ticks``
    control periods late; returns (largest joint error [rad] at the end, stop reason or None)."""
    model = ExoModel.from_geometry(ExoGeometry())
    model.model.armature[:] = np.asarray(defaults.DRIVE_ARMATURE)
    controller = Controller(gravity=model.gravity_torque, mass_matrix=model.mass_matrix if coupled else None)
    q, v = pose(), np.zeros(N)
    controller.request_mode(Mode.PASSIVE)
    # a small step: the loop's stability, not its speed limits (a 0.3 rad step alone reaches 1.5 rad/s)
    targets = pose() + 0.05 * np.array([0.5, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, 1.0])
    late: collections.deque = collections.deque()
    for _ in range(int(seconds / DT)):
        out = controller.step(inputs(q, qd=v, targets=targets))
        if out.stop is not None:
            return None, out.stop.reason
        late.append(out.torque)
        torque = late.popleft() if len(late) > delay_ticks else late[0]
        v = v + DT * model.forward_dynamics(q, v, torque)
        q = q + DT * v
    return float(np.abs(q - targets).max()), None


@pytest.mark.parametrize('delay_ticks', [0, 2, 4])
def test_the_coupled_pid_reaches_its_target_with_up_to_8_ms_of_command_delay(delay_ticks):
    error, stop = _step_with_delay(coupled=True, delay_ticks=delay_ticks)
    assert stop is None and error < 1e-3


def test_without_coupling_4_ms_of_command_delay_ring_into_a_joint_speed_stop():
    """Why the coupling is there: the same gains applied joint by joint (what real time did)."""
    assert _step_with_delay(coupled=False, delay_ticks=0)[1] is None
    assert _step_with_delay(coupled=False, delay_ticks=2)[1] is StopReason.JOINT_SPEED


@pytest.mark.parametrize('name, kwargs', [('placed_inertia', {'placed_inertia': (1.0,) * 8}),
                                          ('placed_inertia', {'placed_inertia': (0.0,) * N}),
                                          ('armature', {'armature': (np.nan,) * N})])
def test_bad_inertias_are_refused_by_name(name, kwargs):
    with pytest.raises(ConfigurationError, match=name):
        InertiaCoupling(lambda q: np.eye(N), **kwargs)
