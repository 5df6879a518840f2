"""emg_preprocessor: raw sEMG blocks → RMS envelopes, per-movement triggers (eqs. 21-22), electrode status.

Subscribes /emg/raw (Float64MultiArray blocks, samples × channels, µV; labels t0_ns, dt_ns, channel
names) and runs every accepted block through core.emg_pipeline (band-pass 20-450 Hz [+ notch], RMS
envelope over ``envelope_window``, trigger with hysteresis and minimum on/off times, electrode fault
monitor). For every accepted block it publishes, stamped at the END of the block (t0 + n·dt, so a
10 ms block starting at 0 is stamped 10 ms):

* /emg/envelope: a 1 × channels block (t0_ns = that stamp, dt_ns = the block's duration), the
  envelope after the block's last sample [µV];
* /emg/trigger: JointState, name = movements, position = 1 triggered / 0 not, effort = margin
  min(E_ch / T_ch) over the movement's channels [1] (0 before calibration);
* /emg/status (latched, on change): level OK / WARN (calibrating, calibration failed) / ERROR
  (electrode fault); values: calibration, thresholds_uV, one per channel (ok|flat|rail|mains_hum),
  blocked (movements held off by a fault: their position is 0 whatever their margin),
  dropped_blocks.

Input checks (a bad block is dropped with a throttled warning; nothing is published for it and
the stream state is untouched): layout and labels, channel names (all of config/emg_muscles.yaml,
any column order, none unknown), NaN/inf, sample period (dt_ns must be 1/``sample_rate``).
Block timing (t0_ns against the end of the previous block):

* the previous block again (same t0): ignored, not counted — what a lockstep simulator repeats;
* overlap / duplicate / out of order (t0 earlier by < 1 s): dropped;
* gap ≤ ``max_gap``: processed as if contiguous (the filter sees a small discontinuity), warned;
* gap > ``max_gap``: filter, envelope, fault monitor and triggers are reset (all movements off until
  the envelope window refills; thresholds kept), warned; a rest calibration in progress restarts;
* t0 earlier by ≥ 1 s: a new stream (restarted simulator, looped bag): reset as for a long gap and,
  if the thresholds came from a rest calibration, calibrate again on the new stream's first
  ``calibration_seconds`` (the old thresholds stay in force meanwhile).

Thresholds: parameter ``thresholds`` ('ch=µV,…' for every channel), else the patient profile's
``emg_thresholds`` (``patient_file``), else a rest calibration over the first
``calibration_seconds`` of data (no movement triggers until it succeeds; a failed one is retried on
the next window). Service ``~/recalibrate`` (std_srvs/Trigger) starts a new rest calibration now.
Changing envelope_window, notch_hz, mains_hz, threshold_k, off_fraction, min_on_time or
min_off_time at run time rebuilds the pipeline (stream state reset) and recomputes calibrated
thresholds from the stored rest recording; an invalid value or combination is refused.
"""
from __future__ import annotations

import sys

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from std_srvs.srv import Trigger

from .. import graph
from ..config import load_emg_muscles, load_patient
from ..convert import SampleBlock, block_from_msg, block_msg, ns_to_stamp, parse_thresholds, status_msg, trigger_msg
from ..core.emg_calibration import CalibrationConfig, CalibrationError
from ..core.emg_faults import ChannelFault, FaultConfig
from ..core.emg_filter import EmgFilterConfig
from ..core.emg_margin import movement_margins
from ..core.emg_pipeline import EmgPipeline, EmgPipelineConfig
from ..core.emg_trigger import EmgMuscleMap, TriggerConfig
from ..core.errors import ConfigurationError, InvalidInput
from ..core.rest_window import RestWindow
from ..core.sample_stream import BlockTiming, SampleStreamClock
from .node_help import help_requested, usage
from .rejection import describe_invalid
from .runtime import ParamSpec, RehabNode, run_node

NODE_NAME = 'emg_preprocessor'


