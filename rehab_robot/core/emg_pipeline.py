"""The EMG pipeline of the exoskeleton (paper §IV.C): raw sEMG blocks → envelopes and triggers.

    raw [µV] ─┬─ band-pass (+ notch) ── RMS envelope (eq. 21) ── trigger (eq. 22) ─→ TC_mov
              └─ electrode fault monitor ── blocked movements ───────┘

One streaming object for the ``emg_preprocessor`` node and the offline ``rehab-robot emg`` command:
feed it (n_samples, n_channels) blocks of any size n ≥ 0 and it returns, per sample of the block,
the envelope of each channel, the trigger state and blocked flag of each movement, and the fault of
each channel after the block. The outputs do not depend on how the stream is cut into blocks.
Thresholds come from ``calibrate`` (rest EMG) or ``set_thresholds``; until then no movement triggers.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .emg_calibration import CalibrationConfig, CalibrationError, rest_thresholds
from .emg_envelope import RmsEnvelope
from .emg_faults import ChannelFault, FaultConfig, FaultMonitor
from .emg_filter import EmgBandpass, EmgFilterConfig, check_block
from .emg_trigger import EmgMuscleMap, MovementTrigger, TriggerConfig
from .errors import ConfigurationError, InvalidInput


@dataclass(frozen=True, kw_only=True)
class EmgPipelineConfig:
    """The whole pipeline's settings. ``envelope_window`` [s] is T of eq. 21; ``settle_time`` [s] is
    discarded from a rest recording after the first full window before thresholds are computed."""
    muscle_map: EmgMuscleMap
    filter: EmgFilterConfig = field(default_factory=EmgFilterConfig)
    envelope_window: float = 0.1
    trigger: TriggerConfig = field(default_factory=TriggerConfig)
    faults: FaultConfig = field(default_factory=FaultConfig)
    calibration: CalibrationConfig = field(default_factory=CalibrationConfig)
    settle_time: float = 0.1

    def __post_init__(self) -> None:
        notch = self.filter.notch_hz
        if notch is not None and notch != self.faults.mains_hz:
            raise ConfigurationError('faults.mains_hz', self.faults.mains_hz,
                                     f'must equal the notch frequency ({notch} Hz): one mains per site')
        if not 0.0 <= self.settle_time <= 10.0:
            raise ConfigurationError('settle_time', self.settle_time, 'must be within [0, 10] s')

    @property
    def sample_rate(self) -> float:
        return self.filter.sample_rate


@dataclass(frozen=True, kw_only=True)
class EmgBlockResult:
    """What one block gave. Rows are the block's samples, ``start_sample`` the stream index of the
    first. ``envelope`` [µV] (n, n_channels); ``trigger`` and ``blocked`` (n, n_movements) bool;
    ``faults`` each channel's fault after the block; ``calibrated`` whether thresholds are set."""
    start_sample: int
    envelope: np.ndarray
    trigger: np.ndarray
    blocked: np.ndarray
    faults: tuple[ChannelFault, ...]
    calibrated: bool


class EmgPipeline:
    """Streaming filter → envelope → trigger with fault monitoring (paper eqs. 21-22)."""

    def __init__(self, config: EmgPipelineConfig):
        self.config = config
        n_ch = len(config.muscle_map.channels)
        self.n_channels = n_ch
        self._bandpass = EmgBandpass(config.filter, n_ch)
        self._envelope = RmsEnvelope(config.envelope_window, config.sample_rate, n_ch)
        self._faults = FaultMonitor(config.faults, config.sample_rate, n_ch)
        self._trigger = MovementTrigger(config.muscle_map, config.trigger, config.sample_rate)
        self._fault_mask = config.muscle_map.mask()
        self._n = 0

    @property
    def channels(self) -> tuple[str, ...]:
        return self.config.muscle_map.channels

    @property
    def movements(self) -> tuple[str, ...]:
        return self.config.muscle_map.movement_names

    @property
    def thresholds(self) -> np.ndarray | None:
        """T_ch [µV] per channel, or None before calibration."""
        t = self._trigger.thresholds
        return None if t is None else t.copy()

    def reset(self) -> None:
        """Forget the stream (filter, envelope, faults, trigger states); thresholds are kept."""
        for part in (self._bandpass, self._envelope, self._faults, self._trigger):
            part.reset()
        self._n = 0

    def set_thresholds(self, thresholds) -> None:
        """Set T_ch [µV]: a sequence in channel order, a mapping channel name → µV covering every
        channel, or None (disarm: no movement triggers)."""
        if isinstance(thresholds, Mapping):
            missing = [c for c in self.channels if c not in thresholds]
            extra = sorted(set(thresholds) - set(self.channels))
            if missing or extra:
                raise InvalidInput('EMG thresholds', dict(thresholds),
                                   f'need exactly the channels {self.channels} '
                                   f'(missing {missing}, unknown {extra})')
            thresholds = [thresholds[c] for c in self.channels]
        self._trigger.set_thresholds(thresholds)

    def calibrate(self, rest_raw) -> np.ndarray:
        """Set and return the thresholds T_ch [µV] from a raw rest recording [µV] (n, n_channels).

        The recording runs through fresh copies of the filter and envelope (the stream's state is
        untouched); its first window and ``settle_time`` are dropped. Raises CalibrationError.
        """
        x = check_block(rest_raw, self.n_channels)
        env = RmsEnvelope(self.config.envelope_window, self.config.sample_rate, self.n_channels)
        envelope = env.process(EmgBandpass(self.config.filter, self.n_channels).process(x))
        settle = env.n_window + int(round(self.config.settle_time * self.config.sample_rate))
        if x.shape[0] <= settle:
            raise CalibrationError('rest recording too short', seconds=x.shape[0] / self.config.sample_rate,
                                   required_seconds=(settle / self.config.sample_rate
                                                     + self.config.calibration.min_rest_seconds))
        thresholds = rest_thresholds(envelope[settle:], self.config.sample_rate, self.channels,
                                     self.config.calibration)
        self.set_thresholds(thresholds)
        return thresholds

    def process(self, block) -> EmgBlockResult:
        """Run one raw block [µV], shape (n, n_channels), n ≥ 0, through the pipeline (eqs. 21-22).

        A rejected block (InvalidInput: wrong shape, non-finite samples) leaves the state untouched.
        """
        x = check_block(block, self.n_channels)
        codes = self._faults.process(x)
        envelope = self._envelope.process_checked(self._bandpass.process_checked(x))
        if codes.any():
            blocked = (codes != ChannelFault.OK) @ self._fault_mask > 0.0
        else:
            blocked = np.zeros((x.shape[0], self._fault_mask.shape[1]), dtype=bool)
        trigger = self._trigger.process(envelope, blocked)
        start, self._n = self._n, self._n + x.shape[0]
        return EmgBlockResult(start_sample=start, envelope=envelope, trigger=trigger, blocked=blocked,
                              faults=self._faults.faults, calibrated=self._trigger.thresholds is not None)
