"""force_sensor_driver as a real process: tare, wrench and τ equal to the core's, saturation, bad input, exit.

The test side plays sim_hardware: it latches the URDF on /robot_description, publishes joint states
and /force/raw blocks (10 samples of 2 ms each), and waits for the node's answer to each block before
sending the next. The expected values come from the core (ForceSensorArray, interaction_torque) fed
the same samples.
"""
from __future__ import annotations

import signal
import subprocess
import sys

import numpy as np

from rehab_robot import convert, graph
from rehab_robot.config import urdf_path
from rehab_robot.core.exo_model import ExoModel
from rehab_robot.core.force_sensors import SENSOR_NAMES, ForceSensorArray, default_sensors, interaction_torque

MODULE = 'rehab_robot.nodes.force_sensor_driver'
DT_NS = 2_000_000            # 500 Hz
BLOCK = 10
URDF = urdf_path().read_text()
MODEL = ExoModel(URDF)
LOWER, UPPER = MODEL.limits()
Q_USED = 0.5 * (LOWER + UPPER)
Q_LATER = Q_USED + 0.2 * (UPPER - LOWER)
BIAS = np.array([0.25, -0.10, 0.40, 0.05])       # [V] rest offsets: 5, -2, 8, 1 N at 20 N/V
RNG = np.random.default_rng(5)


class Hardware:
    """Publishes the URDF, joint states and raw blocks; collects what the node publishes."""

    def __init__(self, ros_graph):
        self.g = ros_graph
        node = ros_graph.node
        self.raw_pub = node.create_publisher(graph.FORCE_RAW.msg_class(), graph.FORCE_RAW.name,
                                             graph.FORCE_RAW.qos.to_rclpy())
        self.js_pub = node.create_publisher(graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.name,
                                            graph.JOINT_STATES.qos.to_rclpy())
        self.wrenches = {s: ros_graph.collect(graph.force_topic(s), graph.topic(graph.force_topic(s)).msg_class(),
                                              graph.STREAM_QOS.to_rclpy()) for s in SENSOR_NAMES}
        tau = graph.FORCE_INTERACTION_TORQUE
        self.torques = ros_graph.collect(tau.name, tau.msg_class(), tau.qos.to_rclpy())
        self.statuses = ros_graph.collect(graph.FORCE_STATUS.name, graph.FORCE_STATUS.msg_class(),
                                          graph.FORCE_STATUS.qos.to_rclpy())
        self.t0_ns = 0
        ros_graph.wait_for(lambda: (self.raw_pub.get_subscription_count() > 0
                                    and self.js_pub.get_subscription_count() > 0 and self.statuses),
                           20.0, 'the node to subscribe and latch /force/status')

    def publish_urdf(self, text: str = URDF):
        spec = graph.ROBOT_DESCRIPTION
        self.desc_pub = self.g.node.create_publisher(spec.msg_class(), spec.name, spec.qos.to_rclpy())
        self.desc_pub.publish(spec.msg_class()(data=text))
        self.wait_status('model', 'ok')

    def joint_state(self, stamp: float, q) -> None:
        self.js_pub.publish(convert.joint_state_msg(stamp, position=q))

    def last_sample_time(self, n: int = BLOCK) -> float:
        """[s] of the last sample of the next block (where sim_hardware stamps its joint state)."""
        return (self.t0_ns + (n - 1) * DT_NS) / 1e9

    def status(self) -> convert.NodeStatus:
        return convert.status_from_msg(self.statuses[-1][0])

    def wait_status(self, key: str, value: str) -> None:
        self.g.wait_for(lambda: self.status().values[key] == value, 10.0, f'/force/status {key} = {value}')

    def block(self, rows, *, torque: bool = True):
        """Publish one block; wait for its wrenches (and τ); returns (forces [N] per sensor, τ or None)."""
        self.raw_pub.publish(convert.block_msg(convert.SampleBlock(t0_ns=self.t0_ns, dt_ns=DT_NS,
                                                                   channels=SENSOR_NAMES, data=rows)))
        stamp = self.t0_ns + (len(rows) - 1) * DT_NS
        self.t0_ns += len(rows) * DT_NS
        got = lambda lst: [m for m, _ in lst if convert.stamp_to_ns(m.header.stamp) == stamp]  # noqa: E731
        self.g.wait_for(lambda: all(got(w) for w in self.wrenches.values()) and (not torque or got(self.torques)),
                        10.0, f'the answer to the block with its last sample at {stamp} ns')
        forces = []
        for spec, s in zip(default_sensors(), SENSOR_NAMES):
            _, f, t = convert.wrench_from_msg(got(self.wrenches[s])[0], frame_id=graph.sensor_frame(s))
            np.testing.assert_array_equal(t, 0.0)
            forces.append(f @ np.asarray(spec.direction))
            np.testing.assert_allclose(f, forces[-1] * np.asarray(spec.direction), atol=1e-12)
        tau = convert.joint_command_from_msg(got(self.torques)[0]).effort if torque else None
        return np.array(forces), tau

    def raw_msg(self, rows, *, t0_ns=None, dt_ns=DT_NS, channels=SENSOR_NAMES):
        """A hand-built (possibly bad) block message (block_msg refuses bad ones)."""
        msg = convert.block_msg(convert.SampleBlock(t0_ns=0, dt_ns=1, channels=('a',), data=[[0.0]]))
        n, c = len(rows), len(channels)
        msg.layout.dim[0].label = f'samples t0_ns={self.t0_ns if t0_ns is None else t0_ns} dt_ns={dt_ns}'
        msg.layout.dim[0].size, msg.layout.dim[0].stride = n, n * c
        msg.layout.dim[1].label = 'channels ' + ','.join(channels)
        msg.layout.dim[1].size = msg.layout.dim[1].stride = c
        msg.data = np.asarray(rows, dtype=float).ravel().tolist()
        return msg


