"""`rehab-robot bench recorder`: session_recorder's CPU at the contract's rates, and what SIGKILL loses.

This process publishes every rate-driven contract topic at its default rate (graph.TOPICS: ~4100
messages/s of realistic size, pre-serialised, published raw) to a session_recorder process on a
private domain. Reported: the recorder's CPU [% of one core] over the window, messages sent and
recorded (loss), bag size per second. Then the recorder is SIGKILLed mid-stream a few times: the
recovered bag's last message is compared with the kill time (seconds of data lost).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ._private_domain import private_domain


def _sample_messages() -> dict[str, bytes]:
    """One realistic serialized message per rate-driven contract topic."""
    from .. import convert, graph
    from ..bag.writer import serialize
    z9 = np.zeros(9)
    t = time.time()
    emg = tuple(f'emg{i}' for i in range(8))
    samples = {
        graph.JOINT_STATES.name: convert.joint_state_msg(t, position=z9, velocity=z9, effort=z9),
        graph.EMG_RAW.name: convert.block_msg(convert.SampleBlock(t0_ns=time.time_ns(), dt_ns=500_000, channels=emg,
                                                                   data=np.ones((20, 8)))),
        graph.EMG_ENVELOPE.name: convert.block_msg(convert.SampleBlock(t0_ns=time.time_ns(), dt_ns=10_000_000,
                                                                        channels=emg, data=np.ones((1, 8)))),
        graph.EMG_TRIGGER.name: convert.trigger_msg(t, ('shoulder_flexion', 'shoulder_abduction', 'elbow_flexion'),
                                                    np.array([True, False, False]), [1.2, 0.4, 0.1]),
        graph.FORCE_RAW.name: convert.block_msg(convert.SampleBlock(
            t0_ns=time.time_ns(), dt_ns=2_000_000, channels=graph.FORCE_SENSORS, data=np.ones((1, 4)))),
        graph.HUMAN_ARM_POSE.name: convert.arm_pose_msg(t, np.zeros(3), np.ones(3), np.ones(3)),
        graph.TASK_TARGET.name: convert.point_msg(t, np.zeros(3)),
        graph.ROBOT_JOINT_TARGETS.name: convert.joint_state_msg(t, position=z9),
        graph.JOINT_COMMANDS.name: convert.joint_command_msg(t, z9),
        graph.CONTROLLER_STATUS.name: convert.controller_status_msg(t, level=0, mode='passive', armed=True),
    }
    for spec in graph.FORCE_SENSOR_TOPICS:
        samples[spec.name] = convert.wrench_msg(t, np.ones(3), np.zeros(3), frame_id=spec.frame)
    return {name: serialize(graph.topic(name).type_name, msg) for name, msg in samples.items()}


def _cpu_s(pid: int) -> float:
    fields = open(f'/proc/{pid}/stat').read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


class _Session:
    """A recorder process and this process's publishers on one private domain."""

    def __init__(self, node, env, bag: Path, topics: list[str]):
        from .. import graph
        self.proc = subprocess.Popen([sys.executable, '-m', 'rehab_robot.nodes.session_recorder', '--ros-args',
                                      '-p', f'bag_path:={bag}', '-p', f'topics:=[{", ".join(topics)}]'],
                                     env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.pubs = {t: node.create_publisher(graph.topic(t).msg_class(), t, graph.topic(t).qos.to_rclpy())
                     for t in topics}
        self.bag = bag
        deadline = time.monotonic() + 20
        while any(p.get_subscription_count() == 0 for p in self.pubs.values()) and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.5)   # noqa: the recorder's readers match our writers a moment after ours match theirs

    def publish_for(self, seconds: float, messages: dict[str, bytes], rates: dict[str, float]) -> dict[str, int]:
        """Publish each topic at its rate for ``seconds``; returns how many went out per topic."""
        sent = dict.fromkeys(messages, 0)
        t0 = time.monotonic()
        tick = 0.002
        n = 0
        while time.monotonic() - t0 < seconds:
            n += 1
            elapsed = n * tick
            for topic, rate in rates.items():
                due = int(elapsed * rate)
                while sent[topic] < due:
                    self.pubs[topic].publish(messages[topic])
                    sent[topic] += 1
            time.sleep(max(0.0, t0 + elapsed - time.monotonic()))
        return sent


def _contract_run(node, env, workdir: Path, seconds: float) -> dict:
    from .. import graph
    from ..bag.reader import bag_topics
    messages = _sample_messages()
    rates = {t: graph.topic(t).rate_hz for t in messages}
    session = _Session(node, env, workdir / 'contract', list(messages))
    cpu0, wall0 = _cpu_s(session.proc.pid), time.monotonic()
    sent = session.publish_for(seconds, messages, rates)
    cpu1, wall1 = _cpu_s(session.proc.pid), time.monotonic()
    session.proc.send_signal(signal.SIGINT)
    code = session.proc.wait(10)
    recorded = {t.name: t.count for t in bag_topics(session.bag)}
    size = sum(f.stat().st_size for f in session.bag.iterdir())
    return {'messages_per_s': round(sum(sent.values()) / (wall1 - wall0)), 'recorder_cpu_percent':
            round(100 * (cpu1 - cpu0) / (wall1 - wall0), 1), 'sent': sum(sent.values()),
            'recorded': sum(recorded.get(t, 0) for t in sent), 'lost_by_topic': {
                t: n - recorded.get(t, 0) for t, n in sent.items() if n != recorded.get(t, 0)},
            'bag_bytes_per_s': round(size / (wall1 - wall0)), 'exit_code': code}


def _sigkill_loss(node, env, workdir: Path, index: int, seconds: float) -> float:
    """Seconds between the kill and the recovered bag's last message (/joint_states at 500 Hz)."""
    from .. import graph
    from ..bag.reader import read_messages
    from ..bag.recover import recover
    messages = {graph.JOINT_STATES.name: _sample_messages()[graph.JOINT_STATES.name]}
    session = _Session(node, env, workdir / f'killed_{index}', [graph.JOINT_STATES.name])
    session.publish_for(seconds, messages, {graph.JOINT_STATES.name: 500.0})
    session.proc.send_signal(signal.SIGKILL)
    killed_ns = time.time_ns()
    session.proc.wait(5)
    recover(session.bag, keep_damaged=False)
    last = max((m.timestamp_ns for m in read_messages(session.bag)), default=0)
    return (killed_ns - last) / 1e9


def _on_private_domain(fn, *args):
    """fn(node, env, *args) with a test-side node on a freshly locked ROS domain of its own."""
    import rclpy
    with private_domain() as (context, env):
        return fn(rclpy.create_node('bench_recorder_publisher', context=context), env, *args)


def run(quick: bool = False) -> dict:
    # Each SIGKILL run gets a fresh domain: a killed recorder's reader stays "matched" until its DDS
    # lease expires, and a writer still serving it delivers late to the next recorder.
    with tempfile.TemporaryDirectory() as tmp:
        contract = _on_private_domain(_contract_run, Path(tmp), 3.0 if quick else 10.0)
        losses = [_on_private_domain(_sigkill_loss, Path(tmp), i, 1.0 + 0.37 * i) for i in range(2 if quick else 4)]
    return {'benchmark': 'recorder', 'contract_rates': contract,
            'sigkill_lost_s': {'max': round(max(losses), 3), 'mean': round(float(np.mean(losses)), 3),
                               'runs': [round(x, 3) for x in losses]}, 'flush_period_s': 0.5}
