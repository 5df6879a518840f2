"""force_sensor_driver: raw bridge signals → tared, filtered forces → interaction torque τ = Σ Jᵢᵀ Fᵢ.

Subscribes /force/raw (Float64MultiArray blocks, samples × the 4 sensors, V; labels t0_ns, dt_ns,
sensor names), /joint_states and /robot_description (latched URDF: the Jacobians come from the same
model the robot publishes). Every sample of an accepted block runs through core.force_sensors
(force = gain·(raw − offset), minus the tare, 2nd-order Butterworth low-pass at ``cutoff``,
saturation/overload status); per block, for its last sample (stamp t = t0 + (n−1)·dt):

* /force/<sensor>: WrenchStamped in frame ``<sensor>_sensor`` (axes of the sensor's cuff frame,
  upper_arm_cuff / forearm_cuff), force = f·d (d the sensing direction: +x for the flexion sensors,
  +y for abduction / rotation), torque 0 [N]; every ``wrench_decimation``-th sample;
* /force/interaction_torque: JointState, effort = τ [N·m, joint1 N] of the TRUSTED sensors (a
  SATURATED sensor — amplifier at its rail, force unknown — is left out; OVERLOAD is a measurement
  and counts), with the newest /joint_states stamped ≤ t; header.stamp = t. τ waits until a joint
  state stamped ≥ t is in (so the result does not depend on which topic arrived first) or until the
  next force sample; it is not published before the URDF has arrived or when the newest joint
  state ≤ t is older than ``max_joint_state_age`` (the controller's staleness watchdog then acts);
* /force/status (latched, on change): level OK / WARN (taring, tare failed, no URDF) / ERROR (a
  sensor saturated or overloaded); values: tare, tare_N, model, one per sensor
  (ok|overload|saturated), excluded (sensors left out of τ), dropped.

Tare: the first ``calibration_seconds`` of data (the session's rest phase) set each sensor's zero,
leaving out their first ``tare_settle`` seconds (the arm settles in its straps and the robot takes
up its weight when its brakes release: not rest yet); meanwhile the published forces and τ are 0. A window that does not look like rest (a sensor
saturates or its force varies by more than ``rest_tolerance`` std) is refused and the next window
is tried. Service ``~/tare`` (std_srvs/Trigger) tares again on the next window (the old tare applies
until the new one succeeds).

Input checks (dropped with a throttled warning, nothing published, state untouched): layout, sensor
names/count, NaN/inf, sample period (1/``sample_rate``), a block starting before the previous one
ended (t0 jumping back ≥ 1 s is a new stream: filter, tare and joint history restart); joint states
with unknown/missing names, NaN, or a stamp before the newest one. A gap in /force/raw is
warned and the filter runs on. Exact repeats (the newest /joint_states stamp again, the previous
/force/raw block again) are what a lockstep simulator sends while it waits for the graph's first
answer: not errors; a repeated joint state is answered with the τ already published for it.
"""
from __future__ import annotations

import sys

import numpy as np
from std_srvs.srv import Trigger

from .. import graph
from ..convert import (block_from_msg, joint_state_from_msg, joint_state_msg, ns_to_stamp, refill_effort_msg,
                       refill_wrench_msg, stamp_to_ns, status_msg, wrench_msg)
from ..core.dh import JOINT_NAMES
from ..core.errors import ConfigurationError, InvalidInput
from ..core.exo_model import ExoModel
from ..core.force_sensors import (CUFF_FRAMES, SENSOR_NAMES, Calibration, ForceSensorArray, NotAtRest, SensorSpec,
                                  SensorStatus, default_sensors, interaction_torque, sensor_statuses)
from ..core.rest_window import RestWindow
from ..core.sample_stream import BlockTiming, SampleStreamClock
from ..core.stamped_history import StampedHistory
from .node_help import help_requested, usage
from .rejection import describe_invalid
from .runtime import ParamSpec, RehabNode, run_node
from .heap import freeze_heap