def _thresholds_problem(text: str) -> str | None:
    try:
        parse_thresholds(text)
    except ValueError as exc:
        return str(exc)
    return None


def _one_of(*allowed: float):
    return lambda v: None if v in allowed else f'must be one of {", ".join(f"{a:g}" for a in allowed)}'


PIPELINE_PARAMS = ('envelope_window', 'notch_hz', 'mains_hz', 'threshold_k', 'off_fraction', 'min_on_time',
                   'min_off_time')

PARAMS = (
    ParamSpec(name='patient_file', default='', read_only=True,
              description="patient profile YAML (its emg_thresholds, if any, skip calibration); "
                          "'' = config/patient_default.yaml"),
    ParamSpec(name='muscles_file', default='', read_only=True,
              description="channel order and movement map YAML; '' = config/emg_muscles.yaml"),
    ParamSpec(name='calibration_seconds', default=2.0, lo=0.5, hi=600.0, read_only=True,
              description='[s] of data at the start taken as rest for the threshold calibration'),
    ParamSpec(name='sample_rate', default=2000.0, lo=200.0, hi=20000.0, read_only=True,
              description='[Hz] EMG sampling rate; /emg/raw blocks with another dt_ns are dropped'),
    ParamSpec(name='envelope_window', default=0.1, lo=0.01, hi=1.0,
              description='[s] RMS window T (eq. 21)'),
    ParamSpec(name='notch_hz', default=0.0, check=_one_of(0.0, 50.0, 60.0),
              description='[Hz] mains notch: 0 (none), 50 or 60; if set it must equal mains_hz'),
    ParamSpec(name='mains_hz', default=50.0, check=_one_of(50.0, 60.0),
              description='[Hz] mains frequency for the hum detector (50 or 60)'),
    ParamSpec(name='threshold_k', default=5.0, lo=0.0, hi=50.0,
              description='[-] rest calibration: T_ch = max(mean + k·std, 1.5·mean) of the rest envelope'),
    ParamSpec(name='off_fraction', default=0.8, lo=0.05, hi=1.0,
              description='[-] hysteresis: a triggered movement turns off below off_fraction·T_ch'),
    ParamSpec(name='min_on_time', default=0.1, lo=0.0, hi=10.0,
              description='[s] shortest on period of a movement trigger'),
    ParamSpec(name='min_off_time', default=0.05, lo=0.0, hi=10.0,
              description='[s] shortest off period of a movement trigger'),
    ParamSpec(name='full_scale', default=5000.0, lo=1.0, hi=1e7, read_only=True,
              description='[µV] amplifier input range ± (rail fault detection)'),
    ParamSpec(name='thresholds', default='', read_only=True, check=_thresholds_problem,
              description="fixed thresholds 'channel=µV,…' for every channel (skip calibration); '' = none"),
    ParamSpec(name='max_gap', default=0.1, lo=0.0, hi=10.0,
              description='[s] longest gap between blocks processed as contiguous; longer resets the stream'),
)


def pipeline_config(muscles: EmgMuscleMap, values: dict) -> EmgPipelineConfig:
    """The core pipeline's settings from the node's parameter values (ConfigurationError if invalid)."""
    notch = values['notch_hz'] or None
    config = EmgPipelineConfig(
        muscle_map=muscles,
        filter=EmgFilterConfig(sample_rate=values['sample_rate'], notch_hz=notch),
        envelope_window=values['envelope_window'],
        trigger=TriggerConfig(off_fraction=values['off_fraction'], min_on_time=values['min_on_time'],
                              min_off_time=values['min_off_time']),
        faults=FaultConfig(mains_hz=values['mains_hz'], full_scale=values['full_scale']),
        calibration=CalibrationConfig(k=values['threshold_k']))
    needed = config.envelope_window + config.settle_time + config.calibration.min_rest_seconds
    if not values['calibration_seconds'] >= needed:
        raise ConfigurationError('calibration_seconds', values['calibration_seconds'],
                                 f'must be at least {needed:g} s (one envelope window, {config.settle_time:g} s '
                                 f'settling and {config.calibration.min_rest_seconds:g} s of usable rest)')
    return config


