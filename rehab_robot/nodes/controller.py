"""controller: the exoskeleton's control loop as a node — every /joint_states answered by one /joint_commands.

Messages in → core.controller.Controller.step → torques out (effort of the 9 joints, header.stamp copied
from the /joint_states message answered). The core does the numbers (PID + gravity compensation,
EMG-gated impedance, mode switch, protective stop, safe hold); this node validates messages, measures
input ages on a steady clock, runs the watchdog, and reports on /controller/status.

* Start-up: not armed until /robot_description (the URDF → ExoModel gravity) and a first
  /force/interaction_torque are in. Until then no command at all in real time (the robot keeps its
  brakes on, the simulator holds at t = 0, and the loop, the calibration window and the task all start
  with the first armed answer — seen: a force driver that heard the simulator 2 s late, and a session
  whose lap began 1.6 s before passive mode); in lockstep each /joint_states is answered with the core's
  safe hold around the first pose once the URDF is in (none before it). The
  controller starts in HOLD and switches to ``mode`` once ``calibration_seconds`` of graph time (from
  the first /joint_states stamp) are over and that mode's input is in (passive: a fresh /robot/joint_targets; active: a fresh /emg/trigger,
  unless ``emg_trigger`` is false). A protective stop before that cancels the automatic switch.
* Watchdog (steady clock, every ``watchdog_period``): /joint_states older than
  ``joint_state_timeout`` or without a publisher → the core's protective stop (STALE_JOINT_STATE /
  ROBOT_LOST). Stale interaction torque / targets / triggers, limits, speed, torque and interaction
  torque are checked by the core on every step. A stop latches until 'rearm' on /controller/command,
  which is refused (on status and in the log) while a cause persists; after a re-arm the robot holds
  and waits for a mode command.
* Lockstep (``use_sim_time`` true): /joint_states(t) is answered once /force/interaction_torque(t) and
  the targets/triggers the mode needs for t are in (core.lockstep), or after ``lockstep_timeout``
  [s wall] with what is there (a warning). Inputs whose topic has no publisher are not waited for,
  except before the first answer (sim time leaves 0 with it; a publisher may not be discovered yet).
  Ages given to the core are then sim-time differences to t (reproducible); the wall watchdog only
  counts while no /joint_states is waiting for an answer. In real time every /joint_states is
  answered at once with the newest inputs.
* Every message is validated (convert.py): a bad one is dropped with a throttled warning naming the
  problem and counted; it never changes the command. A bad /joint_states is answered (if its stamp is
  new) with the command in force and reported to the core, which latches INVALID_INPUT after
  ``max_consecutive_invalid`` in a row; one with an old stamp is not the robot's current state and is
  only dropped (the watchdog still stops a robot whose valid states stop coming). A /joint_states
  re-sent with the stamp just answered gets the same command again (the robot missed it); an older
  stamp is rejected.

Commands (/controller/command): 'rearm', 'hold', 'stop' (operator protective stop), 'mode passive',
'mode active'.
"""
from __future__ import annotations

import math
import sys
import time
from collections import Counter, deque
from dataclasses import dataclass, replace

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType

from .. import config, graph
from ..convert import (joint_command_msg, joint_state_from_msg, parse_controller_command, refill_effort_msg,
                       stamp_to_ns, status_msg, trigger_from_msg)
from ..core import control_defaults as defaults
from ..core.arm_follower import ArmFollower
from ..core.controller import Controller, ControllerConfig, ControllerInputs, ControllerOutput
from ..core.errors import InvalidInput
from ..core.exo_model import ExoModel
from ..core.impedance import ImpedanceConfig, direction_gates
from ..core.joint_vector import N_JOINTS
from ..core.lockstep import InputRequirement, missing_inputs
from ..core.modes import Mode
from ..core.pid import PidGains
from ..core.safe_hold import hold_torque
from ..core.safety import InputAges, RearmRefused, SafetyConfig
from .node_help import help_requested, usage
from .runtime import ParamSpec, RehabNode, run_node
from .heap import freeze_heap

OK, WARN, ERROR = 0, 1, 2
NS = 1_000_000_000
#: A control step longer than this [s] is logged (throttled): 5 control periods.
SLOW_STEP_S = 0.01
#: Real time: the first answer waits until /joint_states has come this long [s] without a gap over
#: ``joint_state_timeout`` (a robot whose state stream is not yet regular is not started). Seen: the
#: simulator's first publishes blocking ~300 ms (inside Fast DDS, cause not established) just after the
#: controller's first answer — a stop at once.
START_STEADY_S = 0.5
#: Input names (status counters, lockstep requirements) → their topics.
JOINT_STATES, INTERACTION, TARGETS, TRIGGERS, COMMAND, DESCRIPTION = (
    'joint_states', 'interaction', 'targets', 'triggers', 'command', 'robot_description')
TOPIC = {JOINT_STATES: graph.JOINT_STATES, INTERACTION: graph.FORCE_INTERACTION_TORQUE,
         TARGETS: graph.ROBOT_JOINT_TARGETS, TRIGGERS: graph.EMG_TRIGGER, COMMAND: graph.CONTROLLER_COMMAND,
         DESCRIPTION: graph.ROBOT_DESCRIPTION}
#: Lockstep: at most this many /joint_states wait for their inputs; beyond, the oldest is answered as is.
MAX_PENDING = 8
#: How long a rejected input keeps the status at WARN [s].
REJECT_WARN_S = 1.0


