"""circle_trajectory: the session's task — the desired human arm pose and wrist target, tick by tick.

Publishes at ``rate`` (100 Hz) from a timer on the node clock (sim time when use_sim_time is true, so
in lockstep it follows /clock): /human/arm_pose (geometry_msgs/PoseArray: shoulder, elbow, wrist [m]
in `world`; orientations identity = neutral wrist) and /task/target (geometry_msgs/PointStamped: the
wrist target [m]), both stamped with the tick's nominal time — a multiple of 1/rate, exact to the
nanosecond — and computed for that time, not for "now", so the values are the same on every run
(core.task_schedule). /task/status (std_msgs/String, latched) says 'waiting', 'running lap k/N' or
'done'.

Phases (nodes.md), timed from the node's first tick (its first /clock in sim time; in real time with
``wait_for_robot`` the first tick after /controller/status first said ``loop`` running — the robot's
loop starts then, and with it the controller's calibration window and the simulated patient's rest; timing the
task from /robot_description instead, a force driver that heard the simulator 2 s late made a lap
start 1.6 s before passive mode): the start pose is
held for ``calibration_seconds`` + 0.5 s, then ``laps`` laps of the task run, then the end pose is
held (and still published) with status 'done'.

Tasks: ``circle`` — the paper's circle (core.circle_task): ``diameter`` in the frontal plane,
``depth`` in front of the shoulder at its height (+ ``centre_offset``), ``period`` per lap at
cruise speed, a minimum-jerk speed ramp of ``ramp_time`` at start and stop, clockwise as the patient
sees it unless ``clockwise`` is false. ``reach`` — minimum-jerk point-to-point trials (the FEL
paper's PCST in 3-D, core.reach_task): out from shoulder + ``reach_start`` to shoulder + ``reach_end``
in period/2 and back in period/2, ``laps`` times. The elbow's swivel: ``elbow`` fixed_swivel (the same
swivel ``swivel`` at every pose, so every lap is identical) or minimum_movement (the paper's passive
mode; it drifts from lap to lap).

Every parameter is read-only (the task is fixed for a session) and checked at start: the whole path
must lie inside the patient's arm reach, else the node exits 2 naming the problem.
"""
from __future__ import annotations

import math
import sys

import numpy as np

from .. import config, convert, graph
from ..core import human_arm
from ..core.circle_task import CircleTask, ElbowStrategy, wrist_target
from ..core.errors import ConfigurationError, RehabRobotError
from ..core.reach_task import ReachTask
from ..core.reach_task import wrist_target as reach_wrist_target
from ..core.task_schedule import TaskStream
from .node_help import help_requested, usage
from .runtime import ParamSpec, RehabNode, run_node

NODE_NAME = 'circle_trajectory'
NS_PER_S = 1_000_000_000
#: In wall time the timer is started this long after a tick boundary [ns], so a late callback still
#: lands in its own 1/rate slot (in sim time the clock itself steps on the boundaries).
ALIGN_NS = 2_000_000


def _xyz(value) -> str | None:
    if len(value) != 3 or not all(isinstance(v, float) and math.isfinite(v) for v in value):
        return 'must be three finite numbers [m] (write them as floats, e.g. [0.0, 0.1, 0.0])'
    return None


def _tick_ns(rate: float) -> int:
    return round(NS_PER_S / rate)


def _whole_ns(rate) -> str | None:
    return None if abs(_tick_ns(rate) * rate - NS_PER_S) < 1e-3 else 'must divide 1 s into whole nanoseconds'


