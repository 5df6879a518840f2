"""The exoskeleton's control core as the controller node uses it: one ``step(inputs) -> output`` per period.

Per step: validate the inputs → safety checks (latching protective stop) → mode switch gives the
setpoint (passive: IK targets; active: EMG-gated impedance target, eq. 23; hold) → local PID with
gravity compensation and the optional FEL feed-forward as feed-forward → torque-saturation watch.

Passive mode is position control along the IK targets: when the inputs carry the control time and
the targets' stamp, the setpoint is the smooth trajectory through the targets at that time
(target_trajectory.py) instead of their 100 Hz staircase, with computed-torque feed-forward of its
velocity and acceleration (computed_torque.py, when the controller has the robot's inverse
dynamics), and the PID runs at ``passive_bandwidth_factor`` × its bandwidth (pid.faster).
While stopped, the output is the safe hold (safe_hold.py) until ``rearm`` succeeds.

Invalid inputs (non-finite, wrong sizes, unknown movements, targets outside the joint limits /
patient ROM) raise ``InvalidInput`` and change nothing but a counter; the node logs the error and
publishes ``fallback_output()`` (gravity compensation at the last valid pose, no feedback). After
``max_consecutive_invalid`` invalid inputs in a row the protective stop latches (INVALID_INPUT).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from . import control_defaults as defaults
from .errors import ConfigurationError, InvalidInput, SafetyLimitExceeded
from .arm_follower import ArmFollower
from .impedance import ImpedanceConfig, GatedImpedanceTarget, direction_gates
from .joint_range import JointRange
from .joint_vector import N_JOINTS, check_dt, joint_vector
from .modes import Mode, ModeConfig, ModeSwitch
from .computed_torque import ComputedTorque, DriveModel, InverseDynamics
from .inertia_coupling import InertiaCoupling, MassMatrix
from .pid import JointPid, PidGains, faster
from .safe_hold import HoldConfig, hold_torque
from .target_trajectory import Setpoint, TargetTrajectory, TrajectoryConfig
from .safety import (BLIND_REASONS, InputAges, ProtectiveStop, ProtectiveStopActive, SafetyConfig,
                     SafetyViolation, StopReason, TorqueSaturationMonitor, check_ages, check_interaction,
                     check_positions, check_robot, check_speeds)

#: Gravity torque of the robot (and arm) at q: q [m | rad] → τ_g [N | N·m], e.g. ExoModel.gravity_torque.
GravityModel = Callable[[np.ndarray], np.ndarray]


def zero_gravity(q: np.ndarray) -> np.ndarray:
    """No gravity compensation (a gravity-free plant, or tests)."""
    return np.zeros(N_JOINTS)


class Status(Enum):
    """What the controller is doing this period."""
    RUNNING = 'running'          # tracking the current mode's target
    TRANSITION = 'transition'    # moving the setpoint to a new mode's target
    STOPPED = 'stopped'          # protective stop latched: safe hold, re-arm needed


@dataclass(frozen=True, kw_only=True)
class ControllerConfig:
    """Everything the control core is configured with (defaults: control_defaults)."""
    pid: PidGains = field(default_factory=PidGains)
    impedance: ImpedanceConfig = field(default_factory=ImpedanceConfig)
    modes: ModeConfig = field(default_factory=ModeConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    hold: HoldConfig = field(default_factory=HoldConfig)
    joint_range: JointRange = field(default_factory=JointRange)
    #: passive mode's PID bandwidth per joint as a multiple of ``pid``'s (control_defaults.PASSIVE_BANDWIDTH_FACTOR)
    passive_bandwidth_factor: tuple[float, ...] | float = defaults.PASSIVE_BANDWIDTH_FACTOR
    trajectory: TrajectoryConfig = field(default_factory=TrajectoryConfig)
    drives: DriveModel = field(default_factory=DriveModel)
    #: [kg | kg·m²] the inertia ``pid``'s gains were placed for; with a mass matrix the feedback is
    #: applied through C(q) = M(q)·diag(1/J) (inertia_coupling.py)
    pid_inertia: tuple[float, ...] = defaults.JOINT_INERTIA

    def __post_init__(self) -> None:
        f = np.broadcast_to(np.asarray(self.passive_bandwidth_factor, dtype=float), (N_JOINTS,))
        if not np.all((0.25 <= f) & (f <= 4.0)):
            raise ConfigurationError('passive_bandwidth_factor', self.passive_bandwidth_factor,
                                     'must be within [0.25, 4] (one number or one per joint)')


@dataclass(frozen=True, kw_only=True)
class ControllerInputs:
    """One period's inputs (joint order: dh.JOINT_NAMES).

    q [m | rad], qd [m/s | rad/s] measured; interaction_torque [N | N·m] in joint space from the
    force sensors; targets [m | rad] from the IK (needed in passive mode); triggers: movement name
    → triggered (eq. 22; absent = not triggered); feedforward [N | N·m] (e.g. FEL) added to gravity
    compensation; force_magnitudes [N] per cuff sensor; robot_present from the node's graph view;
    ages [s] of the inputs on a steady clock; dt [s] since the previous step; time [s] the stamp of
    the joint state and targets_time [s] the stamp of ``targets`` (same clock; both given: passive
    mode tracks the smooth trajectory through the targets with feed-forward, module docstring).
    """
    q: np.ndarray
    qd: np.ndarray
    interaction_torque: np.ndarray
    ages: InputAges
    dt: float
    targets: np.ndarray | None = None
    triggers: Mapping[str, bool] = field(default_factory=dict)
    feedforward: np.ndarray | None = None
    force_magnitudes: tuple[float, ...] | np.ndarray | None = None
    robot_present: bool = True
    time: float | None = None
    targets_time: float | None = None


@dataclass(frozen=True, kw_only=True)
class ControllerOutput:
    """The joint torques to publish [N | N·m] and why: mode, status, the latched stop (if any),
    the PID setpoint [m | rad] (None while stopped) and the per-joint EMG gate TC (eq. 23)."""
    torque: np.ndarray
    mode: Mode
    status: Status
    stop: SafetyViolation | None = None
    setpoint: np.ndarray | None = None
    tc: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))


@dataclass(frozen=True, kw_only=True)
class _Valid:
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    targets: np.ndarray | None
    feedforward: np.ndarray
    forces: np.ndarray | None
    dt: float
    time: float | None
    targets_time: float | None


class Controller:
    """Composition of PID, impedance, mode switch, safety and safe hold. Starts in HOLD."""

    def __init__(self, config: ControllerConfig | None = None, gravity: GravityModel | None = None,
                 dynamics: InverseDynamics | None = None, follower: ArmFollower | None = None,
                 mass_matrix: MassMatrix | None = None):
        """``gravity`` g(q) and ``dynamics`` (q, v, a) → τ (e.g. ExoModel.gravity_torque and
        .inverse_dynamics); without ``dynamics`` passive mode has no computed-torque feed-forward.
        ``mass_matrix`` M(q) (ExoModel.mass_matrix): the PID and the hold act through C(q) = M(q)·J⁻¹
        (inertia_coupling.py); without it each joint's torque is its own PID's.
        ``follower``: active mode's redundancy resolution (arm_follower.py; None: the joints no
        movement gates hold their targets)."""
        self.config = config or ControllerConfig()
        self.gravity = gravity or zero_gravity
        cfg = self.config
        self.pid = JointPid(cfg.pid)
        self._gains = {False: cfg.pid, True: faster(cfg.pid, cfg.passive_bandwidth_factor)}
        self._passive_gains = False
        self.trajectory = TargetTrajectory(cfg.trajectory)
        self.computed_torque = None if dynamics is None else ComputedTorque(dynamics, cfg.drives)
        self.coupling = (None if mass_matrix is None else
                         InertiaCoupling(mass_matrix, placed_inertia=cfg.pid_inertia, armature=cfg.drives.armature))
        self.modes = ModeSwitch(cfg.modes, GatedImpedanceTarget(cfg.impedance, cfg.joint_range), follower)
        self.latch = ProtectiveStop()
        self.saturation = TorqueSaturationMonitor(cfg.safety)
        self._effort = np.asarray(cfg.pid.output_limit, dtype=float)
        self._target_lower, self._target_upper = cfg.joint_range.allowed()
        self._last_q: np.ndarray | None = None
        self._hold_pose: np.ndarray | None = None
        self._last_torque = np.zeros(N_JOINTS)
        self._invalid = 0

    # -- commands from the node ------------------------------------------------------------------
    @property
    def mode(self) -> Mode:
        return self.modes.mode

    @property
    def stopped(self) -> bool:
        return self.latch.stopped

    def request_mode(self, mode: Mode) -> None:
        """Switch mode at the next step; ProtectiveStopActive while the stop is latched."""
        if self.latch.stopped:
            raise ProtectiveStopActive(self.latch.violation, f'switch to {mode}')
        self.modes.request(mode)

    def stop(self, why: str = 'operator request') -> None:
        """Latch a protective stop from outside (an operator / e-stop button)."""
        self._trip([SafetyViolation(reason=StopReason.OPERATOR,
                                    error=SafetyLimitExceeded('operator', 1.0, 0.0, why))],
                   self._last_q)

    def rearm(self, inputs: ControllerInputs) -> None:
        """Clear the protective stop, checked against the current ``inputs``: RearmRefused while any
        check still fails. The controller resumes in HOLD at the current pose, bumpless from the hold torque."""
        valid = self._validate(inputs)
        self.latch.rearm(self._violations(inputs, valid, Mode.HOLD))
        g = self._gravity(valid.q)
        self.modes.reset(valid.q)
        self.pid.reset(valid.q, setpoint=valid.q, output=self._last_torque, feedforward=g + valid.feedforward,
                       velocity=valid.qd, coupling=self._coupling(valid.q))
        self.saturation.reset()
        self._invalid = 0

    # -- the periodic step -----------------------------------------------------------------------
    def step(self, inputs: ControllerInputs) -> ControllerOutput:
        """One control period. InvalidInput for bad inputs (see module doc); otherwise the torques."""
        try:
            valid = self._validate(inputs)
            g = self._gravity(valid.q)
        except InvalidInput:
            self._invalid += 1
            if self._invalid >= self.config.safety.max_consecutive_invalid:
                self._trip([SafetyViolation(reason=StopReason.INVALID_INPUT, error=SafetyLimitExceeded(
                    'inputs', float(self._invalid), self.config.safety.max_consecutive_invalid,
                    'consecutive invalid inputs'))], self._last_q)
            raise
        self._invalid = 0
        if self._last_q is None:  # first valid step: start holding here, keep a mode already requested
            requested = self.modes.next_mode
            self.modes.reset(valid.q)
            self.modes.request(requested)
            self.pid.reset(valid.q, velocity=valid.qd)
        self._last_q = valid.q

        violations = self._violations(inputs, valid, self.modes.next_mode)
        if self.latch.stopped or self._trip(violations, valid.q):
            return self._hold(valid, g, blind=any(v.reason in BLIND_REASONS for v in violations))

        desired = self._desired(valid)
        setpoint = self.modes.step(q=valid.q, targets=None if desired is None else desired.position,
                                   interaction_torque=valid.tau, triggers=inputs.triggers, dt=valid.dt)
        passive = self.modes.mode is Mode.PASSIVE
        if passive is not self._passive_gains:   # the integrator is in torque units: no bump
            self.pid.set_gains(self._gains[passive])
            self._passive_gains = passive
        feedforward, setpoint_velocity = g + valid.feedforward, None
        if passive and not self.modes.transitioning and desired is not None:
            setpoint_velocity = desired.velocity
            if self.computed_torque is not None:
                feedforward = feedforward + self.computed_torque.feedforward(valid.q, desired.velocity,
                                                                             desired.acceleration)
        pid = self.pid.step(setpoint, valid.q, valid.dt, feedforward=feedforward, velocity=valid.qd,
                            setpoint_velocity=setpoint_velocity, coupling=self._coupling(valid.q))
        if self._trip(self.saturation.update(pid.demand, self._effort, valid.dt), valid.q):
            return self._hold(valid, g, blind=False)
        self._last_torque = pid.torque
        tc = self.modes.impedance.tc if self.modes.mode is Mode.ACTIVE else np.zeros(N_JOINTS)
        return ControllerOutput(torque=pid.torque.copy(), mode=self.modes.mode,
                                status=Status.TRANSITION if self.modes.transitioning else Status.RUNNING,
                                setpoint=setpoint, tc=tc.copy())

    def fallback_output(self) -> ControllerOutput:
        """What to publish when ``step`` raised: gravity compensation at the last valid pose only."""
        torque = np.zeros(N_JOINTS)
        if self._last_q is not None:
            torque = np.clip(self._gravity(self._last_q), -self._effort, self._effort)
        return ControllerOutput(torque=torque, mode=self.modes.mode,
                                status=Status.STOPPED if self.latch.stopped else Status.RUNNING,
                                stop=self.latch.violation)

    # -- internals -------------------------------------------------------------------------------
    def _desired(self, valid: _Valid) -> Setpoint | None:
        """Passive mode's desired motion at this step: the trajectory through the stamped targets
        (kept inside the allowed range: extrapolation must not leave what the IK checked), or the
        latest target itself, without derivatives, when the inputs carry no times."""
        if valid.targets is None:
            return None
        if valid.time is None or valid.targets_time is None:
            zero = np.zeros(N_JOINTS)
            return Setpoint(position=valid.targets, velocity=zero, acceleration=zero)
        self.trajectory.add(valid.targets_time, valid.targets)
        sp = self.trajectory.at(valid.time)
        position = np.minimum(np.maximum(sp.position, self._target_lower), self._target_upper)
        return Setpoint(position=position, velocity=sp.velocity, acceleration=sp.acceleration)

    def _trip(self, violations: list[SafetyViolation], q) -> bool:
        was_stopped = self.latch.stopped
        if self.latch.trip(violations) and not was_stopped:
            self._hold_pose = None if q is None else np.array(q, dtype=float)
        return self.latch.stopped

    def _hold(self, valid: _Valid, g: np.ndarray, blind: bool) -> ControllerOutput:
        if self._hold_pose is None:
            self._hold_pose = valid.q.copy()
        torque = hold_torque(self.config.hold, hold_pose=self._hold_pose, q=valid.q, qd=valid.qd, gravity=g,
                             feedback=not blind, coupling=None if blind else self._coupling(valid.q))
        self._last_torque = torque
        return ControllerOutput(torque=torque, mode=self.modes.mode, status=Status.STOPPED,
                                stop=self.latch.violation)

    def _coupling(self, q: np.ndarray) -> np.ndarray | None:
        return None if self.coupling is None else self.coupling(q)

    def _gravity(self, q: np.ndarray) -> np.ndarray:
        return joint_vector('gravity(q)', self.gravity(q))

    def _violations(self, inputs: ControllerInputs, valid: _Valid, mode: Mode) -> list[SafetyViolation]:
        cfg = self.config.safety
        return (check_robot(inputs.robot_present)
                + check_ages(inputs.ages, cfg, targets=mode is Mode.PASSIVE, triggers=mode is Mode.ACTIVE)
                + check_positions(valid.q, self.config.joint_range)
                + check_speeds(valid.qd, cfg)
                + check_interaction(valid.tau, valid.forces, cfg))

    def _validate(self, inputs: ControllerInputs) -> _Valid:
        if not isinstance(inputs, ControllerInputs):
            raise InvalidInput('inputs', type(inputs).__name__, 'must be ControllerInputs')
        if not isinstance(inputs.robot_present, (bool, np.bool_)):
            raise InvalidInput('robot_present', inputs.robot_present, 'must be True or False')
        if not isinstance(inputs.ages, InputAges):
            raise InvalidInput('ages', inputs.ages, 'must be InputAges')
        for name in ('joint_state', 'interaction', 'targets', 'triggers'):
            age = getattr(inputs.ages, name)
            if not (isinstance(age, (int, float)) and 0.0 <= age <= math.inf):
                raise InvalidInput(f'ages.{name}', age, 'must be a number of seconds >= 0 (inf = never received)')
        targets = None if inputs.targets is None else joint_vector('targets', inputs.targets)
        if targets is not None:
            outside = ~((self._target_lower <= targets) & (targets <= self._target_upper))
            if outside.any():
                i = int(np.flatnonzero(outside)[0])
                raise InvalidInput('targets', targets, f'joint{i + 1} target {targets[i]:.4f} outside the '
                                   f'joint limits / patient ROM [{self._target_lower[i]:.4f}, {self._target_upper[i]:.4f}]')
        forces = None
        if inputs.force_magnitudes is not None:
            try:
                n_forces = np.asarray(inputs.force_magnitudes, dtype=float).size
            except (TypeError, ValueError) as exc:
                raise InvalidInput('force_magnitudes', inputs.force_magnitudes, f'must be numbers [N] ({exc})') from exc
            forces = joint_vector('force_magnitudes', inputs.force_magnitudes, n=n_forces)
        direction_gates(self.config.impedance.movement_gates, inputs.triggers)
        ff = np.zeros(N_JOINTS) if inputs.feedforward is None else joint_vector('feedforward', inputs.feedforward)
        for name in ('time', 'targets_time'):
            value = getattr(inputs, name)
            if value is not None and not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise InvalidInput(name, value, 'must be a finite time [s] or None')
        last = self.trajectory.newest_stamp
        if inputs.targets_time is not None and last is not None and inputs.targets_time < last:
            raise InvalidInput('targets_time', inputs.targets_time, f'older than the previous targets ({last} s)')
        return _Valid(q=joint_vector('q', inputs.q), qd=joint_vector('qd', inputs.qd),
                      tau=joint_vector('interaction_torque', inputs.interaction_torque), targets=targets,
                      feedforward=ff, forces=forces, dt=check_dt(inputs.dt), time=inputs.time,
                      targets_time=inputs.targets_time)
