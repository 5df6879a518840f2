"""human_robot_ik: the desired human arm pose → the 9 robot joint targets (Tsai et al. eqs. 1-17, core.ik).

Subscribes /human/arm_pose (geometry_msgs/PoseArray: shoulder, elbow, wrist [m] in `world`), publishes
/robot/joint_targets (sensor_msgs/JointState, positions of joint1…joint9 [m, rad], header.stamp = the
pose's stamp, copied exactly). Each pose is solved with continuity: the planar branch and the
2π-equivalent of every revolute joint nearest the last published target.

The wrist pose's orientation is the hand's rotation from its neutral posture, in world axes:
identity = neutral wrist (joint8 = joint9 = 0). Otherwise it is split into wrist flexion about the
elbow axis and pronation about the hand's long axis (core.wrist_orientation); radial/ulnar deviation
beyond ``wrist_deviation_tolerance`` has no robot joint and is refused. The shoulder and elbow
orientations are ignored.

Checks, in order: 3 poses, finite coordinates and quaternion, frame_id 'world' or '' (no tf here),
stamp newer than the last accepted one (a stamp more than 1 s older is taken as a restarted
publisher: accepted, continuity reset, warned). Then the IK: a segment-length mismatch with the
patient, a singular pose (straight elbow, vertical upper arm), a pose out of the robot's reach or
joint limits. For any of these nothing is published (the controller keeps its last target — never a
NaN, never a clamped guess), a warning naming the problem is logged (throttled per kind, on a steady
clock) and the kind is counted; the counts are logged when the node stops.

Parameters (config/human_robot_ik.yaml): patient_file (read-only; '' = config/patient_default.yaml;
the robot geometry is config.geometry_for_patient of it); length_tolerance [m],
min_elbow_flexion [rad], vertical_cone [rad], planar_reach_margin [m], planar_branch
(elbow_out|elbow_in), wrist_deviation_tolerance [rad], warn_period [s] — all but patient_file may
be changed while running (validated; the solver is rebuilt, continuity kept).
"""
from __future__ import annotations

import math
import sys
from collections import Counter

from .. import config, convert, graph
from ..core.errors import InvalidInput, UnreachablePose
from ..core.ik import IkOptions, IkSolver, PlanarBranch, SegmentLengthMismatch
from ..core.wrist_orientation import wrist_angles
from .node_help import help_requested, usage
from .runtime import ParamSpec, RehabNode, run_node

NODE_NAME = 'human_robot_ik'
#: A stamp this much [ns] older than the last one means the pose publisher restarted (new stream).
RESTART_JUMP_NS = 1_000_000_000
ACCEPTED_FRAMES = (graph.WORLD_FRAME, '')


def _positive(value) -> str | None:
    return None if value > 0.0 else 'must be > 0'


PARAMS = (
    ParamSpec(name='patient_file', default='', read_only=True,
              description="patient profile YAML ('' = config/patient_default.yaml): segment lengths, "
                          'shoulder; the robot is set to this patient (geometry_for_patient)'),
    ParamSpec(name='length_tolerance', default=0.01, lo=0.0, hi=0.1, check=_positive,
              description='[m] allowed disagreement of |E−S|, |W−E| with the patient\'s segment lengths'),
    ParamSpec(name='min_elbow_flexion', default=math.radians(5.0), lo=0.0, hi=math.pi / 2, check=_positive,
              description='[rad] straighter elbows are refused (the elbow axis of eq. 1 vanishes)'),
    ParamSpec(name='vertical_cone', default=math.radians(3.0), lo=0.0, hi=math.pi / 2, check=_positive,
              description='[rad] an upper arm closer than this to the vertical is refused (heading undefined)'),
    ParamSpec(name='planar_reach_margin', default=0.001, lo=0.0, hi=0.1, check=_positive,
              description='[m] the robot shoulder must stay this far inside the reach of links a2, a3'),
    ParamSpec(name='planar_branch', default='elbow_out', choices=('elbow_out', 'elbow_in'),
              description='planar-link branch without a previous solution (tracking keeps the current one)'),
    ParamSpec(name='wrist_deviation_tolerance', default=math.radians(1.0), lo=0.0, hi=math.pi / 2,
              description='[rad] largest radial/ulnar hand deviation accepted (the robot wrist has no '
                          'joint for it)'),
    ParamSpec(name='warn_period', default=1.0, lo=0.0, hi=60.0,
              description='[s] at most one warning per kind of rejected pose in this time (steady clock)'),
)
SOLVER_PARAMS = ('length_tolerance', 'min_elbow_flexion', 'vertical_cone', 'planar_reach_margin', 'planar_branch')


def ik_options(values: dict) -> IkOptions:
    """The core IkOptions for parameter values."""
    return IkOptions(min_elbow_flexion=values['min_elbow_flexion'], vertical_cone=values['vertical_cone'],
                     length_tolerance=values['length_tolerance'],
                     planar_reach_margin=values['planar_reach_margin'],
                     planar_branch=PlanarBranch[values['planar_branch'].upper()])