PARAMS = (
    ParamSpec(name='task', default='circle', choices=('circle', 'reach'), read_only=True,
              description='circle: the paper\'s circle drawing; reach: minimum-jerk point-to-point trials'),
    ParamSpec(name='patient_file', default='', read_only=True,
              description="patient profile YAML ('' = config/patient_default.yaml): arm lengths, shoulder"),
    ParamSpec(name='wait_for_robot', default=False, read_only=True,
              description='real time: the first tick waits for /controller/status to say loop = running (the '
                          'robot\'s loop has started), so the task is timed from the robot\'s start, not from this '
                          'node\'s'),
    ParamSpec(name='diameter', default=0.24, lo=0.01, hi=1.0, read_only=True, description='[m] circle diameter'),
    ParamSpec(name='depth', default=0.45, lo=0.05, hi=1.0, read_only=True,
              description='[m] circle centre in front of the shoulder (along +y), at shoulder height'),
    ParamSpec(name='centre_offset', default=[0.0, 0.0, 0.0], read_only=True, check=_xyz,
              description='[m] moves the circle centre from (shoulder + depth·y) by this (x, y, z)'),
    ParamSpec(name='period', default=8.0, lo=0.5, hi=600.0, read_only=True,
              description='[s] one lap: a circle at cruise speed, or one reach trial out and back'),
    ParamSpec(name='laps', default=1, lo=1, hi=1000, read_only=True, description='number of laps (trials)'),
    ParamSpec(name='ramp_time', default=2.0, lo=0.0, hi=600.0, read_only=True,
              description='[s] circle: minimum-jerk speed ramp at start and stop (≤ laps·period)'),
    ParamSpec(name='rate', default=100.0, lo=1.0, hi=1000.0, read_only=True, check=_whole_ns,
              description='[Hz] publish rate; stamps are multiples of 1/rate (the lockstep controller '
                          'expects 100)'),
    ParamSpec(name='clockwise', default=True, read_only=True,
              description='circle direction as the patient sees it'),
    ParamSpec(name='elbow', default='fixed_swivel', choices=('fixed_swivel', 'minimum_movement'), read_only=True,
              description='elbow redundancy: the same swivel at every pose, or minimum elbow movement'),
    ParamSpec(name='swivel', default=0.0, lo=-math.pi, hi=math.pi, read_only=True,
              description='[rad] elbow swivel about the shoulder-wrist axis at the first pose (0 = lowest)'),
    ParamSpec(name='reach_start', default=[0.0, 0.30, -0.15], read_only=True, check=_xyz,
              description='[m] reach: the start (and return) point of the wrist, from the shoulder'),
    ParamSpec(name='reach_end', default=[0.10, 0.45, 0.05], read_only=True, check=_xyz,
              description='[m] reach: the far point of the wrist, from the shoulder'),
    ParamSpec(name='calibration_seconds', default=2.0, lo=0.0, hi=600.0, read_only=True,
              description='[s] rest at the start (the same value in every node); the task starts 0.5 s after'),
)


def build_task(values: dict, shoulder) -> CircleTask | ReachTask:
    """The core task for parameter values and the patient's shoulder [m]."""
    if values['task'] == 'reach':
        return ReachTask(start_offset=tuple(values['reach_start']), end_offset=tuple(values['reach_end']),
                         period=values['period'], laps=values['laps'])
    centre = np.asarray(shoulder, float) + [0.0, values['depth'], 0.0] + np.asarray(values['centre_offset'])
    return CircleTask(diameter=values['diameter'], depth=values['depth'], centre=tuple(centre.tolist()),
                      period=values['period'], laps=values['laps'], ramp_time=values['ramp_time'],
                      clockwise=values['clockwise'], swivel=values['swivel'],
                      elbow=ElbowStrategy(values['elbow']))


def check_reach(task: CircleTask | ReachTask, arm: human_arm.HumanArm, samples: int = 1000) -> None:
    """Raise ConfigurationError unless the wrist path of one lap stays inside the arm's reach."""
    t = np.linspace(0.0, min(task.period, task.duration), samples)
    path = wrist_target(task, arm.shoulder, t)[0] if isinstance(task, CircleTask) else \
        reach_wrist_target(task, arm.shoulder, t)[0]
    for w in path:
        try:
            human_arm.elbow_circle(arm, w)
        except RehabRobotError as exc:
            raise ConfigurationError('task path', w.round(4).tolist(), f'not reachable by the patient: {exc}') from None