def _rest(n):
    return BIAS + 0.002 * RNG.standard_normal((n, 4))


def test_known_signal_gives_the_core_wrench_and_torque_and_the_tare_removes_the_offset(ros_graph):
    ros_graph.start(MODULE, params={'calibration_seconds': 0.2, 'max_joint_state_age': 1.0})
    hw = Hardware(ros_graph)
    hw.publish_urdf()
    hw.joint_state(0.0, Q_USED)
    hw.joint_state(10.0, Q_LATER)      # newer, but after every force sample: must never be used
    core = ForceSensorArray(default_sensors())
    rest = _rest(100)                  # 0.2 s at 500 Hz: the tare window
    for k in range(0, 100, BLOCK):
        forces, tau = hw.block(rest[k:k + BLOCK])
        np.testing.assert_array_equal(forces, 0.0)       # nothing published but zeros while taring
        np.testing.assert_array_equal(tau, 0.0)
    hw.wait_status('tare', 'done')
    tare = core.tare(rest)
    np.testing.assert_allclose([float(v) for v in hw.status().values['tare_N'].split(',')], tare, rtol=1e-3)

    push = np.array([30.0, -20.0, 15.0, 10.0])           # [N] the patient pushes
    script = [_rest(BLOCK), _rest(BLOCK)] + [_rest(BLOCK) + push / 20.0 for _ in range(10)]
    for i, rows in enumerate(script):
        for raw in rows:
            expected = core.update(raw)
        forces, tau = hw.block(rows)
        np.testing.assert_allclose(forces, expected.forces, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(tau, interaction_torque(MODEL, Q_USED, core.specs, expected.forces),
                                   rtol=1e-9, atol=1e-9)
        if i == 1:
            assert np.abs(forces).max() < 0.3, f'tared rest should read ~0 N (offsets {BIAS * 20} N): {forces}'
    np.testing.assert_allclose(forces, push, atol=0.5)   # the low-pass has settled on the push

    saturated = _rest(BLOCK) + push / 20.0
    saturated[:, 0] = 9.95                               # upper_arm_flexion at its amplifier rail
    for raw in saturated:
        expected = core.update(raw)
    forces, tau = hw.block(saturated)
    assert not expected.trusted[0]
    np.testing.assert_allclose(tau, interaction_torque(MODEL, Q_USED, core.specs, expected.forces,
                                                       expected.trusted), rtol=1e-9, atol=1e-9)
    hw.wait_status('excluded', 'upper_arm_flexion')
    assert hw.status().level == 2 and hw.status().values['upper_arm_flexion'] == 'saturated'


def test_no_torque_before_the_urdf_bad_messages_dropped_and_sigterm_exits_zero(ros_graph):
    node = ros_graph.start(MODULE, params={'calibration_seconds': 0.1})
    hw = Hardware(ros_graph)
    for k in range(5):                                   # tare without a robot model yet
        hw.joint_state(hw.last_sample_time(), Q_USED)
        hw.block(_rest(BLOCK), torque=False)
    assert hw.torques == [] and hw.status().values['model'] == 'waiting'
    hw.publish_urdf()
    hw.joint_state(hw.last_sample_time(), Q_USED)
    hw.block(_rest(BLOCK))
    counts = (len(hw.torques), *(len(w) for w in hw.wrenches.values()))

    good = _rest(BLOCK)
    nan = good.copy()
    nan[3, 2] = np.nan
    for msg in (hw.raw_msg(nan), hw.raw_msg(good[:, :3], channels=SENSOR_NAMES[:3]),
                hw.raw_msg(good, channels=SENSOR_NAMES[:3] + ('wrist',)), hw.raw_msg(good, dt_ns=1_000_000),
                hw.raw_msg(good, t0_ns=hw.t0_ns - 5 * DT_NS)):
        hw.raw_pub.publish(msg)
    bad_js = convert.joint_state_msg(hw.t0_ns / 1e9, position=Q_USED)
    bad_js.position[4] = float('nan')
    hw.js_pub.publish(bad_js)
    unknown = convert.joint_state_msg(hw.t0_ns / 1e9, names=('joint1', 'elbow'), position=[0.0, 0.0])
    hw.js_pub.publish(unknown)
    hw.wait_status('dropped', '7')
    assert (len(hw.torques), *(len(w) for w in hw.wrenches.values())) == counts, 'a dropped message gave output'

    hw.joint_state(hw.last_sample_time(), Q_USED)
    hw.block(_rest(BLOCK))
    assert (len(hw.torques), *(len(w) for w in hw.wrenches.values())) == tuple(c + 1 for c in counts)
    assert node.stop(signal.SIGTERM) == 0, node.output()

    helped = subprocess.run([sys.executable, '-m', MODULE, '--help'], env=ros_graph.env, capture_output=True,
                            text=True, timeout=30)
    assert helped.returncode == 0 and 'usage: force_sensor_driver' in helped.stdout and 'gains' in helped.stdout