NODE_NAME = 'force_sensor_driver'
#: 1000 messages/s in: EventsExecutor (through run_node's spin_once loop) costs ~0.6× the CPU of the
#: SingleThreadedExecutor here (`python -c 'from rehab_robot.bench.force_driver import run; print(run())'`).
EXECUTOR = 'events'
assert SENSOR_NAMES == graph.FORCE_SENSORS, 'core and contract must name the sensors alike'


def _four(nonzero: bool):
    def check(values) -> str | None:
        if len(values) != len(SENSOR_NAMES):
            return f'needs {len(SENSOR_NAMES)} values ({", ".join(SENSOR_NAMES)})'
        if not all(np.isfinite(v) and (v != 0.0 or not nonzero) for v in values):
            return 'every value must be finite' + (' and non-zero' if nonzero else '')
        return None
    return check


PARAMS = (
    ParamSpec(name='calibration_seconds', default=2.0, lo=0.1, hi=600.0, read_only=True,
              description='[s] of data at the start taken as rest for the tare'),
    ParamSpec(name='sample_rate', default=500.0, lo=10.0, hi=10000.0, read_only=True,
              description='[Hz] bridge sampling; /force/raw blocks with another dt_ns are dropped'),
    ParamSpec(name='cutoff', default=20.0, lo=0.1, hi=1000.0, read_only=True,
              description='[Hz] low-pass cut-off (2nd-order Butterworth), below sample_rate/2'),
    ParamSpec(name='gains', default=[20.0] * 4, read_only=True, check=_four(True),
              description='[N/V] per sensor (' + ', '.join(SENSOR_NAMES) + '): force = gain·(raw − offset)'),
    ParamSpec(name='offsets', default=[0.0] * 4, read_only=True, check=_four(False),
              description='[V] per sensor: bridge output at zero force (factory calibration)'),
    ParamSpec(name='rated_force', default=150.0, lo=1.0, hi=9999.0, read_only=True,
              description='[N] beyond this a sensor reports OVERLOAD'),
    ParamSpec(name='rail', default=10.0, lo=0.1, hi=999.0, read_only=True,
              description='[V] amplifier output limit ±; at the rail a sensor reports SATURATED'),
    ParamSpec(name='tare_settle', default=0.0, lo=0.0, hi=599.0, read_only=True,
              description='[s] left out at the start of the tare window (settling; a session passes '
                          'half its calibration); < calibration_seconds'),
    ParamSpec(name='rest_tolerance', default=2.0, lo=0.01, hi=99.0, read_only=True,
              description='[N] largest force std in the tare window accepted as rest'),
    ParamSpec(name='max_joint_state_age', default=0.05, lo=0.001, hi=1.0,
              description='[s] oldest joint state (relative to the force sample) used for τ'),
    ParamSpec(name='wrench_decimation', default=1, lo=1, hi=100,
              description='publish /force/<sensor> every k-th sample (τ is published for every one)'),
)


def sensor_specs(values: dict) -> tuple[SensorSpec, ...]:
    """The four SensorSpecs with the parameters' calibration and limits."""
    return tuple(SensorSpec(name=s.name, cuff=s.cuff, direction=s.direction,
                            calibration=Calibration(gain=float(g), offset=float(o)),
                            rated_force=values['rated_force'], rail=values['rail'])
                 for s, g, o in zip(default_sensors(), values['gains'], values['offsets']))