class CircleTrajectory(RehabNode):
    """Timer on the node clock → TaskStream.sample(tick) → /human/arm_pose, /task/target, /task/status."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        values = self.declare_params(PARAMS)
        arm = human_arm.HumanArm.from_patient(config.load_patient(values['patient_file'] or None))
        task = build_task(values, arm.shoulder)
        check_reach(task, arm)
        self._tick_ns = _tick_ns(values['rate'])
        self._new_stream = lambda: TaskStream(  # noqa: E731
            task, arm, hold=values['calibration_seconds'] + 0.5, tick_ns=self._tick_ns,
            elbow=ElbowStrategy(values['elbow']), swivel=values['swivel'])
        self._stream = self._new_stream()
        self._first: int | None = None     # absolute tick number (time // tick) of the first tick
        self._last: int | None = None
        self._status = ''
        self._pose_pub = self._publisher(graph.HUMAN_ARM_POSE)
        self._target_pub = self._publisher(graph.TASK_TARGET)
        self._status_pub = self._publisher(graph.TASK_STATUS)
        self._publish_status('waiting')
        self._timer = None
        if self.get_parameter('use_sim_time').value:
            self._timer = self.create_timer(self._tick_ns / NS_PER_S, self._on_tick)
        elif values['wait_for_robot']:
            spec = graph.CONTROLLER_STATUS
            self._robot_sub = self.create_subscription(spec.msg_class(), spec.name, self._on_controller_status,
                                                       spec.qos.to_rclpy())
        else:
            self._align()
        self.get_logger().info(f'{values["task"]}: {values["laps"]} lap(s) of {values["period"]} s after '
                               f'{self._stream.hold} s holding the start pose, at {values["rate"]} Hz')

    def _publisher(self, spec: graph.TopicSpec):
        return self.create_publisher(spec.msg_class(), spec.name, spec.qos.publisher())

    def _on_controller_status(self, msg) -> None:
        """The robot's control loop runs (the controller's first armed answer): start ticking, once."""
        if self._timer is not None:
            return
        try:
            loop = convert.status_from_msg(msg).values.get('loop')
        except RehabRobotError as exc:
            self.warn_throttled('status', f'{graph.CONTROLLER_STATUS.name} dropped: {exc}')
            return
        if loop == 'running':
            self.get_logger().info(f'robot loop running ({graph.CONTROLLER_STATUS.name}): the task starts')
            self._align()

    def _align(self) -> None:
        """Start the ticks on the next multiple of the tick period (plus ALIGN_NS)."""
        delay = (-self.get_clock().now().nanoseconds) % self._tick_ns + ALIGN_NS
        self._timer = self.create_timer(delay / NS_PER_S, self._start_aligned)

    def _start_aligned(self) -> None:
        self.destroy_timer(self._timer)
        self._timer = self.create_timer(self._tick_ns / NS_PER_S, self._on_tick)
        self._on_tick()

    def _on_tick(self) -> None:
        tick = self.get_clock().now().nanoseconds // self._tick_ns
        if self._last is not None and tick == self._last:
            return                          # the clock stood still: nothing new
        if self._last is not None and tick < self._last:
            self.get_logger().warning(f'clock stepped back {(self._last - tick) * self._tick_ns / NS_PER_S:.3f} s '
                                      '(a restarted simulation or replay?): the task starts again')
            self._first, self._stream = None, self._new_stream()
        if self._first is None:
            self._first = tick
            self.get_logger().info(f'first tick at t = {tick * self._tick_ns / NS_PER_S:.3f} s (node clock)')
        self._last = tick
        try:
            sample = self._stream.sample(tick - self._first)
        except RehabRobotError as exc:   # checked at start, so only if the core changes under us
            self.warn_throttled('sample', f'no pose for tick {tick}: {exc}')
            return
        stamp_ns = tick * self._tick_ns
        self._pose_pub.publish(convert.with_stamp_ns(
            convert.arm_pose_msg(0.0, sample.shoulder, sample.elbow, sample.wrist), stamp_ns))
        self._target_pub.publish(convert.with_stamp_ns(convert.point_msg(0.0, sample.wrist), stamp_ns))
        self._publish_status(sample.status.text())

    def _publish_status(self, text: str) -> None:
        if text != self._status:
            self._status = text
            self._status_pub.publish(convert.task_status_msg(text))
            self.get_logger().info(f'task: {text}')


def main(args: list[str] | None = None) -> int:
    if help_requested(sys.argv[1:] if args is None else args):
        print(usage(NODE_NAME, __doc__, PARAMS), end='')
        return 0
    return run_node(CircleTrajectory, args, executor='events')


if __name__ == '__main__':
    sys.exit(main())
