"""A stand-in for sim_hardware (and the force driver, IK and EMG nodes) in the controller's process tests.

A robot standing still at ``pose``: /robot_description (latched, urdf/exo9.urdf), and from a wall
timer /joint_states + /force/interaction_torque (effort ``tau``) with the same stamp every
``period``, plus /robot/joint_targets (= pose) and /emg/trigger (nothing triggered) at 100 Hz when
enabled. A separate process, so a test can SIGKILL it.
"""
import sys

import numpy as np

from rehab_robot import convert, graph
from rehab_robot.config import urdf_path
from rehab_robot.core.control_defaults import MOVEMENT_GATES
from rehab_robot.nodes.runtime import ParamSpec, RehabNode, run_node

POSE = [1.10, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0]
MOVEMENTS = tuple(sorted(MOVEMENT_GATES))
PARAMS = (
    ParamSpec(name='pose', default=POSE, description='[m | rad] the joint positions'),
    ParamSpec(name='tau', default=[0.0] * 9, description='[N | N·m] the interaction torque'),
    ParamSpec(name='period', default=0.002, lo=0.001, hi=0.1, description='[s] /joint_states period'),
    ParamSpec(name='targets', default=True, description='publish /robot/joint_targets = pose at 100 Hz'),
    ParamSpec(name='triggers', default=True, description='publish /emg/trigger (all off) at 100 Hz'),
)


class FakeRobot(RehabNode):
    def __init__(self, **kwargs):
        super().__init__('fake_robot', **kwargs)
        p = self.declare_params(PARAMS)
        self.pose, self.tau = np.array(p['pose']), np.array(p['tau'])
        pub = lambda spec: self.create_publisher(spec.msg_class(), spec.name, spec.qos.to_rclpy())  # noqa: E731
        self.urdf = pub(graph.ROBOT_DESCRIPTION)
        self.urdf.publish(convert.robot_description_msg(urdf_path().read_text()))
        self.js, self.force = pub(graph.JOINT_STATES), pub(graph.FORCE_INTERACTION_TORQUE)
        self.targets = pub(graph.ROBOT_JOINT_TARGETS) if p['targets'] else None
        self.triggers = pub(graph.EMG_TRIGGER) if p['triggers'] else None
        self.n = 0
        self.every = max(1, round(0.01 / p['period']))
        self.create_timer(p['period'], self._tick)
        self.get_logger().info('fake robot up')

    def _tick(self) -> None:
        ns = self.get_clock().now().nanoseconds
        self.js.publish(convert.with_stamp_ns(convert.joint_state_msg(
            0.0, position=self.pose, velocity=np.zeros(9), effort=np.zeros(9)), ns))
        self.force.publish(convert.with_stamp_ns(convert.joint_state_msg(0.0, effort=self.tau), ns))
        if self.n % self.every == 0:
            if self.targets is not None:
                self.targets.publish(convert.with_stamp_ns(convert.joint_state_msg(0.0, position=self.pose), ns))
            if self.triggers is not None:
                self.triggers.publish(convert.with_stamp_ns(convert.trigger_msg(
                    0.0, MOVEMENTS, np.zeros(len(MOVEMENTS), dtype=bool), np.zeros(len(MOVEMENTS))), ns))
        self.n += 1


if __name__ == '__main__':
    sys.exit(run_node(FakeRobot, executor='events'))
