"""`rehab-robot bench force_driver`: CPU of the force_sensor_driver node at its default rates.

The node runs as its own process on a private domain. This process plays sim_hardware in real time:
the latched URDF, then every 2 ms a /joint_states and a one-sample /force/raw block (500 Hz each, as
in a session), and it subscribes (raw, not deserialised) to the node's 5 outputs (4 wrenches and τ,
500 Hz each), as the controller and the recorder would. Reported per variant: the node's CPU time
(/proc utime+stime) over the window as % of one core, what it received and published. Variants:
the node's executor ('events' = EventsExecutor through spin_once, the node's default; 'single') and
``wrench_decimation`` (1: wrenches at 500 Hz, the contract; 5: at 100 Hz). Ratios within one run.
"""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import time

from ..launch import process_cpu_seconds
from ._private_domain import private_domain

RATE_HZ = 500.0
VARIANTS = (('events', 1), ('single', 1), ('events', 5))


def _node_main(executor: str, decimation: str) -> int:
    from ..nodes.force_sensor_driver import ForceSensorDriver
    from ..nodes.runtime import run_node
    return run_node(ForceSensorDriver, ['force_sensor_driver', '--ros-args', '-p', 'calibration_seconds:=0.2',
                                        '-p', f'wrench_decimation:={decimation}'], executor=executor)


class _Hardware:
    def __init__(self, context):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        from .. import convert, graph
        from ..config import urdf_path
        from ..core.force_sensors import SENSOR_NAMES
        self.node = rclpy.create_node('bench_hardware', context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        spec = graph.ROBOT_DESCRIPTION
        self.desc = self.node.create_publisher(spec.msg_class(), spec.name, spec.qos.to_rclpy())
        self.desc.publish(spec.msg_class()(data=urdf_path().read_text()))
        self.js = self.node.create_publisher(graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.name,
                                             graph.JOINT_STATES.qos.to_rclpy())
        self.raw = self.node.create_publisher(graph.FORCE_RAW.msg_class(), graph.FORCE_RAW.name,
                                              graph.FORCE_RAW.qos.to_rclpy())
        self.received = {}
        outputs = [*graph.FORCE_SENSOR_TOPICS, graph.FORCE_INTERACTION_TORQUE]
        for t in outputs:
            self.received[t.name] = 0
            self.node.create_subscription(t.msg_class(), t.name, self._counter(t.name), t.qos.to_rclpy(), raw=True)
        self.js_msg = convert.joint_state_msg(0.0, position=[0.0, 0.0, 0.0, 0.0, -1.5708, 0.0, 1.5708, 0.0, 0.0],
                                              velocity=[0.0] * 9, effort=[0.0] * 9)
        self.raw_msg = convert.block_msg(convert.SampleBlock(t0_ns=0, dt_ns=2_000_000, channels=SENSOR_NAMES,
                                                             data=[[0.01, -0.02, 0.03, 0.0]]))
        self._stamp = convert.ns_to_stamp
        self.t_ns = 0

    def _counter(self, name):
        def count(_data):
            self.received[name] += 1
        return count

    def run_for(self, seconds: float) -> int:
        """Publish at RATE_HZ for ``seconds`` of wall time, spinning the subscriptions in between."""
        period = 1.0 / RATE_HZ
        start, n = time.monotonic(), 0
        while time.monotonic() - start < seconds:
            self.js_msg.header.stamp = self._stamp(self.t_ns)
            self.raw_msg.layout.dim[0].label = f'samples t0_ns={self.t_ns} dt_ns=2000000'
            self.js.publish(self.js_msg)
            self.raw.publish(self.raw_msg)
            self.t_ns += 2_000_000
            n += 1
            while (left := start + n * period - time.monotonic()) > 0:
                self.executor.spin_once(timeout_sec=left)
        return n


def _measure(executor: str, decimation: int, seconds: float, hardware: _Hardware, env) -> dict:
    log = tempfile.TemporaryFile()
    proc = subprocess.Popen([sys.executable, '-m', __name__, executor, str(decimation)], env=env,
                            stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 20
        while hardware.raw.get_subscription_count() == 0 and time.monotonic() < deadline:
            hardware.executor.spin_once(timeout_sec=0.01)
        hardware.run_for(1.0)                          # discovery, tare (0.2 s), allocations
        before = dict(hardware.received)
        cpu0, wall0 = process_cpu_seconds(proc.pid), time.monotonic()
        sent = hardware.run_for(seconds)
        cpu1, wall1 = process_cpu_seconds(proc.pid), time.monotonic()
        got = {k: v - before[k] for k, v in hardware.received.items()}
        proc.send_signal(signal.SIGINT)
        code = proc.wait(5)
        wall = wall1 - wall0
        log.seek(0)
        summary = re.search(r'(\d+) force samples, (\d+) torques published', log.read().decode(errors='replace'))
        return {'executor': executor, 'wrench_decimation': decimation,
                'cpu_percent': round(100 * (cpu1 - cpu0) / wall, 1),
                'in_msgs_per_s': round(2 * sent / wall), 'out_msgs_per_s': round(sum(got.values()) / wall),
                'torques_received_per_s': round(got['/force/interaction_torque'] / wall),
                'node_torques_over_samples': (round(int(summary[2]) / int(summary[1]), 4) if summary else None),
                'exit_code': code}
    finally:
        if proc.poll() is None:
            proc.kill()


def run(quick: bool = False) -> dict:
    with private_domain() as (context, env):
        seconds = 2.0 if quick else 5.0
        hardware = _Hardware(context)
        results = [_measure(e, d, seconds, hardware, env) for e, d in VARIANTS]
    base = results[0]['cpu_percent']
    return {'benchmark': 'force_driver', 'rate_hz': RATE_HZ, 'window_s': seconds, 'variants': results,
            'single_over_events': round(results[1]['cpu_percent'] / base, 2) if base else None,
            'decimated_over_full': round(results[2]['cpu_percent'] / base, 2) if base else None}


if __name__ == '__main__':
    sys.exit(_node_main(sys.argv[1], sys.argv[2]))