def _stiffness_problem(values) -> str | None:
    if len(values) != N_JOINTS or not all(isinstance(v, float) and 0.0 < v < math.inf for v in values):
        return f'needs {N_JOINTS} finite values > 0 [N/m | N·m/rad], joint1 … joint{N_JOINTS}'
    return None


PARAMS = (
    ParamSpec(name='mode', default='passive', choices=('passive', 'active'),
              description='mode after the calibration window; a change at run time switches like '
                          "'mode <name>' on /controller/command (refused while stopped or without its input)"),
    ParamSpec(name='emg_trigger', default=True, read_only=True,
              description='active mode gated by /emg/trigger (eq. 23); false: every movement counts as triggered'),
    ParamSpec(name='follow_arm', default=True, read_only=True,
              description='active mode: every joint follows the IK of the arm pose the gated joints describe, '
                          "the patient's shoulder fixed (core/arm_follower.py); false: ungated joints hold"),
    ParamSpec(name='patient_file', default='', read_only=True,
              description="patient profile YAML ('' = config/patient_default.yaml): shoulder and segment "
                          'lengths for follow_arm (the robot set to this patient, as human_robot_ik has it)'),
    ParamSpec(name='calibration_seconds', default=2.0, lo=0.0, hi=60.0, read_only=True,
              description='[s of graph time] hold from the first /joint_states before switching to mode'),
    ParamSpec(name='joint_state_timeout', default=0.05, lo=0.005, hi=10.0, read_only=True,
              description='[s wall] /joint_states older than this → protective stop (watchdog)'),
    ParamSpec(name='interaction_timeout', default=0.05, lo=0.005, hi=1.0, read_only=True,
              description='[s] /force/interaction_torque older than this → protective stop'),
    ParamSpec(name='targets_timeout', default=defaults.MAX_AGE_TARGETS, lo=0.01, hi=2.0, read_only=True,
              description='[s] /robot/joint_targets older than this in passive mode → protective stop'),
    ParamSpec(name='triggers_timeout', default=defaults.MAX_AGE_TRIGGERS, lo=0.01, hi=2.0, read_only=True,
              description='[s] /emg/trigger older than this in active mode → protective stop'),
    ParamSpec(name='watchdog_period', default=0.01, lo=0.002, hi=0.05, read_only=True,
              description='[s wall] period of the steady-clock watchdog'),
    ParamSpec(name='gain_scale', default=1.0, lo=0.1, hi=2.0, read_only=True,
              description='[1] factor on the PID gains K_p, K_i, K_d (pole-placement defaults)'),
    ParamSpec(name='impedance_stiffness', default=[float(k) for k in defaults.IMPEDANCE_STIFFNESS], read_only=True,
              description='[N/m | N·m/rad] impedance K per joint (eqs. 20, 23)', check=_stiffness_problem),
    ParamSpec(name='status_rate', default=10.0, lo=1.0, hi=50.0, read_only=True,
              description='[Hz] /controller/status rate (also published on every change)'),
    ParamSpec(name='lockstep_timeout', default=0.25, lo=0.005, hi=5.0,
              description='[s wall] lockstep: answer /joint_states(t) with what is there after this long'),
    ParamSpec(name='command_subscribers', default=1, lo=0, hi=16, read_only=True,
              description='lockstep: the first /joint_states is answered once /joint_commands has this many '
                          'matched subscribers (the simulator; +1 for a recorder, which must not miss the start)'),
    ParamSpec(name='targets_period', default=0.01, lo=0.001, hi=1.0, read_only=True,
              description='[s] lockstep: /robot/joint_targets come at multiples of this period'),
    ParamSpec(name='triggers_period', default=0.01, lo=0.001, hi=1.0, read_only=True,
              description='[s] lockstep: /emg/trigger comes at multiples of this period'),
    ParamSpec(name='triggers_offset', default=0.01, lo=0.0, hi=1.0, read_only=True,
              description='[s] lockstep: stamp of the first /emg/trigger, the phase of the later ones (EMG '
                          'blocks are stamped at their end: the first 10 ms block answers at 10 ms; before it '
                          'no trigger is waited for)'),
)


def controller_config(p: dict) -> ControllerConfig:
    """The core's configuration from the node's parameter values."""
    base = PidGains()
    scale = p['gain_scale']
    pid = PidGains(kp=tuple(scale * k for k in base.kp), ki=tuple(scale * k for k in base.ki),
                   kd=tuple(scale * k for k in base.kd))
    safety = SafetyConfig(max_age_joint_state=p['joint_state_timeout'], max_age_interaction=p['interaction_timeout'],
                          max_age_targets=p['targets_timeout'], max_age_triggers=p['triggers_timeout'])
    return ControllerConfig(pid=pid, impedance=ImpedanceConfig(stiffness=tuple(p['impedance_stiffness'])),
                            safety=safety)