class ForceSensorDriver(RehabNode):
    """/force/raw + /joint_states + /robot_description → /force/<sensor>, /force/interaction_torque."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._values = v = self.declare_params(PARAMS)
        self._specs = sensor_specs(v)
        self._directions = [np.asarray(s.direction, dtype=float) for s in self._specs]
        # Reused every sample (refilled in place): building 5 messages at 500 Hz costs ~6 % of a core.
        self._wrench_msgs = [wrench_msg(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), frame_id=graph.sensor_frame(s))
                             for s in SENSOR_NAMES]
        self._tau_msg = joint_state_msg(0.0, effort=np.zeros(len(JOINT_NAMES)))
        self._dt_ns = int(round(1e9 / v['sample_rate']))
        self._new_stream()
        self._model: ExoModel | None = None
        self._joints: StampedHistory[np.ndarray] = StampedHistory(capacity=64)
        self._dropped = 0
        self._last_status = None
        self._status_stamp_ns = 0
        self._n_samples = self._n_tau = 0

        self._pub_wrench = [self.create_publisher(t.msg_class(), t.name, t.qos.publisher())
                            for t in graph.FORCE_SENSOR_TOPICS]
        tau = graph.FORCE_INTERACTION_TORQUE
        self._pub_tau = self.create_publisher(tau.msg_class(), tau.name, tau.qos.publisher())
        self._pub_status = self.create_publisher(graph.FORCE_STATUS.msg_class(), graph.FORCE_STATUS.name,
                                                 graph.FORCE_STATUS.qos.publisher())
        self.create_subscription(graph.ROBOT_DESCRIPTION.msg_class(), graph.ROBOT_DESCRIPTION.name,
                                 self._on_description, graph.ROBOT_DESCRIPTION.qos.to_rclpy())
        self.create_subscription(graph.JOINT_STATES.msg_class(), graph.JOINT_STATES.name, self._on_joint_state,
                                 self.reader_qos(graph.JOINT_STATES))
        self.create_subscription(graph.FORCE_RAW.msg_class(), graph.FORCE_RAW.name, self._on_raw,
                                 self.reader_qos(graph.FORCE_RAW))
        self.create_service(Trigger, '~/tare', self._on_tare)
        self._publish_status(None)

    def _new_stream(self) -> None:
        """Start from scratch: untared array, empty tare window, no pending output."""
        v = self._values
        self._array = ForceSensorArray(self._specs, sample_rate=v['sample_rate'], cutoff=v['cutoff'],
                                       rest_tolerance=v['rest_tolerance'])
        self._rest = RestWindow(v['calibration_seconds'], v['sample_rate'], len(self._specs))
        self._settle_samples = round(v['tare_settle'] * v['sample_rate'])
        if not self._settle_samples < self._rest.n_needed:
            raise ConfigurationError('tare_settle', v['tare_settle'],
                                     f'must be shorter than calibration_seconds ({v["calibration_seconds"]:g} s)')
        self._stream = SampleStreamClock()
        self._taring = True
        self._tare_state = 'taring'
        self._status = (SensorStatus.OK,) * len(self._specs)
        self._pending = None
        self._count = 0
        self._tau_stamp: int | None = None

    # -- inputs ----------------------------------------------------------------------------------
    def _on_description(self, msg) -> None:
        try:
            model = ExoModel(msg.data)
            missing = [f for f in CUFF_FRAMES if not model.has_frame(f)]
            if missing:
                raise InvalidInput('URDF cuff frames', missing, 'missing: the sensors sit on them')
        except (InvalidInput, ValueError, RuntimeError) as exc:
            self.get_logger().error(f'/robot_description refused, keeping the previous model: {exc}')
            return
        self._model = model
        freeze_heap()   # the model is start-up: out of the collector's walks (nodes/heap.py)
        self.get_logger().info(f'robot model from /robot_description ({model.n} joints)')
        self._publish_status(None)
        self._try_torque(final=False)

    def _on_joint_state(self, msg) -> None:
        try:
            sample = joint_state_from_msg(msg, names=JOINT_NAMES)
            stamp = stamp_to_ns(msg.header.stamp)
        except InvalidInput as exc:
            self._drop('joint_states', f'/joint_states dropped: {describe_invalid(exc)}')
            return
        newest = self._joints.newest_stamp
        if newest is not None and stamp == newest:
            # Lockstep start: the simulator repeats its first messages until the graph answers, for
            # nodes that joined late: answer again with the τ of that instant (never a new one).
            if self._tau_stamp == stamp:
                self._pub_tau.publish(self._tau_msg)
            else:
                self._try_torque(final=False)
            return
        if newest is not None and stamp < newest:
            if newest - stamp < self._stream.restart_jump_ns:
                self._drop('joint_order', f'/joint_states dropped: stamp {stamp} ns is not after {newest} ns')
                return
            self._joints.clear()   # stamps jumped back ≥ 1 s: a new stream
        self._joints.push(stamp, sample.position)
        self._try_torque(final=False)

    def _on_tare(self, request, response):
        self._rest.restart()
        self._taring = True
        self._tare_state = 're-taring' if self._array.tared else 'taring'
        response.success = True
        response.message = (f'taring on the next {self._values["calibration_seconds"]:g} s of data (patient '
                            'relaxed, arm still)' + ('; the old tare applies until then' if self._array.tared else ''))
        self.get_logger().info(response.message)
        self._publish_status(None)
        return response

    def _drop(self, key: str, text: str) -> None:
        self._dropped += 1
        self.warn_throttled(key, text)
        self._publish_status(None)

    def _on_raw(self, msg) -> None:
        try:
            block = block_from_msg(msg, channels=SENSOR_NAMES)
            if block.dt_ns != self._dt_ns:
                raise InvalidInput('dt_ns', block.dt_ns, f'the sample period must be {self._dt_ns} ns '
                                                         f'(sample_rate {self._values["sample_rate"]:g} Hz)')
        except InvalidInput as exc:
            self._drop('raw', f'/force/raw dropped: {describe_invalid(exc)}')
            return
        verdict = self._stream.check(block.t0_ns, block.dt_ns)
        if verdict.timing is BlockTiming.REPEAT:
            return                                 # the previous block again (lockstep start, above)
        if verdict.timing is BlockTiming.OVERLAP:
            self._drop('overlap', f'/force/raw dropped: t0_ns={block.t0_ns} starts {-verdict.gap_ns / 1e6:.3f} ms '
                                  'before the previous block ended (duplicate or out of order)')
            return
        if verdict.timing is BlockTiming.RESTART:
            self.warn_throttled('restart', '/force/raw: t0 jumped back ≥ 1 s: new stream, taring again')
            self._new_stream()
            self._joints.clear()
        elif verdict.timing is BlockTiming.GAP:
            self.warn_throttled('gap', f'/force/raw: {verdict.gap_ns / 1e6:.3f} ms of samples missing before '
                                       f't0_ns={block.t0_ns}; the filter runs on')
        self._stream.accept(block.t0_ns, block.dt_ns, block.data.shape[0])
        self._n_samples += block.data.shape[0]
        forces = self._process(block.data)
        stamp = block.t0_ns + (block.data.shape[0] - 1) * block.dt_ns
        self._publish(stamp, forces)

    def _process(self, rows: np.ndarray) -> np.ndarray:
        """Run the rows through tare collection and the filter; the forces [N] after the last row."""
        forces = np.zeros(len(self._specs))
        for raw in rows:
            # The sample that completes a tare window is rest data: it sets the zero, the filter
            # restarts from 0 after it.
            just_tared = self._taring and self._rest.add(raw[None, :]) and self._tare()
            if self._array.tared and not just_tared:
                sample = self._array.update(raw)
                forces, self._status = sample.forces, sample.status
            else:
                forces = np.zeros(len(self._specs))
                self._status = sensor_statuses(self._specs, raw, forces)
        return forces

    def _tare(self) -> bool:
        """Tare on the full rest window; False (and a new window) when it was not rest."""
        try:
            tare = self._array.tare(self._rest.data[self._settle_samples:])
        except NotAtRest as exc:
            self._tare_state = f'failed: {exc.sensor} {exc.quantity} {exc.value:.3g} > {exc.limit:.3g} (retrying)'
            self.get_logger().error(f'{exc} (retrying on the next window)')
            self._rest.restart()
            return False
        self._taring, self._tare_state = False, 'done'
        self.get_logger().info('tared: ' + ', '.join(f'{n} {f:.3f} N' for n, f in zip(SENSOR_NAMES, tare)))
        return True

    # -- outputs ---------------------------------------------------------------------------------
    def _publish(self, stamp_ns: int, forces: np.ndarray) -> None:
        trusted = np.array([s.trusted for s in self._status])
        if self._count % self._values['wrench_decimation'] == 0:
            for pub, msg, d, f in zip(self._pub_wrench, self._wrench_msgs, self._directions, forces):
                refill_wrench_msg(msg, stamp_ns, f * d)
                pub.publish(msg)
        self._count += 1
        if any(s is not SensorStatus.OK for s in self._status):
            self.warn_throttled('sensor', 'force sensors: ' + ', '.join(
                f'{n} {s.value}' for n, s in zip(SENSOR_NAMES, self._status) if s is not SensorStatus.OK)
                + ' (saturated sensors are left out of τ)', 5.0)
        self._try_torque(final=True)               # the previous sample: no later joint state is coming
        self._pending = (stamp_ns, forces, trusted)
        self._try_torque(final=False)
        self._publish_status(stamp_ns)

    def _try_torque(self, *, final: bool) -> None:
        """Publish τ for the pending force sample once its joint state is decided (module docstring)."""
        if self._pending is None:
            return
        stamp, forces, trusted = self._pending
        newest = self._joints.newest_stamp
        if not final and (newest is None or newest < stamp):
            return                                 # a joint state for this instant may still come
        if self._model is None:   # keep the sample: its τ follows when the model comes
            self.warn_throttled('model', 'no τ yet: waiting for /robot_description (latched URDF)')
            return
        self._pending = None
        joint = self._joints.at_or_before(stamp)
        if joint is None or stamp - joint[0] > self._values['max_joint_state_age'] * 1e9:
            age = 'none' if joint is None else f'{(stamp - joint[0]) / 1e6:.1f} ms old'
            self.warn_throttled('joint_age', f'no τ for the force sample at {stamp} ns: newest joint state at or '
                                             f'before it is {age} (max_joint_state_age '
                                             f'{self._values["max_joint_state_age"]:g} s)')
            return
        tau = interaction_torque(self._model, joint[1], self._specs, forces, trusted)
        refill_effort_msg(self._tau_msg, stamp, tau)
        self._tau_stamp = stamp
        self._pub_tau.publish(self._tau_msg)
        self._n_tau += 1

    def close(self) -> None:
        self.get_logger().info(f'stopping: {self._n_samples} force samples, {self._n_tau} torques published, '
                               f'{self._dropped} messages dropped')

    def _publish_status(self, stamp_ns: int | None) -> None:
        """Publish /force/status if anything in it changed (``stamp_ns`` None: keep the last stamp)."""
        key = (self._status, self._tare_state, self._model is None, self._dropped)
        if key == self._last_status:
            return                                 # the common case, checked cheaply at 500 Hz
        self._last_status = key
        bad = [f'{n} {s.value}' for n, s in zip(SENSOR_NAMES, self._status) if s is not SensorStatus.OK]
        if bad:
            level, message = 2, 'sensor ' + ', '.join(bad)
        elif self._taring or self._model is None:
            level, message = 1, f'tare {self._tare_state}' + ('; waiting for /robot_description'
                                                               if self._model is None else '')
        else:
            level, message = 0, 'ok'
        values = {'tare': self._tare_state,
                  'tare_N': ','.join(f'{f:.4g}' for f in self._array.tare_force),
                  'model': 'waiting' if self._model is None else 'ok',
                  **{n: s.value for n, s in zip(SENSOR_NAMES, self._status)},
                  'excluded': ','.join(n for n, s in zip(SENSOR_NAMES, self._status) if not s.trusted),
                  'dropped': str(self._dropped)}
        if stamp_ns is not None:
            self._status_stamp_ns = stamp_ns
        msg = status_msg(0.0, name=NODE_NAME, level=level, message=message, values=values)
        msg.header.stamp = ns_to_stamp(self._status_stamp_ns)
        self._pub_status.publish(msg)


def main(args: list[str] | None = None) -> int:
    if help_requested(sys.argv[1:] if args is None else args):
        print(usage(NODE_NAME, __doc__, PARAMS), end='')
        return 0
    return run_node(ForceSensorDriver, args, executor=EXECUTOR)


if __name__ == '__main__':
    sys.exit(main())
