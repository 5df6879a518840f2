"""`rehab-robot bench executors`: CPU of a 500 Hz /joint_states subscriber, by executor.

A subscriber process (a RehabNode run by ``run_node``, validating every message through
convert.joint_state_from_msg, as the controller does) is fed 500 Hz JointState by this process on a
private domain; its CPU time (/proc utime+stime) over the window is reported as % of one core, with
the messages it received. Kinds: 'single' (SingleThreadedExecutor), 'events' (EventsExecutor
driven by spin_once), 'events_raw' (EventsExecutor, raw subscription: what the recorder does).
Ratios are measured in the same run.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from ..launch import process_cpu_seconds
from ._private_domain import private_domain

RATE_HZ = 500.0
KINDS = ('single', 'events', 'events_raw')


def _subscriber_main(kind: str) -> int:
    from .. import convert, graph
    from ..nodes.runtime import RehabNode, run_node

    class Subscriber(RehabNode):
        def __init__(self, **kwargs):
            super().__init__('bench_subscriber', **kwargs)
            self.count = 0
            raw = kind == 'events_raw'
            self.create_subscription(graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.name,
                                     self._on_raw if raw else self._on_msg, graph.JOINT_STATES.qos.to_rclpy(),
                                     raw=raw)

        def _on_msg(self, msg):
            convert.joint_state_from_msg(msg)
            self.count += 1

        def _on_raw(self, data):
            self.count += 1

        def close(self):
            print(f'received {self.count}', flush=True)

    return run_node(Subscriber, ['bench'], executor='single' if kind == 'single' else 'events')


def _measure(kind: str, seconds: float, node, pub, env) -> dict:
    import numpy as np

    from .. import convert
    proc = subprocess.Popen([sys.executable, '-m', __name__, kind], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    try:
        deadline = time.monotonic() + 20
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        msg = convert.joint_state_msg(0.0, position=np.zeros(9), velocity=np.zeros(9), effort=np.zeros(9))
        period = 1.0 / RATE_HZ

        def publish_for(duration):
            t0 = time.monotonic()
            n = 0
            while (now := time.monotonic()) - t0 < duration:
                pub.publish(msg)
                n += 1
                time.sleep(max(0.0, t0 + n * period - time.monotonic()))
            return n
        publish_for(1.0)                                     # warm up: discovery, allocations
        cpu0, wall0 = process_cpu_seconds(proc.pid), time.monotonic()
        sent = publish_for(seconds)
        cpu1, wall1 = process_cpu_seconds(proc.pid), time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=5)
        received = int(out.split()[-1]) if out.strip() else -1
        return {'cpu_percent': round(100 * (cpu1 - cpu0) / (wall1 - wall0), 1), 'sent_in_window': sent,
                'received_total': received, 'exit_code': proc.returncode}
    finally:
        if proc.poll() is None:
            proc.kill()


def run(quick: bool = False) -> dict:
    with private_domain() as (context, env):
        return _run_on(context, env, quick)


def _run_on(context, env, quick: bool) -> dict:
    import rclpy

    from .. import graph
    node = rclpy.create_node('bench_publisher', context=context)
    pub = node.create_publisher(graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.name,
                                graph.JOINT_STATES.qos.to_rclpy())
    seconds = 2.0 if quick else 5.0
    results = {kind: _measure(kind, seconds, node, pub, env) for kind in KINDS}
    single = results['single']['cpu_percent']
    return {'benchmark': 'executors', 'rate_hz': RATE_HZ, 'window_s': seconds, 'subscribers': results,
            'events_over_single': round(results['events']['cpu_percent'] / single, 2) if single else None,
            'events_raw_over_single': round(results['events_raw']['cpu_percent'] / single, 2) if single else None}


if __name__ == '__main__':
    sys.exit(_subscriber_main(sys.argv[1]))