class EmgPreprocessor(RehabNode):
    """/emg/raw → core EmgPipeline → /emg/envelope, /emg/trigger, /emg/status."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self._values = self.declare_params(PARAMS)
        self._muscles = load_emg_muscles(self._values['muscles_file'] or None)
        self._pipeline = EmgPipeline(pipeline_config(self._muscles, self._values))
        self._mask = self._muscles.mask()
        fs = self._values['sample_rate']
        self._dt_ns = int(round(1e9 / fs))
        self._rest = RestWindow(self._values['calibration_seconds'], fs, self._pipeline.n_channels)
        self._rest_recording: np.ndarray | None = None
        self._source, fixed = self._fixed_thresholds()   # sets them on the pipeline
        self._calibrating = fixed is None
        self._calibration = 'calibrating' if self._calibrating else f'fixed ({self._source})'
        self._stream = SampleStreamClock()
        self._dropped = 0
        self._last_status = None
        self._blocked: tuple[str, ...] = ()
        self._faults = (ChannelFault.OK,) * self._pipeline.n_channels

        self._pub_envelope = self.create_publisher(graph.EMG_ENVELOPE.msg_class(), graph.EMG_ENVELOPE.name,
                                                   graph.EMG_ENVELOPE.qos.publisher())
        self._pub_trigger = self.create_publisher(graph.EMG_TRIGGER.msg_class(), graph.EMG_TRIGGER.name,
                                                  graph.EMG_TRIGGER.qos.publisher())
        self._pub_status = self.create_publisher(graph.EMG_STATUS.msg_class(), graph.EMG_STATUS.name,
                                                 graph.EMG_STATUS.qos.publisher())
        # Sim time (lockstep): nothing waits for this node in passive mode, so the simulator can run ahead;
        # a deep queue makes it lag instead of losing blocks (which would change the run). Real time: the
        # contract's depth — a late block is worth less than the next one.
        self.create_subscription(graph.EMG_RAW.msg_class(), graph.EMG_RAW.name, self._on_raw,
                                 self.reader_qos(graph.EMG_RAW))
        self.create_service(Trigger, '~/recalibrate', self._on_recalibrate)
        # Registered after declaring: rclpy runs on-set callbacks during declaration too.
        self.add_on_set_parameters_callback(self._check_change)
        self.add_post_set_parameters_callback(self._apply_change)
        self._publish_status(0)
        self.get_logger().info(f'{len(self._pipeline.channels)} channels, {len(self._pipeline.movements)} movements, '
                               f'thresholds: {self._calibration}')

    # -- thresholds ------------------------------------------------------------------------------
    def _fixed_thresholds(self) -> tuple[str, dict[str, float] | None]:
        text = self._values['thresholds']
        if text:
            source, thresholds = 'parameter', parse_thresholds(text)
        else:
            patient = load_patient(self._values['patient_file'] or None)
            if not patient.emg_thresholds:
                return 'calibration', None
            source, thresholds = 'patient profile', dict(patient.emg_thresholds)
        try:
            self._pipeline.set_thresholds(thresholds)
        except InvalidInput as exc:
            raise ConfigurationError('thresholds' if source == 'parameter' else 'patient_file', thresholds,
                                     f'{source} thresholds: {exc.why}') from None
        return source, thresholds

    def _start_calibration(self, why: str) -> None:
        self._rest.restart()
        self._calibrating = True
        self._source = 'calibration'
        self._calibration = f'calibrating ({why})'

    def _collect_rest(self, x: np.ndarray) -> None:
        if not self._rest.add(x):
            return
        rest = self._rest.data
        try:
            thresholds = self._pipeline.calibrate(rest)
        except CalibrationError as exc:
            self._calibration = f'failed: {exc} (retrying)'
            self.get_logger().error(f'{exc}; retrying on the next {self._values["calibration_seconds"]:g} s')
            self._rest.restart()
            return
        self._rest_recording, self._calibrating, self._calibration = rest, False, 'done'
        self.get_logger().info('rest calibration done: ' + _thresholds_text(self._pipeline.channels, thresholds))

    def _on_recalibrate(self, request, response):
        self._start_calibration('requested')
        response.success = True
        response.message = (f'recalibrating on the next {self._values["calibration_seconds"]:g} s of data '
                            '(keep the patient relaxed); the old thresholds apply until then')
        self.get_logger().info(response.message)
        return response

    # -- blocks ----------------------------------------------------------------------------------
    def _drop(self, key: str, text: str) -> None:
        self._dropped += 1
        self.warn_throttled(key, f'/emg/raw block dropped: {text}')

    def _on_raw(self, msg) -> None:
        try:
            block = block_from_msg(msg, channels=self._pipeline.channels)
            if block.dt_ns != self._dt_ns:
                raise InvalidInput('dt_ns', block.dt_ns, f'the sample period must be {self._dt_ns} ns '
                                                         f'(sample_rate {self._values["sample_rate"]:g} Hz)')
        except InvalidInput as exc:
            self._drop('invalid', describe_invalid(exc))
            self._publish_status(None)
            return
        if not self._accept_timing(block):
            self._publish_status(None)
            return
        n = block.data.shape[0]
        self._stream.accept(block.t0_ns, block.dt_ns, n)
        if self._calibrating:
            self._collect_rest(block.data)
        result = self._pipeline.process(block.data)
        stamp_ns = block.t0_ns + n * block.dt_ns
        self._publish_outputs(stamp_ns, n * block.dt_ns, result)

    def _accept_timing(self, block: SampleBlock) -> bool:
        """Apply the block-timing policy (module docstring); False: drop the block."""
        verdict = self._stream.check(block.t0_ns, block.dt_ns)
        ms = verdict.gap_ns / 1e6
        if verdict.timing is BlockTiming.REPEAT:
            return False                          # the previous block sent again: nothing new, no error
        if verdict.timing is BlockTiming.OVERLAP:
            self._drop('overlap', f't0_ns={block.t0_ns} starts {-ms:.3f} ms before the previous block ended '
                                  '(duplicate or out of order)')
            return False
        if verdict.timing is BlockTiming.RESTART:
            self._pipeline.reset()
            recal = self._source == 'calibration'
            if recal:
                self._start_calibration('new stream')
            self.warn_throttled('restart', f'/emg/raw: t0 jumped back {-ms / 1e3:.3f} s: new stream, filter, '
                                           'envelope, faults and triggers reset'
                                           + ('; calibrating again' if recal else ''))
        elif verdict.timing is BlockTiming.GAP:
            if verdict.gap_ns <= self._values['max_gap'] * 1e9:
                self.warn_throttled('gap', f'/emg/raw: {ms:.3f} ms of samples missing before t0_ns={block.t0_ns}; '
                                           'processed as contiguous')
            else:
                self._pipeline.reset()
                if self._calibrating:
                    self._rest.restart()
                self.warn_throttled('gap', f'/emg/raw: {ms:.3f} ms of samples missing (> max_gap): filter, '
                                           'envelope, faults and triggers reset (all movements off until the '
                                           'window refills)' + ('; rest window restarted' if self._calibrating else ''))
        return True

    def _publish_outputs(self, stamp_ns: int, duration_ns: int, result) -> None:
        envelope = result.envelope[-1]
        env_msg = block_msg(SampleBlock(t0_ns=stamp_ns, dt_ns=duration_ns, channels=self._pipeline.channels,
                                        data=envelope[None, :]))
        margins = movement_margins(envelope, self._pipeline.thresholds, self._mask)
        trig_msg = trigger_msg(0.0, self._pipeline.movements, result.trigger[-1], margins)
        trig_msg.header.stamp = ns_to_stamp(stamp_ns)
        self._pub_envelope.publish(env_msg)
        self._pub_trigger.publish(trig_msg)
        self._faults = result.faults
        self._blocked = tuple(m for m, b in zip(self._pipeline.movements, result.blocked[-1]) if b)
        if any(f is not ChannelFault.OK for f in result.faults):
            self.warn_throttled('fault', 'electrode fault: ' + ', '.join(
                f'{c} {f.name.lower()}' for c, f in zip(self._pipeline.channels, result.faults)
                if f is not ChannelFault.OK) + (f'; blocked: {", ".join(self._blocked)}' if self._blocked else ''), 5.0)
        self._publish_status(stamp_ns)

    def _publish_status(self, stamp_ns: int | None) -> None:
        """Publish /emg/status if anything in it changed (``stamp_ns`` None: keep the last stamp)."""
        faulty = [f'{c} {f.name.lower()}' for c, f in zip(self._pipeline.channels, self._faults)
                  if f is not ChannelFault.OK]
        if faulty:
            level, message = 2, 'electrode fault: ' + ', '.join(faulty)
        elif self._calibrating or self._calibration.startswith('failed'):
            level, message = 1, f'thresholds: {self._calibration}'
        else:
            level, message = 0, f'ok, thresholds: {self._calibration}'
        thresholds = self._pipeline.thresholds
        values = {'calibration': self._calibration,
                  'thresholds_uV': '' if thresholds is None else _thresholds_text(self._pipeline.channels, thresholds),
                  **{c: f.name.lower() for c, f in zip(self._pipeline.channels, self._faults)},
                  'blocked': ','.join(self._blocked), 'dropped_blocks': str(self._dropped)}
        key = (level, message, tuple(values.items()))
        if key == self._last_status:
            return
        self._last_status = key
        if stamp_ns is not None:
            self._status_stamp_ns = stamp_ns
        msg = status_msg(0.0, name=NODE_NAME, level=level, message=message, values=values)
        msg.header.stamp = ns_to_stamp(getattr(self, '_status_stamp_ns', 0))
        self._pub_status.publish(msg)

    # -- parameters ------------------------------------------------------------------------------
    def _candidate(self, params) -> dict:
        values = dict(self._values)
        for p in params:
            if p.name in values:
                values[p.name] = float(p.value) if isinstance(self._values[p.name], float) else p.value
        return values

    def _check_change(self, params) -> SetParametersResult:
        if not any(p.name in PIPELINE_PARAMS for p in params):
            return SetParametersResult(successful=True)
        try:
            pipeline_config(self._muscles, self._candidate(params))
        except (ConfigurationError, InvalidInput, TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _apply_change(self, params) -> None:
        rebuild = any(p.name in PIPELINE_PARAMS for p in params)
        self._values = self._candidate(params)
        if not rebuild:
            return
        pipeline = EmgPipeline(pipeline_config(self._muscles, self._values))
        old = self._pipeline.thresholds
        if self._source == 'calibration' and self._rest_recording is not None and not self._calibrating:
            try:
                pipeline.calibrate(self._rest_recording)
            except CalibrationError as exc:
                self.get_logger().error(f'{exc}: calibrating again on the next rest window')
                self._start_calibration('after a parameter change')
                if old is not None:
                    pipeline.set_thresholds(old)
        elif old is not None:
            pipeline.set_thresholds(old)
        self._pipeline = pipeline
        self.get_logger().info('parameters changed (' + ', '.join(f'{p.name}={p.value!r}' for p in params)
                               + '): pipeline rebuilt, stream state reset')
        self._publish_status(None)


def _thresholds_text(channels, thresholds) -> str:
    return ','.join(f'{c}={t:.4g}' for c, t in zip(channels, thresholds))


def main(args: list[str] | None = None) -> int:
    if help_requested(sys.argv[1:] if args is None else args):
        print(usage(NODE_NAME, __doc__, PARAMS), end='')
        return 0
    return run_node(EmgPreprocessor, args, executor='events')


if __name__ == '__main__':
    sys.exit(main())
