"""sim_hardware: the simulated exoskeleton and patient (core/plant.py) as the robot's ROS 2 hardware.

Publishes (names, types and QoS from graph.py): /joint_states and /force/raw every control tick (2 ms
at the default joint_state_rate of 500 Hz; effort = the torque the motors apply at the stamp, after
saturation), /emg/raw in blocks of ``emg_block`` samples at 2 kHz (10 ms), /sim/human_pose (the true
arm, for metrics) every 10 ms, /robot_description once (latched: the URDF the plant is built from,
generated for the patient), and /clock every 10 ms of sim time in lockstep. Subscribes
/joint_commands (9 named efforts; a bad one is dropped with a throttled warning and never applied)
and /human/arm_pose (what the screen shows the patient: a ``following`` patient pulls their elbow
and wrist toward it once ``calibration_seconds`` of rest are over).

One control tick of n plant steps (n = 1000 Hz / joint_state_rate): the first step runs with the
torque already in force and returns the sensors latched at the tick's start t — published, stamped
t; the other n − 1 steps run with the command answering that sample. A command thus acts 1 ms after
the state it answers: the one-cycle delay of a real 1 kHz drive.

Clocks (``clock_mode``):

* realtime — a 2 ms timer on the steady clock runs the ticks due (core/tick_schedule.py: late calls
  catch up in a burst and count as overruns; a backlog over 50 ms is dropped, stamps jump with it).
  Stamps: the node clock at start + sim time. The newest valid command is applied until it is older
  than ``command_timeout`` (wall), then zero torque with the fail-safe brakes on (as before the first
  command): the robot holds where it is instead of dropping its column onto the patient. With
  ``hold_until_command`` (the session sets it) the plant holds at t = 0 until the first command, tick 0
  repeated every 10 ms, so the loop starts closed, as in lockstep.
* lockstep — stamps are sim time from 0. Each tick publishes /clock (on 10 ms multiples) and its
  messages, then waits for the /joint_commands stamped with that /joint_states stamp, then finishes
  the tick. No such command within ``command_timeout`` (wall): zero torque and a warning. Until the
  very first command arrives the simulation holds at t = 0, republishing its first messages, so a run
  does not depend on how long the rest of the graph takes to start. A following patient past
  calibration also waits for the /human/arm_pose of the latest 10 ms multiple ≤ t (core/lockstep.py)
  while that topic has a publisher. Same seed + same answers → bit-identical messages.
"""
from __future__ import annotations

import json
import sys
import time
from collections import deque
from dataclasses import dataclass

import numpy as np
from rclpy.clock import Clock, ClockType

from .. import graph
from ..config import geometry_for_patient, load_emg_muscles, load_patient
from ..convert import (SampleBlock, arm_pose_from_msg, arm_pose_msg, block_msg, clock_msg, joint_command_from_msg,
                       joint_state_msg, refill_block_msg, refill_joint_state_msg, robot_description_msg,
                       stamp_to_ns, with_stamp_ns)
from ..core.errors import ConfigurationError, InvalidInput
from ..core.lockstep import InputRequirement, missing_inputs
from ..core.loop_timing import LoopTiming
from ..core.patient import Intent, PatientParams
from ..core.plant import EmgParams, Plant, PlantParams
from ..core.tick_schedule import TickSchedule
from .node_help import help_requested, usage
from .runtime import ParamSpec, RehabNode, run_node

NODE_NAME = 'sim_hardware'
#: Real time: the log line at close with the loop's timing as this robot saw it (core.loop_timing), then JSON.
LOOP_TIMING_PREFIX = 'loop timing: '
STEP_NS = 1_000_000                 # the plant's 1 kHz step [ns]
SIM_PERIOD_NS = 10_000_000          # /clock and /sim/human_pose every 10 ms of sim time
TARGET_INPUT = InputRequirement(name='arm_pose', period_ns=10_000_000)   # circle_trajectory, 100 Hz
MAX_BACKLOG_NS = 50_000_000         # realtime: a longer backlog is dropped, not run in a burst
#: Real time, before the first command: how often tick 0's messages are repeated [ns].
HOLD_REPEAT_NS = 10_000_000
ZERO = np.zeros(9)
SAMPLES_PER_STEP = EmgParams().samples_per_step


