"""emg_preprocessor as a real process: rest calibration, trigger on a burst, bad blocks dropped, exits.

The test side plays the amplifier: it publishes /emg/raw blocks of synthetic sEMG (core.emg_synth)
and waits for the node's answer to each block (the trigger stamped at the block's end) before
sending the next, so data time runs faster than wall time and nothing is lost to queue depth.
"""
from __future__ import annotations

import signal
import subprocess
import sys

import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from std_srvs.srv import Trigger

from rehab_robot import convert, graph
from rehab_robot.config import load_emg_muscles
from rehab_robot.core.emg_synth import EmgSynthesizer

MODULE = 'rehab_robot.nodes.emg_preprocessor'
MUSCLES = load_emg_muscles()
CHANNELS = MUSCLES.channels
MOVEMENTS = MUSCLES.movement_names
DT_NS = 500_000          # 2 kHz
BLOCK = 100              # samples per block (50 ms)
REST_UV, BURST_UV = 3.0, 60.0
FIXED = ','.join(f'{c}=10.0' for c in CHANNELS)


class Amplifier:
    """Publishes contiguous blocks and waits for the node's trigger and envelope for each."""

    def __init__(self, ros_graph, seed: int = 3):
        self.g = ros_graph
        self.pub = ros_graph.node.create_publisher(graph.EMG_RAW.msg_class(), graph.EMG_RAW.name,
                                                   graph.EMG_RAW.qos.to_rclpy())
        self.triggers = ros_graph.collect(graph.EMG_TRIGGER.name, graph.EMG_TRIGGER.msg_class(),
                                          graph.EMG_TRIGGER.qos.to_rclpy())
        self.envelopes = ros_graph.collect(graph.EMG_ENVELOPE.name, graph.EMG_ENVELOPE.msg_class(),
                                           graph.EMG_ENVELOPE.qos.to_rclpy())
        self.statuses = ros_graph.collect(graph.EMG_STATUS.name, graph.EMG_STATUS.msg_class(),
                                          graph.EMG_STATUS.qos.to_rclpy())
        self.synth = EmgSynthesizer(n_channels=len(CHANNELS), seed=seed)
        self.t0_ns = 0
        ros_graph.wait_for(lambda: self.pub.get_subscription_count() > 0 and len(self.statuses) > 0, 20.0,
                           'the node to subscribe /emg/raw and latch /emg/status')

    def send(self, rms: dict[str, float] | None = None, blocks: int = 1) -> list[convert.TriggerState]:
        """``blocks`` blocks with per-channel RMS (default rest); returns the node's trigger per block."""
        level = np.array([(rms or {}).get(c, REST_UV) for c in CHANNELS])
        out = []
        for _ in range(blocks):
            data = self.synth.generate(np.tile(level, (BLOCK, 1)))
            self.pub.publish(convert.block_msg(convert.SampleBlock(t0_ns=self.t0_ns, dt_ns=DT_NS, channels=CHANNELS,
                                                                   data=data)))
            self.t0_ns += BLOCK * DT_NS
            out.append(self.wait_answer(self.t0_ns))
        return out

    def wait_answer(self, stamp_ns: int) -> convert.TriggerState:
        def answered():
            return (any(convert.stamp_to_ns(m.header.stamp) == stamp_ns for m, _ in self.triggers)
                    and any(convert.block_from_msg(m).t0_ns == stamp_ns for m, _ in self.envelopes))
        self.g.wait_for(answered, 10.0, f'the answer to the block ending at {stamp_ns} ns')
        msg = next(m for m, _ in reversed(self.triggers) if convert.stamp_to_ns(m.header.stamp) == stamp_ns)
        return convert.trigger_from_msg(msg, movements=MOVEMENTS)

    def status(self) -> convert.NodeStatus:
        return convert.status_from_msg(self.statuses[-1][0])

    def wait_status(self, key: str, value: str) -> None:
        self.g.wait_for(lambda: self.status().values[key] == value, 10.0, f'/emg/status {key} = {value}')

    def raw(self, data, *, t0_ns=None, dt_ns=DT_NS, channels=CHANNELS):
        """Publish an arbitrary (possibly bad) block, built by hand (block_msg refuses bad ones)."""
        good = convert.block_msg(convert.SampleBlock(t0_ns=0, dt_ns=1, channels=('a',), data=[[0.0]]))
        n, c = len(data), len(channels)
        good.layout.dim[0].label = f'samples t0_ns={self.t0_ns if t0_ns is None else t0_ns} dt_ns={dt_ns}'
        good.layout.dim[0].size, good.layout.dim[0].stride = n, n * c
        good.layout.dim[1].label = 'channels ' + ','.join(channels)
        good.layout.dim[1].size = good.layout.dim[1].stride = c
        good.data = np.asarray(data, dtype=float).ravel().tolist()
        self.pub.publish(good)