class StaleStamp(InvalidInput):
    """A pose not newer than the last accepted one."""


class HumanRobotIk(RehabNode):
    """/human/arm_pose → IkSolver.solve (with continuity) → /robot/joint_targets."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._values = self.declare_params(PARAMS)
        self._patient = config.load_patient(self._values['patient_file'] or None)
        self._geometry = config.geometry_for_patient(self._patient)
        self._solver = IkSolver.for_patient(self._geometry, self._patient, ik_options(self._values))
        self._previous: tuple[float, ...] | None = None
        self._last_ns: int | None = None
        self.counts: Counter[str] = Counter()
        self.add_post_set_parameters_callback(self._apply_change)
        self._pub = self.create_publisher(graph.ROBOT_JOINT_TARGETS.msg_class(), graph.ROBOT_JOINT_TARGETS.name,
                                          graph.ROBOT_JOINT_TARGETS.qos.publisher())
        self.create_subscription(graph.HUMAN_ARM_POSE.msg_class(), graph.HUMAN_ARM_POSE.name, self._on_pose,
                                 self.reader_qos(graph.HUMAN_ARM_POSE))
        self.get_logger().info(
            f'patient {self._patient.name!r} (upper arm {self._patient.upper_arm_length} m, forearm '
            f'{self._patient.forearm_length} m), robot d6 {self._geometry.d6} m, a7 {self._geometry.a7} m')

    def _on_pose(self, msg) -> None:
        self.counts['received'] += 1
        try:
            q, stamp_ns = self._solve(msg)
            out = convert.with_stamp_ns(convert.joint_state_msg(0.0, position=q), stamp_ns)  # checks finiteness
        except SegmentLengthMismatch as exc:
            return self._reject('segment_length', msg, exc)
        except StaleStamp as exc:
            return self._reject('stale_stamp', msg, exc)
        except InvalidInput as exc:
            return self._reject('invalid', msg, exc)
        except UnreachablePose as exc:
            return self._reject('unreachable', msg, exc)
        self._previous = q
        self._pub.publish(out)
        self.counts['published'] += 1

    def _solve(self, msg) -> tuple[tuple[float, ...], int]:
        """(joint targets, stamp [ns]) for one message; raises the typed errors of the checks and the IK."""
        if msg.header.frame_id not in ACCEPTED_FRAMES:
            raise InvalidInput('arm_pose.header.frame_id', msg.header.frame_id, "must be 'world' or '' (no tf here)")
        pose = convert.arm_pose_from_msg(msg, frame_id=None)
        quaternion = convert.wrist_orientation_from_msg(msg)
        stamp_ns = self._check_stamp(convert.stamp_to_ns(msg.header.stamp))
        wrist = wrist_angles(pose.shoulder, pose.elbow, pose.wrist, quaternion,
                             self._values['wrist_deviation_tolerance'])
        q = self._solver.solve(pose.shoulder, pose.elbow, pose.wrist, self._previous,
                               wrist.wrist_flexion, wrist.pronation)
        return q, stamp_ns

    def _check_stamp(self, ns: int) -> int:
        last = self._last_ns
        if last is not None and ns <= last:
            if last - ns <= RESTART_JUMP_NS:
                raise StaleStamp('arm_pose.header.stamp [ns]', ns, f'not newer than the last pose ({last} ns)')
            self.get_logger().warning(f'/human/arm_pose stamp jumped back {(last - ns) / 1e9:.3f} s: '
                                      'publisher restarted? New stream, continuity reset')
            self._previous = None
        self._last_ns = ns
        return ns

    def _reject(self, kind: str, msg, exc: Exception) -> None:
        self.counts[kind] += 1
        stamp = f'{msg.header.stamp.sec}.{msg.header.stamp.nanosec:09d}'
        self.warn_throttled(kind, f'/human/arm_pose at {stamp}: no joint target ({kind.replace("_", " ")}, '
                                  f'{self.counts[kind]} so far): {exc}', self._values['warn_period'])

    def _apply_change(self, params) -> None:
        for p in params:
            if p.name in self._values:
                self._values[p.name] = float(p.value) if isinstance(self._values[p.name], float) else p.value
        if any(p.name in SOLVER_PARAMS for p in params):
            self._solver = IkSolver.for_patient(self._geometry, self._patient, ik_options(self._values))
            self.get_logger().info('IK options changed: ' + ', '.join(f'{p.name}={p.value!r}' for p in params))

    def close(self) -> None:
        counts = ', '.join(f'{k} {v}' for k, v in sorted(self.counts.items()))
        self.get_logger().info(f'poses: {counts or "none"}')


def main(args: list[str] | None = None) -> int:
    if help_requested(sys.argv[1:] if args is None else args):
        print(usage(NODE_NAME, __doc__, PARAMS), end='')
        return 0
    return run_node(HumanRobotIk, args, executor='events')


if __name__ == '__main__':
    sys.exit(main())