def _same(a, b) -> bool:
    """Two parsed input values are equal (arrays element-wise, anything else by ==)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b)
    return a == b


def lockstep_requirements(p: dict) -> dict[str, InputRequirement]:
    """What /joint_states(t) waits for in lockstep: interaction torque at t, targets/triggers of their period."""
    ns = lambda s: round(s * NS)  # noqa: E731
    return {INTERACTION: InputRequirement(name=INTERACTION, period_ns=0),
            TARGETS: InputRequirement(name=TARGETS, period_ns=ns(p['targets_period'])),
            TRIGGERS: InputRequirement(name=TRIGGERS, period_ns=ns(p['triggers_period']),
                                       offset_ns=ns(p['triggers_offset']))}


@dataclass(frozen=True)
class Sample:
    """One valid input message: its stamp [ns], the converted value, when it arrived (time.monotonic [s])."""
    stamp_ns: int
    value: object
    received: float


class Stream:
    """The last few valid messages of one input, oldest first (lockstep picks the one belonging to t)."""

    def __init__(self, depth: int = 16):
        self._items: deque[Sample] = deque(maxlen=depth)

    @property
    def latest(self) -> Sample | None:
        return self._items[-1] if self._items else None

    def add(self, sample: Sample) -> None:
        self._items.append(sample)

    def heard_again(self, received: float) -> None:
        """The newest sample came again (a repeat): its publisher is alive and it is still current, so its
        age [s wall] counts from now (a simulator holding at t = 0 re-sends its first messages)."""
        self._items[-1] = replace(self._items[-1], received=received)

    def at_or_before(self, t_ns: int) -> Sample | None:
        """The newest sample stamped ≤ t (None if every sample is later or there is none)."""
        for sample in reversed(self._items):
            if sample.stamp_ns <= t_ns:
                return sample
        return None


class ControllerNode(RehabNode):
    """Subscriptions → validation → Controller.step → /joint_commands; watchdog and status timers."""

    def __init__(self, **kwargs):
        super().__init__('controller', **kwargs)
        p = self.declare_params(PARAMS)
        self.config = controller_config(p)
        self.requirements = lockstep_requirements(p)
        self.start_mode = Mode(p['mode'])
        self.emg_trigger = p['emg_trigger']
        self.calibration_ns = round(p['calibration_seconds'] * NS)
        self.js_timeout = p['joint_state_timeout']
        self.lockstep_timeout = p['lockstep_timeout']
        self.command_subscribers = p['command_subscribers']
        self.lockstep = self.sim_time
        patient = config.load_patient(p['patient_file'] or None)
        self.follower = ArmFollower.for_patient(config.geometry_for_patient(patient), patient) \
            if p['follow_arm'] else None
        self._all_triggered = {m: True for m in self.config.impedance.movement_gates}
        self._target_range = self.config.joint_range.allowed()

        self.controller: Controller | None = None
        self.model: ExoModel | None = None
        self._urdf = ''
        self.streams = {INTERACTION: Stream(), TARGETS: Stream(), TRIGGERS: Stream()}
        self.joint_state: Sample | None = None      # newest valid /joint_states
        self._last_js_ns: int | None = None         # newest /joint_states stamp taken (valid or answered)
        self._first_js_ns: int | None = None
        self._js_heard = -math.inf                  # time.monotonic() of the newest valid /joint_states
        self._js_steady_since = math.inf            # … and of the first one after the last gap
        self._last_step_ns: int | None = None
        self.pending: deque[Sample] = deque()       # lockstep: /joint_states waiting for their inputs
        self.auto_mode: Mode | None = self.start_mode   # the switch after calibration, until done/cancelled
        self.rejected: Counter[str] = Counter()
        self.lockstep_timeouts = 0
        self.answered = 0
        self.last_torque = np.zeros(N_JOINTS)
        self._last_cmd_ns: int | None = None        # stamp of the last /joint_commands sent
        self._prearm_pose: np.ndarray | None = None
        self.note = ''                              # outcome of the last operator command
        self._last_reject: tuple[float, str] = (-math.inf, '')
        self._logged_mode = Mode.HOLD
        self._logged_stop = None
        self._status_key = None
        self._present: dict[str, bool] = {}

        # Real time: the newest /joint_states and τ only. A controller late by a few periods must answer the
        # newest state, not work through a backlog (measured: depth 10 kept commands 20 ms behind at p50,
        # 185 ms at p99, and the hold went unstable under that delay). Lockstep answers every state, from
        # deep queues (graph.QosSpec.reader).
        newest = () if self.lockstep else (JOINT_STATES, INTERACTION)
        qos = lambda name: (TOPIC[name].qos.to_rclpy(depth=1) if name in newest  # noqa: E731
                            else self.reader_qos(TOPIC[name]))
        # The writer's deep history (graph.QosSpec.publisher) also serves lockstep: the first answer waits
        # until the simulator's and the recorder's readers have matched *this writer*, but the recorder's
        # side may match it later; a reliable writer then resends what its history still holds (CI: one
        # command missing from a bag with depth 10). Volatile: a reader that matches later gets nothing old.
        self._cmd_msg = joint_command_msg(0.0, np.zeros(N_JOINTS))   # refilled for each answer (cheaper)
        self._cmd_pub = self.create_publisher(graph.JOINT_COMMANDS.msg_class(), graph.JOINT_COMMANDS.name,
                                              graph.JOINT_COMMANDS.qos.publisher())
        self._status_pub = self.create_publisher(graph.CONTROLLER_STATUS.msg_class(), graph.CONTROLLER_STATUS.name,
                                                 graph.CONTROLLER_STATUS.qos.publisher())
        self._subs = {name: self.create_subscription(TOPIC[name].msg_class(), TOPIC[name].name, callback, qos(name))
                      for name, callback in ((JOINT_STATES, self._on_joint_states), (INTERACTION, self._on_interaction),
                                             (TARGETS, self._on_targets), (TRIGGERS, self._on_triggers),
                                             (DESCRIPTION, self._on_robot_description), (COMMAND, self._on_command))}
        steady = Clock(clock_type=ClockType.STEADY_TIME)   # never sim time: it may stand still
        self.create_timer(p['watchdog_period'], self._on_watchdog, clock=steady)
        self.create_timer(1.0 / p['status_rate'], self._publish_status, clock=steady)
        self.add_on_set_parameters_callback(self._check_mode_change)
        self.add_post_set_parameters_callback(self._apply_mode_change)
        self._refresh_presence()

    def start(self) -> None:
        clock = 'lockstep (sim time)' if self.lockstep else 'real time'
        self.get_logger().info(f'controller up ({clock}): holding until /robot_description and '
                               f'/force/interaction_torque are in; {self.start_mode.value} mode after '
                               f'{self.calibration_ns / NS:g} s of graph time')
        self._publish_status()

    # -- inputs ----------------------------------------------------------------------------------
    def _on_joint_states(self, msg) -> None:
        now = time.monotonic()
        try:
            stamp_ns = stamp_to_ns(msg.header.stamp)
        except InvalidInput as exc:
            self._reject(JOINT_STATES, exc)
            self._report_invalid_joint_state()
            return
        new = self._last_js_ns is None or stamp_ns > self._last_js_ns
        try:
            sample = joint_state_from_msg(msg, require=('position', 'velocity'))
        except InvalidInput as exc:
            self._reject(JOINT_STATES, exc)
            if new:   # answer it (lockstep waits for that stamp) with the command already in force
                self._report_invalid_joint_state()
                self._last_js_ns = stamp_ns
                self._publish_command(stamp_ns, self._held_torque())
            # else: an old stamp is not the robot's current state (a replay, a stray publisher): it says
            # nothing about the robot, so it does not count towards the invalid-input stop
            return
        if now - self._js_heard > self.js_timeout:
            self._js_steady_since = now
        self._js_heard = now
        if stamp_ns == self._last_js_ns:
            if self.lockstep or self._last_cmd_ns == stamp_ns:
                self._answer_again(stamp_ns)
                return
            # real time: a repeat of a state not answered yet (no model then) is answered now, as new
        elif not new:
            self._reject(JOINT_STATES, InvalidInput('header.stamp', stamp_ns,
                                                    f'not after the previous /joint_states ({self._last_js_ns} ns)'))
            return
        self._last_js_ns = stamp_ns
        js = Sample(stamp_ns, sample, now)
        self.joint_state = js
        if self._first_js_ns is None:
            self._first_js_ns = stamp_ns
        if self.lockstep:
            self.pending.append(js)
            self._answer_ready(now)
        else:
            self._answer(js, now)

    def _answer_again(self, stamp_ns: int) -> None:
        """A re-sent /joint_states (the robot missed our answer, e.g. before its subscription matched):
        send the same command again; the control step is not repeated."""
        if self._last_cmd_ns == stamp_ns:
            self._publish_command(stamp_ns, self.last_torque)
        # else: still waiting for its inputs (lockstep); it will be answered once

    def _on_interaction(self, msg) -> None:
        self._accept(INTERACTION, msg, lambda m: joint_state_from_msg(m, require=('effort',)).effort)

    def _on_targets(self, msg) -> None:
        self._accept(TARGETS, msg, self._targets_from_msg)

    def _on_triggers(self, msg) -> None:
        self._accept(TRIGGERS, msg, self._triggers_from_msg)

    def _accept(self, name: str, msg, parse) -> None:
        now = time.monotonic()
        try:
            stamp_ns = stamp_to_ns(msg.header.stamp)
            value = parse(msg)
            last = self.streams[name].latest
            if last is not None and stamp_ns == last.stamp_ns and _same(value, last.value):
                # a repeat (the start: the graph re-sends its first messages for late joiners)
                self.streams[name].heard_again(now)
                return
            if last is not None and not stamp_ns > last.stamp_ns:
                raise InvalidInput('header.stamp', stamp_ns, f'not after the previous message ({last.stamp_ns} ns)')
        except InvalidInput as exc:
            self._reject(name, exc)
            return
        self.streams[name].add(Sample(stamp_ns, value, now))
        if self.lockstep:
            self._answer_ready(now)

    def _targets_from_msg(self, msg) -> np.ndarray:
        q = joint_state_from_msg(msg, require=('position',)).position
        lower, upper = self._target_range
        outside = np.flatnonzero(~((lower <= q) & (q <= upper)))
        if outside.size:
            i = int(outside[0])
            raise InvalidInput('targets', f'joint{i + 1} = {q[i]:.4f}',
                               f'outside the joint limits / patient ROM [{lower[i]:.4f}, {upper[i]:.4f}]')
        return q

    def _triggers_from_msg(self, msg) -> dict[str, bool]:
        state = trigger_from_msg(msg)
        triggers = {m: bool(on) for m, on in zip(state.movements, state.triggered)}
        direction_gates(self.config.impedance.movement_gates, triggers)   # unknown movement → InvalidInput
        return triggers

    def _on_robot_description(self, msg) -> None:
        if self.controller is not None:
            if msg.data != self._urdf:
                self.warn_throttled('urdf', 'ignored a different /robot_description: the controller keeps the '
                                            'model it armed with (restart it to change robots)', 10.0)
            return
        try:
            model = ExoModel(msg.data)
        except ValueError as exc:    # InvalidInput, or Pinocchio's ValueError for XML that is no URDF
            self._reject(DESCRIPTION, InvalidInput('robot_description', msg.data[:40], str(exc).splitlines()[0]))
            return
        self.model, self._urdf = model, msg.data
        self.controller = Controller(self.config, gravity=model.gravity_torque, dynamics=model.inverse_dynamics,
                                     follower=self.follower, mass_matrix=model.mass_matrix)
        freeze_heap()   # the model is start-up: out of the collector's walks (nodes/heap.py)
        self.get_logger().info(f'model from /robot_description ({model.n} joints): gravity compensation on')
        self._update_status()
        if self.lockstep:
            self._answer_ready(time.monotonic())

    def _reject(self, name: str, exc: InvalidInput) -> None:
        self.rejected[name] += 1
        text = f'{TOPIC[name].name}: dropped an invalid message: {exc}'
        self._last_reject = (time.monotonic(), text)
        self.warn_throttled(f'reject:{name}:{exc.what}:{exc.why[:24]}', text)
        self._update_status()

    def _report_invalid_joint_state(self) -> None:
        """Tell the core a period went by without a valid joint state (its consecutive-invalid latch)."""
        if self.controller is None or self.streams[INTERACTION].latest is None:
            return
        try:   # q = NaN stands for "no valid measurement": the core refuses it and counts it
            self.controller.step(ControllerInputs(q=np.full(N_JOINTS, np.nan), qd=np.zeros(N_JOINTS),
                                                  interaction_torque=np.zeros(N_JOINTS), dt=defaults.CONTROL_PERIOD,
                                                  ages=InputAges(joint_state=0.0, interaction=0.0)))
        except InvalidInput:
            pass
        self._note_transitions()

    # -- answering /joint_states -------------------------------------------------------------------
    def _armed_ready(self) -> bool:
        return self.controller is not None and self.streams[INTERACTION].latest is not None

    def _answer(self, js: Sample, now: float) -> None:
        if self.model is None:
            # No command before the robot's model: even a zero torque would release the simulator's (the
            # robot's) fail-safe brakes, and the column would drop until the model came.
            self._update_status()
            return
        if not self.lockstep and self.answered == 0 and not self._start_real_time_loop(now):
            self._update_status()   # real-time start-up: no command, the robot on its brakes (module docstring)
            return
        if not self._armed_ready():   # lockstep only (real time does not answer before it is armed)
            self._publish_command(js.stamp_ns, self._unarmed_torque(js.value))
            self._update_status()
            return
        self._maybe_start_mode(js.stamp_ns, now)
        dt = defaults.CONTROL_PERIOD
        if self._last_step_ns is not None and js.stamp_ns > self._last_step_ns:
            dt = (js.stamp_ns - self._last_step_ns) / NS
            if dt > self.js_timeout:
                # Only after a gap that latched a stop (watchdog): that step holds, and re-arm resets the
                # PID, so no integrator or setpoint ramp may be fed the whole gap.
                dt = defaults.CONTROL_PERIOD
        self._last_step_ns = js.stamp_ns
        started = time.monotonic()
        try:
            out = self.controller.step(self._inputs(js, now, js_age=0.0 if self.lockstep else now - js.received,
                                                    dt=dt))
        except InvalidInput as exc:
            self.warn_throttled('step', f'control step refused its inputs, commanding gravity compensation: {exc}')
            out = self.controller.fallback_output()
        took = time.monotonic() - started
        if took > SLOW_STEP_S:   # a step this long starves the loop's other callbacks (inputs look stale)
            self.warn_throttled('slow_step', f'control step took {took * 1e3:.1f} ms (mode {out.mode.value})', 5.0)
        self._publish_command(js.stamp_ns, out.torque)
        self.answered += 1
        self._note_transitions(out)

    def _start_real_time_loop(self, now: float) -> bool:
        """Real time, before the first answer: False while not armed, while /joint_states has not been regular
        for START_STEADY_S, or while the newest τ is older than the core's limit (a τ
        from before a start-up pause — seen: 59 ms — would latch stale_interaction at the first step; the
        simulator repeats its first state until it is answered). When True, the calibration window starts
        now, with the loop, not with the first state heard: a simulator holding at t = 0 stamped that state
        seconds ago (seen: 2.5 s, and passive mode started without any rest). Stamps are the system clock
        here, as is the node clock."""
        if not self._armed_ready() or now - self._js_steady_since < START_STEADY_S:
            return False
        if now - self.streams[INTERACTION].latest.received > self.config.safety.max_age_interaction:
            return False
        self._first_js_ns = max(self._first_js_ns, self.get_clock().now().nanoseconds)
        return True

    def _inputs(self, js: Sample, now: float, *, js_age: float, dt: float, present: bool = True) -> ControllerInputs:
        """The core's inputs for the joint state ``js``: newest inputs (real time) or those of t (lockstep)."""
        t = js.stamp_ns
        tau, targets, trig = (self._pick(name, t) for name in (INTERACTION, TARGETS, TRIGGERS))
        if self.emg_trigger:
            triggers, trigger_age = ({} if trig is None else trig.value), self._age(trig, t, now)
        else:   # no EMG gating: every movement is on, and there is no stream to go stale
            triggers, trigger_age = self._all_triggered, 0.0
        ages = InputAges(joint_state=js_age, interaction=self._age(tau, t, now), targets=self._age(targets, t, now),
                         triggers=trigger_age)
        return ControllerInputs(q=js.value.position, qd=js.value.velocity, dt=dt, ages=ages, robot_present=present,
                                interaction_torque=np.zeros(N_JOINTS) if tau is None else tau.value,
                                targets=None if targets is None else targets.value, triggers=triggers,
                                **self._trajectory_times(t, targets, now))

    def _trajectory_times(self, t_ns: int, targets: Sample | None, now: float) -> dict:
        """The core's ``time`` and ``targets_time`` [s] on the targets' clock (relative to the first
        /joint_states, so the floats stay exact): lockstep — both stamps are sim time; real time —
        the stamps come from two nodes' clocks, so "now" is the target's stamp plus the wall time
        since it arrived."""
        if targets is None:
            return {}
        origin = self._first_js_ns if self._first_js_ns is not None else targets.stamp_ns
        targets_time = (targets.stamp_ns - origin) / NS
        if self.lockstep:
            return {'time': (t_ns - origin) / NS, 'targets_time': targets_time}
        return {'time': targets_time + max(0.0, now - targets.received), 'targets_time': targets_time}

    def _pick(self, name: str, t_ns: int) -> Sample | None:
        stream = self.streams[name]
        return stream.at_or_before(t_ns) if self.lockstep else stream.latest

    def _age(self, sample: Sample | None, t_ns: int, now: float) -> float:
        """Age [s] of an input: wall time since it arrived (real time), sim time to t (lockstep)."""
        if sample is None:
            return math.inf
        return max(0.0, (t_ns - sample.stamp_ns) / NS) if self.lockstep else now - sample.received

    def _held_torque(self) -> np.ndarray:
        if self.controller is not None and self.controller.stopped:
            return self.controller.fallback_output().torque
        return self.last_torque

    def _unarmed_torque(self, sample) -> np.ndarray:
        """Before arming: the core's safe hold (soft damped PD + gravity) around the first pose seen with
        the model — gravity alone would let the patient's arm, which the URDF lacks, sink."""
        if self._prearm_pose is None:
            self._prearm_pose = sample.position.copy()
        return hold_torque(self.config.hold, hold_pose=self._prearm_pose, q=sample.position, qd=sample.velocity,
                           gravity=self.model.gravity_torque(sample.position))

    def _publish_command(self, stamp_ns: int, torque: np.ndarray) -> None:
        self.last_torque = np.asarray(torque, dtype=float)
        self._last_cmd_ns = stamp_ns
        refill_effort_msg(self._cmd_msg, stamp_ns, self.last_torque)
        self._cmd_pub.publish(self._cmd_msg)

    # -- lockstep ----------------------------------------------------------------------------------
    def _answer_ready(self, now: float) -> None:
        """Answer the waiting /joint_states, oldest first, as far as their inputs are in (or timed out)."""
        while self.pending:
            js = self.pending[0]
            missing = self._missing(js.stamp_ns)
            waited = now - js.received
            if missing and waited < self.lockstep_timeout and len(self.pending) <= MAX_PENDING:
                return
            if missing:
                self.lockstep_timeouts += 1
                self.warn_throttled('lockstep', f'answered /joint_states t={js.stamp_ns / NS:.3f} s after '
                                                f'{waited * 1e3:.0f} ms without {", ".join(missing)}')
            self.pending.popleft()
            self._answer(js, now)

    def _missing(self, t_ns: int) -> list[str]:
        reqs = [self.requirements[INTERACTION]]
        mode = self._intended_mode()
        if mode is Mode.PASSIVE:
            reqs.append(self.requirements[TARGETS])
        elif mode is Mode.ACTIVE and self.emg_trigger:
            reqs.append(self.requirements[TRIGGERS])
        if self.auto_mode is not None and (self._first_js_ns is None or t_ns - self._first_js_ns < self.calibration_ns):
            # The calibration hold does not use targets or triggers: their first messages may predate our
            # subscription, so each is waited for (keeping its node in step) once its first has come.
            reqs = [r for r in reqs if r.name == INTERACTION or self.streams[r.name].latest is not None]
        absent = [r for r in reqs if not self._has_publisher(r.name)]
        reqs = [r for r in reqs if r not in absent]   # never wait for a node that is not there …
        stamps = {name: (s.latest.stamp_ns if s.latest else None) for name, s in self.streams.items()}
        missing = list(missing_inputs(t_ns, stamps, tuple(reqs)))
        if self.answered == 0:   # … except at the start, where it may not be discovered yet (lockstep_timeout)
            missing += [f'a publisher of {TOPIC[r.name].name}' for r in absent]
            if self._cmd_pub.get_subscription_count() < self.command_subscribers:
                missing.append(f'{self.command_subscribers} subscribers of {graph.JOINT_COMMANDS.name}')
        if self.controller is None and (self._has_publisher(DESCRIPTION) or self.answered == 0):
            missing.append(DESCRIPTION)
        return missing

    def _intended_mode(self) -> Mode:
        c = self.controller
        if c is not None and c.stopped:
            return Mode.HOLD
        if self.auto_mode is not None:
            return self.auto_mode
        return Mode.HOLD if c is None else c.modes.next_mode

    def _has_publisher(self, name: str) -> bool:
        received = self.streams[name].latest is not None if name in self.streams else False
        return received or self._present.get(name, False)

    def _refresh_presence(self) -> None:
        for name in (JOINT_STATES, INTERACTION, TARGETS, TRIGGERS, DESCRIPTION):
            self._present[name] = self.count_publishers(TOPIC[name].name) > 0

    # -- watchdog, modes, commands -------------------------------------------------------------------
    def _on_watchdog(self) -> None:
        now = time.monotonic()
        self._refresh_presence()
        self._check_joint_state_age(now)
        if self.lockstep:
            self._answer_ready(now)

    def _check_joint_state_age(self, now: float) -> None:
        """Latch the core's stop when /joint_states went stale or lost its publisher."""
        c, js = self.controller, self.joint_state
        if js is None or not self._armed_ready() or c.stopped or self.answered == 0:
            # (Before the first answer nothing is controlled yet — the robot is on its brakes — and the
            # nodes are busy building their models from the URDF: seen, a 59 ms silence latched a stop
            # before the loop had started. The first answer itself needs fresh inputs.)
            return
        age = 0.0 if self.pending else now - js.received   # lockstep: the plant is waiting for us
        present = self._present[JOINT_STATES]
        if age <= self.js_timeout and present:
            return
        if self._drain_joint_states():   # our own backlog, not a silent robot: those were answered now
            return
        try:
            out = c.step(self._inputs(js, now, js_age=age, dt=defaults.CONTROL_PERIOD, present=present))
        except InvalidInput:
            return
        self._note_transitions(out)

    def _drain_joint_states(self) -> bool:
        """Handle the /joint_states DDS delivered but the executor has not handed over yet (a busy process
        must not take its own backlog for a dead robot); True if there were any. Uses the take call
        rclpy's executors and wait_for_message use; an executor finding the queue empty skips it."""
        sub, took = self._subs[JOINT_STATES], 0
        while took < 2 * TOPIC[JOINT_STATES].qos.depth:
            with sub.handle:
                info = sub.handle.take_message(sub.msg_type, sub.raw)
            if info is None:
                break
            self._on_joint_states(info[0])
            took += 1
        if took:
            self.warn_throttled('backlog', f'watchdog found {took} /joint_states waiting: the controller is late '
                                           '(CPU starved?)', 5.0)
        return took > 0

    def _maybe_start_mode(self, t_ns: int, now: float) -> None:
        """The switch from the start-up HOLD to ``mode`` once calibration is over and its input is in."""
        if self.auto_mode is None or self.controller.stopped or t_ns - self._first_js_ns < self.calibration_ns:
            return
        if self._mode_problem(self.auto_mode, now) is None:
            self.controller.request_mode(self.auto_mode)
            self.get_logger().info(f'calibration window over: switching to {self.auto_mode.value} mode')
            self.auto_mode = None

    def _mode_problem(self, mode: Mode, now: float) -> str | None:
        """Why ``mode`` cannot be entered now (None: it can)."""
        c = self.controller
        if c is None:
            return 'not armed (no /robot_description yet)'
        if c.stopped:
            return f'protective stop latched ({c.latch.violation}); rearm first'
        t = self.joint_state.stamp_ns if self.joint_state is not None else 0
        limits = self.config.safety
        if mode is Mode.PASSIVE and not self._age(self._pick(TARGETS, t), t, now) <= limits.max_age_targets:
            return f'no fresh {graph.ROBOT_JOINT_TARGETS.name} (passive mode tracks them)'
        if mode is Mode.ACTIVE and self.emg_trigger and \
                not self._age(self._pick(TRIGGERS, t), t, now) <= limits.max_age_triggers:
            return f'no fresh {graph.EMG_TRIGGER.name} (active mode is gated by it)'
        return None

    def _switch(self, mode: Mode) -> str | None:
        """Request ``mode``; returns the refusal reason (also logged and shown on status) or None."""
        problem = self._mode_problem(mode, time.monotonic())
        if problem is not None:
            self.note = f'mode {mode.value} refused: {problem}'
            self.get_logger().warning(self.note)
            return problem
        self.auto_mode = None
        self.controller.request_mode(mode)
        self.note = f'mode {mode.value} requested'
        return None

    def _on_command(self, msg) -> None:
        try:
            word, arg = parse_controller_command(msg.data)
            if word == 'mode' and arg not in ('passive', 'active'):
                raise InvalidInput('controller command', msg.data, "mode must be 'passive' or 'active'")
        except InvalidInput as exc:
            self._reject(COMMAND, exc)
            self.note = f'command refused: {exc}'
            self._update_status(force=True)
            return
        self.get_logger().info(f'command: {msg.data}')
        if word == 'rearm':
            self._rearm()
        elif word == 'stop':
            self._operator_stop()
        else:
            if self._switch(Mode.HOLD if word == 'hold' else Mode(arg)) is not None:
                self.rejected[COMMAND] += 1
        self._update_status(force=True)

    def _rearm(self) -> None:
        c, js = self.controller, self.joint_state
        if c is None or not c.stopped:
            self.note = 'rearm: not stopped, nothing to re-arm'
            return
        if js is None:
            self.note = f're-arm refused: no {graph.JOINT_STATES.name} received'
            self.get_logger().warning(self.note)
            return
        now = time.monotonic()
        present = self.count_publishers(graph.JOINT_STATES.name) > 0
        try:
            c.rearm(self._inputs(js, now, js_age=0.0 if self.pending else now - js.received,
                                 dt=defaults.CONTROL_PERIOD, present=present))
        except (RearmRefused, InvalidInput) as exc:
            self.note = str(exc) if isinstance(exc, RearmRefused) else f're-arm refused: {exc}'
            self.get_logger().warning(self.note)
            return
        self._last_step_ns = js.stamp_ns
        self.note = "re-armed: holding the current pose until 'mode passive|active'"
        self.get_logger().info(self.note)
        self._note_transitions()

    def _operator_stop(self) -> None:
        if self.controller is None:
            self.note = 'stop: not armed (no /robot_description yet), the robot gets no feedback torque anyway'
            return
        self.controller.stop('operator command on /controller/command')
        self.note = ''
        self._note_transitions()

    def _check_mode_change(self, params) -> SetParametersResult:
        for p in params:
            if p.name == 'mode' and p.value in ('passive', 'active'):
                problem = self._mode_problem(Mode(p.value), time.monotonic())
                if problem is not None:
                    return SetParametersResult(successful=False, reason=f'mode = {p.value!r}: {problem}')
        return SetParametersResult(successful=True)

    def _apply_mode_change(self, params) -> None:
        for p in params:
            if p.name == 'mode':
                self._switch(Mode(p.value))
                self._update_status(force=True)

    # -- status and logs -----------------------------------------------------------------------------
    def _note_transitions(self, out: ControllerOutput | None = None) -> None:
        """Log every stop, re-arm and mode change once, and publish the status when it changed."""
        c = self.controller
        violation = c.latch.violation if c is not None else None
        if violation is not None and violation is not self._logged_stop:
            self.get_logger().error(f'PROTECTIVE STOP: {violation}')
            self.auto_mode = None   # after a stop the operator chooses the mode again
        self._logged_stop = violation
        mode = out.mode if out is not None else (c.mode if c is not None else Mode.HOLD)
        if mode is not self._logged_mode:
            self.get_logger().info(f'mode: {self._logged_mode.value} → {mode.value}')
            self._logged_mode = mode
        self._update_status()

    def _status(self) -> tuple[int, str]:
        c = self.controller
        if c is not None and c.stopped:
            return ERROR, f'protective stop: {c.latch.violation}' + (f' — {self.note}' if self.note else '')
        waiting = [TOPIC[n].name for n, missing in ((DESCRIPTION, c is None), (JOINT_STATES, self.joint_state is None),
                                                    (INTERACTION, self.streams[INTERACTION].latest is None)) if missing]
        if waiting:
            return WARN, 'not armed: waiting for ' + ', '.join(waiting)
        if self.auto_mode is not None:
            return WARN, (f'calibrating: holding for {self.calibration_ns / NS:g} s of graph time, then '
                          f'{self.auto_mode.value} mode once its input is in')
        when, text = self._last_reject
        if time.monotonic() - when < REJECT_WARN_S:
            return WARN, text
        transition = ' (transition)' if c.modes.transitioning else ''
        return OK, f'running: {c.mode.value}{transition}' + (f' — {self.note}' if self.note else '')

    def _values(self) -> dict[str, str]:
        c = self.controller
        violation = c.latch.violation if c is not None else None
        values = {'mode': (c.mode if c is not None else Mode.HOLD).value,
                  'armed': 'true' if self._armed_ready() and not c.stopped else 'false',
                  'stop_reason': violation.reason.value if violation else '',
                  'stop_detail': str(violation.error) if violation else ''}
        for name in (JOINT_STATES, INTERACTION, TARGETS, TRIGGERS, COMMAND, DESCRIPTION):
            values[f'rejected_{name}'] = str(self.rejected[name])
        values['lockstep_timeouts'] = str(self.lockstep_timeouts)
        values['answered'] = str(self.answered)
        values['loop'] = 'running' if self.answered else 'waiting'   # armed answers sent (real time: the start)
        return values

    @staticmethod
    def _key(level: int, message: str, values: dict[str, str]) -> tuple:
        """What a status change is (a change publishes it): warnings' texts and the counters are not."""
        return (level, message if level != WARN else '', values['mode'], values['armed'], values['stop_reason'],
                values['loop'])

    def _update_status(self, force: bool = False) -> None:
        level, message = self._status()
        values = self._values()
        if force or self._key(level, message, values) != self._status_key:
            self._publish_status(level, message, values)

    def _publish_status(self, level: int | None = None, message: str = '', values: dict | None = None) -> None:
        if level is None:
            level, message = self._status()
            values = self._values()
        self._status_key = self._key(level, message, values)
        now = self.get_clock().now().nanoseconds / NS
        self._status_pub.publish(status_msg(now, name='controller', level=level, message=message, values=values))


def main(args: list[str] | None = None) -> int:
    argv = list(sys.argv if args is None else args)
    if help_requested(argv[1:]):
        print(usage('controller', __doc__, PARAMS))
        return 0
    # EventsExecutor through run_node's spin_once loop: 0.35 of a core at 500 Hz against 0.55 for
    # SingleThreadedExecutor (README: controller).
    return run_node(ControllerNode, argv, executor='events')


if __name__ == '__main__':
    sys.exit(main())