def test_calibrates_at_rest_stays_quiet_at_rest_and_triggers_only_the_burst_movement(ros_graph):
    node = ros_graph.start(MODULE, params={'calibration_seconds': 1.5})
    amp = Amplifier(ros_graph)
    calib = amp.send(blocks=30)        # 1.5 s rest: the calibration window
    amp.wait_status('calibration', 'done')
    assert not any(t.triggered.any() for t in calib)
    rest = amp.send(blocks=20)
    assert not any(t.triggered.any() for t in rest), 'a movement triggered at rest'
    assert max(float(t.margin.max()) for t in rest) < 1.0

    burst = amp.send({'deltoid_anterior': BURST_UV}, blocks=10)
    flexion = MOVEMENTS.index('shoulder_flexion')
    on = [bool(t.triggered[flexion]) for t in burst]
    assert all(on[2:]), f'shoulder flexion not triggered through the burst: {on}'
    others = [i for i in range(len(MOVEMENTS)) if i != flexion]
    assert not any(t.triggered[others].any() for t in burst), 'a movement without the burst channel triggered'
    after = amp.send(blocks=6)
    assert not after[-1].triggered.any(), 'the trigger did not release after the burst'

    client = ros_graph.node.create_client(Trigger, '/emg_preprocessor/recalibrate')
    ros_graph.wait_for(client.service_is_ready, 10.0, 'the recalibrate service')
    future = client.call_async(Trigger.Request())
    ros_graph.wait_for(future.done, 10.0, 'the recalibrate answer')
    assert future.result().success
    amp.send(blocks=1)
    amp.wait_status('calibration', 'calibrating (requested)')
    amp.send(blocks=30)
    amp.wait_status('calibration', 'done')
    assert node.running()


def test_bad_blocks_are_dropped_without_output_and_the_node_keeps_running(ros_graph):
    node = ros_graph.start(MODULE, params={'thresholds': FIXED})
    amp = Amplifier(ros_graph)
    amp.send(blocks=2)
    amp.wait_status('calibration', 'fixed (parameter)')
    n_trig, n_env = len(amp.triggers), len(amp.envelopes)
    good = amp.synth.generate(np.full((BLOCK, len(CHANNELS)), REST_UV))
    nan = good.copy()
    nan[5, 3] = np.nan
    amp.raw(nan)                                              # NaN sample
    amp.raw(good[:, :7], channels=CHANNELS[:7])               # a channel missing
    amp.raw(good, channels=CHANNELS[:7] + ('thumb',))         # an unknown channel
    amp.raw(good, dt_ns=1_000_000)                            # 1 kHz, not 2 kHz
    amp.raw(good, t0_ns=amp.t0_ns - 10 * DT_NS)               # overlaps the previous block
    amp.wait_status('dropped_blocks', '5')
    amp.send(blocks=1)
    assert (len(amp.triggers), len(amp.envelopes)) == (n_trig + 1, n_env + 1), 'a dropped block produced output'
    assert convert.stamp_to_ns(amp.triggers[-1][0].header.stamp) == amp.t0_ns
    assert node.running()

    client = AsyncParameterClient(ros_graph.node, 'emg_preprocessor')
    ros_graph.wait_for(client.services_are_ready, 10.0, 'the parameter services')

    def set_param(name, value):
        future = client.set_parameters([Parameter(name, value=value)])
        ros_graph.wait_for(future.done, 10.0, f'setting {name}')
        return future.result().results[0]

    assert not set_param('notch_hz', 55.0).successful                 # not 0, 50 or 60
    assert not set_param('notch_hz', 60.0).successful                 # mains_hz is 50
    assert not set_param('off_fraction', 1.5).successful              # out of range
    assert set_param('off_fraction', 0.6).successful
    amp.send(blocks=1)                                                # still answering after the rebuild
    assert node.running()


def test_sigterm_exits_zero_and_help_or_bad_parameter_need_no_graph(ros_graph):
    node = ros_graph.start(MODULE)
    Amplifier(ros_graph)
    assert node.stop(signal.SIGTERM) == 0, node.output()

    env = ros_graph.env
    helped = subprocess.run([sys.executable, '-m', MODULE, '--help'], env=env, capture_output=True, text=True,
                            timeout=30)
    assert helped.returncode == 0 and 'usage: emg_preprocessor' in helped.stdout and 'threshold_k' in helped.stdout
    bad = subprocess.run([sys.executable, '-m', MODULE, '--ros-args', '-p', 'notch_hz:=55.0'], env=env,
                         capture_output=True, text=True, timeout=30)
    assert bad.returncode == 2, bad.stderr
    assert 'notch_hz' in bad.stderr + bad.stdout


@pytest.mark.parametrize('text', ['deltoid_anterior', 'biceps=-1', 'biceps=abc'])
def test_malformed_threshold_text_is_refused(text):
    from rehab_robot.convert import parse_thresholds
    with pytest.raises(ValueError):
        parse_thresholds(text)