def _rate_problem(rate: int) -> str | None:
    if 1000 % rate or SIM_PERIOD_NS % (1_000_000_000 // rate):
        return 'must split 10 ms into whole ticks of whole 1 ms steps: 100, 200, 500 or 1000 Hz'
    return None


def _strength_problem(value: float) -> str | None:
    return None if value == -1.0 or 0.0 <= value <= 1.0 else 'must be -1 (from the profile) or within [0, 1]'


def _emg_block_problem(n: int) -> str | None:
    return None if n % SAMPLES_PER_STEP == 0 else f'must be a multiple of {SAMPLES_PER_STEP} (samples per 1 ms step)'


PARAMS = (
    ParamSpec(name='clock_mode', default='realtime', choices=('realtime', 'lockstep'), read_only=True,
              description='realtime: 1 kHz against the steady clock; lockstep: sim time on /clock, each tick '
                          'waits for its command'),
    ParamSpec(name='seed', default=0, lo=0, hi=2**31 - 1, read_only=True,
              description='seed of every random number (sensor noise, EMG, tremor phase)'),
    ParamSpec(name='patient_file', default='', read_only=True,
              description="patient profile YAML; '' = config/patient_default.yaml"),
    ParamSpec(name='intent', default=Intent.FOLLOWING.value, choices=tuple(i.value for i in Intent),
              read_only=True, description="the simulated patient's intent after calibration"),
    ParamSpec(name='strength', default=-1.0, lo=-1.0, hi=1.0, read_only=True, check=_strength_problem,
              description='[0, 1] voluntary strength; -1 = the profile\'s'),
    ParamSpec(name='calibration_seconds', default=2.0, lo=0.0, hi=600.0, read_only=True,
              description='[s] rest at the start (patient relaxed) for the EMG and force calibration'),
    ParamSpec(name='command_timeout', default=0.5, lo=0.01, hi=10.0, read_only=True,
              description='[s, wall] no (matching) /joint_commands for this long → zero torque'),
    ParamSpec(name='hold_until_command', default=False, read_only=True,
              description='realtime: hold at t = 0 (tick 0 repeated every 10 ms, plant still, brakes on) until '
                          'the first /joint_commands, as lockstep always does; false: run from the start'),
    ParamSpec(name='joint_state_rate', default=500, lo=100, hi=1000, read_only=True, check=_rate_problem,
              description='[Hz] /joint_states and /force/raw rate, the control tick'),
    ParamSpec(name='emg_block', default=20, lo=SAMPLES_PER_STEP, hi=200, read_only=True, check=_emg_block_problem,
              description='[samples] per /emg/raw block (2 kHz sampling; 20 = every 10 ms)'),
)


@dataclass(frozen=True, kw_only=True)
class SimSettings:
    """The node's parameters, typed."""
    lockstep: bool
    seed: int
    patient_file: str
    intent: Intent
    strength: float | None          # None: from the profile
    calibration_ns: int
    command_timeout: float          # [s]
    hold_until_command: bool
    steps_per_tick: int
    emg_block_steps: int

    @classmethod
    def from_params(cls, p: dict) -> 'SimSettings':
        return cls(lockstep=p['clock_mode'] == 'lockstep', seed=p['seed'], patient_file=p['patient_file'],
                   intent=Intent(p['intent']), strength=None if p['strength'] == -1.0 else p['strength'],
                   calibration_ns=round(p['calibration_seconds'] * 1e9), command_timeout=p['command_timeout'],
                   hold_until_command=p['hold_until_command'], steps_per_tick=1000 // p['joint_state_rate'],
                   emg_block_steps=p['emg_block'] // SAMPLES_PER_STEP)

    @property
    def tick_ns(self) -> int:
        return self.steps_per_tick * STEP_NS


def build_plant(s: SimSettings) -> Plant:
    """The plant for the settings: the patient's profile, the robot adjusted to them, their intent."""
    profile = load_patient(s.patient_file or None)
    overrides = {} if s.strength is None else {'strength': s.strength}
    params = PlantParams(patient=PatientParams.from_profile(profile, s.intent, **overrides),
                         emg=EmgParams(block_steps=s.emg_block_steps), seed=s.seed)
    plant = Plant(geometry_for_patient(profile), profile, load_emg_muscles(), params)
    sensors = tuple(spec.name for spec in plant.params.force_sensors)
    if sensors != graph.FORCE_SENSORS:
        raise ConfigurationError('force_sensors', sensors, f'the contract names {graph.FORCE_SENSORS}')
    return plant


class SimHardware(RehabNode):
    """Plant + patient behind the contract topics (module docstring)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.s = s = SimSettings.from_params(self.declare_params(PARAMS))
        self._plant = build_plant(s)
        self._plant.brakes_engaged = True   # held by its brakes until the controller commands it
        self._follow = s.intent is Intent.FOLLOWING
        qos = {t.name: t.qos.publisher() for t in graph.TOPICS}
        pub = lambda t: self.create_publisher(t.msg_class(), t.name, qos[t.name])  # noqa: E731
        self._pub_js, self._pub_force = pub(graph.JOINT_STATES), pub(graph.FORCE_RAW)
        self._pub_emg, self._pub_pose = pub(graph.EMG_RAW), pub(graph.SIM_HUMAN_POSE)
        self._pub_clock = pub(graph.CLOCK) if s.lockstep else None
        self._pub_description = pub(graph.ROBOT_DESCRIPTION)
        self._pub_description.publish(robot_description_msg(self._plant.robot_description))
        # Its own clock, not use_sim_time: lockstep is its setting.
        reader = lambda t: t.qos.reader(lockstep=s.lockstep)  # noqa: E731
        self.create_subscription(graph.JOINT_COMMANDS.msg_class(), graph.JOINT_COMMANDS.name, self._on_command,
                                 reader(graph.JOINT_COMMANDS))
        self.create_subscription(graph.HUMAN_ARM_POSE.msg_class(), graph.HUMAN_ARM_POSE.name, self._on_arm_pose,
                                 reader(graph.HUMAN_ARM_POSE))
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._tick = 0                      # index of the tick in progress
        self._applied = ZERO                # torque of the tick's first step
        self._targets: deque = deque(maxlen=32)   # (stamp ns, elbow, wrist) from /human/arm_pose
        self._target_stamp: int | None = None     # stamp of the target the patient has now
        self._stats = dict(ticks=0, rejected=0, no_command_ticks=0, held_repeats=0)
        # realtime
        self._command: np.ndarray | None = None
        self._command_at = -np.inf          # time.monotonic() of its arrival
        self._command_stamp: int | None = None
        self._commands_stale = True
        self._last_stamp = 0                # newest /joint_states stamp [ns]
        # lockstep
        self._awaiting: int | None = None   # the /joint_states stamp a command must carry
        self._pending: np.ndarray | None = None
        self._published_at = 0.0
        self._started = False               # a first command has come
        self._first: list = []              # (publisher, msg) of tick 0, republished while holding
        self._js_msg = self._force_msg = None   # the refilled /joint_states and /force/raw of ticks ≥ 1
        if s.lockstep:
            self._offset_ns = 0
            self._start_tick()
            period = max(0.005, min(0.05, s.command_timeout / 5))
            self.create_timer(period, self._on_watchdog, clock=steady)
        else:
            self._offset_ns = None          # node clock at the first tick
            self._schedule: TickSchedule | None = None
            self._timing = LoopTiming(period=s.tick_ns / 1e9)
            self.create_timer(s.tick_ns / 1e9, self._on_timer, clock=steady)
        self.get_logger().info(
            f'{"lockstep" if s.lockstep else "realtime"}: plant at 1 kHz, /joint_states every {s.tick_ns / 1e6:g} ms, '
            f'patient {self._plant.profile.name!r} {s.intent.value} '
            f'(strength {self._plant.params.patient.strength:g}), seed {s.seed}')

    # --- one control tick ------------------------------------------------------------------------
    def _start_tick(self) -> None:
        """First step of tick ``self._tick`` under the torque in force; publish the sample of its start."""
        t_ns = self._tick * self.s.tick_ns
        sample = self._plant.step(self._applied)
        stamp = self._offset_ns + t_ns
        sent = []
        if t_ns % SIM_PERIOD_NS == 0:
            if self._pub_clock is not None:
                sent.append((self._pub_clock, clock_msg(stamp / 1e9)))
            sent.append((self._pub_pose, with_stamp_ns(
                arm_pose_msg(0.0, sample.shoulder, sample.elbow, sample.wrist), stamp)))
        effort = self._plant.robot.saturate(self._applied)
        if self._tick == 0 or self._js_msg is None:   # tick 0's messages are kept (repeated while holding)
            js = with_stamp_ns(joint_state_msg(0.0, position=sample.q, velocity=sample.v, effort=effort), stamp)
            force = block_msg(SampleBlock(t0_ns=stamp, dt_ns=self.s.tick_ns, channels=graph.FORCE_SENSORS,
                                          data=sample.bridge[None, :]))
            if self._tick > 0:
                self._js_msg, self._force_msg = js, force
        else:   # one message each, refilled: cheaper at 500 Hz (publish serialises at once)
            js, force = self._js_msg, self._force_msg
            refill_joint_state_msg(js, stamp, position=sample.q, velocity=sample.v, effort=effort)
            refill_block_msg(force, stamp, sample.bridge[None, :])
        sent.append((self._pub_js, js))
        sent.append((self._pub_force, force))
        for publisher, msg in sent:
            publisher.publish(msg)
        self._publish_emg(sample, t_ns)
        self._last_stamp = stamp
        if not self.s.lockstep:
            self._timing.state_published(stamp, time.monotonic())
        if self._tick == 0:
            self._first = sent
        self._awaiting, self._published_at = stamp, time.monotonic()

    def _finish_tick(self, torque: np.ndarray) -> None:
        """The tick's other steps under ``torque`` (the command answering its sample)."""
        t_ns = self._tick * self.s.tick_ns
        self._update_target(t_ns)
        # No command (none yet, or they stopped): zero torque and the fail-safe brakes on.
        self._plant.brakes_engaged = torque is ZERO
        for k in range(1, self.s.steps_per_tick):
            self._publish_emg(self._plant.step(torque), t_ns + k * STEP_NS)
        self._applied = torque
        self._tick += 1
        self._stats['ticks'] += 1
        self._stats['no_command_ticks'] += torque is ZERO

    def _publish_emg(self, sample, t_ns: int) -> None:
        if sample.emg.shape[0]:
            t0 = self._offset_ns + t_ns - (self.s.emg_block_steps - 1) * STEP_NS
            self._pub_emg.publish(block_msg(SampleBlock(
                t0_ns=t0, dt_ns=STEP_NS // SAMPLES_PER_STEP, channels=self._plant.channels, data=sample.emg)))

    def _update_target(self, t_ns: int) -> None:
        """Hand the patient the newest target shown by t (lockstep: stamped ≤ t); none during the rest."""
        if not self._follow or t_ns < self.s.calibration_ns or not self._targets:
            return
        limit = self._offset_ns + t_ns if self.s.lockstep else None
        for stamp, elbow, wrist in reversed(self._targets):
            if limit is None or stamp <= limit:
                if stamp != self._target_stamp:
                    self._plant.set_patient_target(elbow, wrist)
                    self._target_stamp = stamp
                return

    # --- realtime ----------------------------------------------------------------------------------
    def _on_timer(self) -> None:
        now = time.monotonic_ns()
        if self._schedule is None:
            if self.s.hold_until_command:
                if not self._hold_realtime_start(now):
                    return
            else:
                self._start_schedule(now, self.get_clock().now().nanoseconds)
        due = self._schedule.due(now)
        if due.skipped:
            self._offset_ns += due.skipped * self.s.tick_ns
            self.warn_throttled('backlog', f'{due.skipped * self.s.tick_ns / 1e6:g} ms behind the wall clock: '
                                           'dropped that much sim time (machine overloaded?)', 5.0)
        torque = self._realtime_command()
        for _ in range(due.ticks):
            self._start_tick()
            self._finish_tick(torque)

    def _hold_realtime_start(self, now: int) -> bool:
        """Real time with ``hold_until_command``, before the first command: tick 0 is published and held
        (its messages repeated every 10 ms) — the plant does not run, brakes on, the patient's arm still —
        until a command answers it; then the clock starts (True). A robot's drives start with their
        controller: a plant running for seconds on its brakes while the graph starts up would stretch
        the straps under the arm and jerk at the release."""
        if not self._first:
            self._offset_ns = self.get_clock().now().nanoseconds
            self._start_tick()
            self._repeated_at = now
            return False
        if self._command is None:
            if now - self._repeated_at >= HOLD_REPEAT_NS:
                self._repeat_first()
                self._repeated_at = now
            return False
        self._finish_tick(self._realtime_command())
        # stamps go on from the wall clock now (tick 1 is due one period from now)
        self._start_schedule(now, self.get_clock().now().nanoseconds - (self._tick - 1) * self.s.tick_ns)
        return True

    def _start_schedule(self, now: int, offset_ns: int) -> None:
        """Real time: ticks from steady time ``now`` [ns], stamped ``offset_ns`` + sim time."""
        self._offset_ns = offset_ns
        self._schedule = TickSchedule(self.s.tick_ns, now, max_burst=max(1, MAX_BACKLOG_NS // self.s.tick_ns))

    def _repeat_first(self) -> None:
        """Publish tick 0's messages again (holding at t = 0 until the first command)."""
        for publisher, msg in self._first:
            publisher.publish(msg)
        self._stats['held_repeats'] += 1

    def _realtime_command(self) -> np.ndarray:
        if self._command is not None and time.monotonic() - self._command_at <= self.s.command_timeout:
            if self._commands_stale:
                self.get_logger().info('/joint_commands coming in: applying them')
                self._commands_stale = False
            return self._command
        if not self._commands_stale:
            self.get_logger().warning(f'no /joint_commands for {self.s.command_timeout:g} s: zero torque')
            self._commands_stale = True
        return ZERO

    def _check_realtime_stamp(self, stamp: int) -> None:
        timeout_ns = round(self.s.command_timeout * 1e9)
        if stamp > self._last_stamp:
            raise InvalidInput('header.stamp [ns]', stamp, f'is later than the newest /joint_states '
                                                           f'({self._last_stamp}): it answers no state of this robot')
        if self._last_stamp - stamp > timeout_ns:
            raise InvalidInput('header.stamp [ns]', stamp, f'is stale: it answers a /joint_states older than '
                                                           f'command_timeout ({self.s.command_timeout:g} s)')
        if self._command_stamp is not None and stamp < self._command_stamp:
            raise InvalidInput('header.stamp [ns]', stamp, f'is older than the previous command '
                                                           f'({self._command_stamp}): out of order')

    # --- lockstep ----------------------------------------------------------------------------------
    def _target_ready(self) -> bool:
        """Lockstep: the patient's target for this tick is in (or will not come)."""
        t_ns = self._tick * self.s.tick_ns
        if not self._follow or t_ns < self.s.calibration_ns or not self._targets:
            return True
        if not missing_inputs(t_ns, {TARGET_INPUT.name: self._targets[-1][0]}, (TARGET_INPUT,)):
            return True
        return self.count_publishers(graph.HUMAN_ARM_POSE.name) == 0

    def _try_advance(self) -> None:
        if self._pending is not None and self._target_ready():
            self._advance(self._pending)

    def _advance(self, torque: np.ndarray) -> None:
        self._pending = self._awaiting = None
        self._finish_tick(torque)
        self._start_tick()

    def _on_watchdog(self) -> None:
        if self._awaiting is None:
            return
        age = time.monotonic() - self._published_at
        if not self._started:   # hold at t = 0 until the graph answers; late joiners get the first messages
            self._repeat_first()
            return
        if age <= self.s.command_timeout:
            return
        if self._pending is None:
            self.warn_throttled('timeout', f'no /joint_commands stamped {self._awaiting} ns within '
                                           f'{self.s.command_timeout:g} s: stepping with zero torque')
            self._advance(ZERO)
        else:
            self.warn_throttled('target', f'no /human/arm_pose for t = {self._awaiting} ns within '
                                          f'{self.s.command_timeout:g} s: stepping with the newest target')
            self._advance(self._pending)

    # --- inputs ------------------------------------------------------------------------------------
    def _on_command(self, msg) -> None:
        try:
            effort = joint_command_from_msg(msg).effort
            stamp = stamp_to_ns(msg.header.stamp)
            if not self.s.lockstep:
                self._check_realtime_stamp(stamp)
        except InvalidInput as exc:
            self._stats['rejected'] += 1
            self.warn_throttled(f'command:{exc.why}', f'/joint_commands dropped, not applied: {exc}')
            return
        if not self.s.lockstep:
            self._command, self._command_at, self._command_stamp = effort, time.monotonic(), stamp
            self._timing.command_received(stamp, self._command_at)
            return
        if stamp != self._awaiting:
            if self._awaiting is not None and stamp > self._awaiting:
                self.warn_throttled('future', f'/joint_commands stamped {stamp} ns answers no published '
                                              f'/joint_states (waiting for {self._awaiting} ns): dropped')
            return   # an older stamp: a late or repeated answer to a state already stepped past
        self._started = True
        self._pending = effort
        self._try_advance()

    def _on_arm_pose(self, msg) -> None:
        try:
            pose = arm_pose_from_msg(msg)
            stamp = stamp_to_ns(msg.header.stamp)
            if self._targets and stamp <= self._targets[-1][0]:
                raise InvalidInput('header.stamp [ns]', stamp, f'is not after the previous pose '
                                                               f'({self._targets[-1][0]}): out of order')
        except InvalidInput as exc:
            self.warn_throttled(f'arm_pose:{exc.why}', f'/human/arm_pose dropped: {exc}')
            return
        self._targets.append((stamp, pose.elbow, pose.wrist))
        if self.s.lockstep:
            self._try_advance()

    def close(self) -> None:
        st = self._stats
        extra = ''
        if getattr(self, '_schedule', None) is not None:
            extra = f', {self._schedule.overruns} late timer calls, {self._schedule.skipped} ticks dropped'
        self.get_logger().info(f'stopped at t = {self._tick * self.s.tick_ns / 1e9:.3f} s: {st["ticks"]} ticks, '
                               f'{st["no_command_ticks"]} without a command (zero torque), '
                               f'{st["rejected"]} commands rejected{extra}; the first messages repeated '
                               f'{st["held_repeats"]} times while waiting for the first command')
        if not self.s.lockstep:
            self.get_logger().info(LOOP_TIMING_PREFIX + json.dumps(self._timing.summary(), sort_keys=True))


def main(args: list[str] | None = None) -> int:
    argv = sys.argv if args is None else args
    if help_requested(argv[1:]):
        print(usage(NODE_NAME, __doc__, PARAMS), end='')
        return 0
    return run_node(SimHardware, argv, executor='events')


if __name__ == '__main__':
    sys.exit(main())
