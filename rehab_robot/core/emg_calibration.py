"""Rest calibration of each channel's trigger threshold T_ch from relaxed-muscle EMG (paper §IV.C.2).

The paper takes "the EMG noise level measured during the resting state" as the threshold. A threshold
equal to the rest level would be crossed half the time at rest, so we use

    T_ch = max( mean(E_rest) + k · std(E_rest),  min_ratio · mean(E_rest) )

over the rest envelope E_rest (after its first window and the filter's settling are discarded).
k = 5 keeps the false-trigger rate negligible for a 100 ms window (the rest envelope is ≈ Gaussian
with ≈ 8 % relative spread; the chi-square tail at +5σ is ~1e-7 per window) — if std is known. From
the 2 s rest window of a session it is not: the 100 ms envelope has only ~18 independent windows in
it, so std is uncertain by ~±17 % and mean + 5·std can sit at +4σ of the true spread. Measured on
the synthesizer's rest EMG (8 channels, 8 movements, 2 s calibration, 60 s rest, 8 seeds): a floor
of 1.25·mean gave 4 false triggers in 2 of the 8 runs, 1.5·mean none. So ``min_ratio`` = 1.5: a
threshold a voluntary contraction (the envelope rises to several times rest) still crosses early,
and the guard against a rest recording so smooth that mean + k·std sits on top of the mean.

A rest recording is refused when it is too short, when a channel is flat (no electrode signal: a
zero threshold would trigger on anything), or when it is not at rest: the recording is cut into
``n_segments`` parts and a channel whose segment means differ by more than ``max_segment_ratio``
was contracting (or its electrode moved) during "rest".
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError, RehabRobotError


class CalibrationError(RehabRobotError, ValueError):
    """The rest recording cannot give thresholds; ``channel`` names the culprit when there is one."""

    def __init__(self, why: str, *, channel: str | None = None, **values: object):
        self.why = why
        self.channel = channel
        self.values = values
        detail = ', '.join(f'{k}={v:.4g}' if isinstance(v, float) else f'{k}={v!r}' for k, v in values.items())
        where = f'channel {channel}: ' if channel else ''
        super().__init__(f'rest calibration: {where}{why}' + (f' ({detail})' if detail else ''))


@dataclass(frozen=True, kw_only=True)
class CalibrationConfig:
    """``k`` [-] std multiplier; ``min_ratio`` [-] floor as a multiple of the rest mean;
    ``min_rest_seconds`` [s] of usable envelope required; ``flat_rms`` [µV] rest envelope mean below
    which a channel counts as flat; ``n_segments`` and ``max_segment_ratio`` [-] the at-rest test."""
    k: float = 5.0
    min_ratio: float = 1.5
    min_rest_seconds: float = 1.0
    flat_rms: float = 0.2
    n_segments: int = 4
    max_segment_ratio: float = 2.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.k <= 50.0:
            raise ConfigurationError('k', self.k, 'must be within [0, 50]')
        if not 1.0 <= self.min_ratio <= 100.0:
            raise ConfigurationError('min_ratio', self.min_ratio, 'must be within [1, 100]')
        if not 0.1 <= self.min_rest_seconds <= 600.0:
            raise ConfigurationError('min_rest_seconds', self.min_rest_seconds, 'must be within [0.1, 600] s')
        if not 0.0 <= self.flat_rms <= 100.0:
            raise ConfigurationError('flat_rms', self.flat_rms, 'must be within [0, 100] µV')
        if not isinstance(self.n_segments, int) or not 2 <= self.n_segments <= 100:
            raise ConfigurationError('n_segments', self.n_segments, 'must be an integer within [2, 100]')
        if not 1.0 < self.max_segment_ratio <= 100.0:
            raise ConfigurationError('max_segment_ratio', self.max_segment_ratio, 'must be within (1, 100]')


def rest_thresholds(envelope: np.ndarray, sample_rate: float, channels: tuple[str, ...],
                    config: CalibrationConfig = CalibrationConfig()) -> np.ndarray:
    """Thresholds T_ch [µV], shape (n_channels,), from a settled rest envelope [µV] (n, n_channels).

    ``envelope`` must already exclude the start-up (first window, filter settling); raises
    CalibrationError when it is too short, a channel is flat, or a channel was not at rest.
    """
    env = np.asarray(envelope, dtype=float)
    if env.ndim != 2 or env.shape[1] != len(channels):
        raise CalibrationError(f'rest envelope must have shape (n, {len(channels)})', shape=env.shape)
    seconds = env.shape[0] / sample_rate
    if not seconds >= config.min_rest_seconds:
        raise CalibrationError('rest recording too short', usable_seconds=seconds,
                               required_seconds=config.min_rest_seconds)
    if not np.isfinite(env).all():
        raise CalibrationError('rest envelope is not finite')
    mean = env.mean(axis=0)
    std = env.std(axis=0)
    segments = np.array([s.mean(axis=0) for s in np.array_split(env, config.n_segments)])
    for i, name in enumerate(channels):
        if not mean[i] >= config.flat_rms:
            raise CalibrationError('no signal at rest (flat line: check the electrode)', channel=name,
                                   rest_rms_uV=float(mean[i]), flat_below_uV=config.flat_rms)
        with np.errstate(divide='ignore'):
            ratio = segments[:, i].max() / segments[:, i].min()
        if not ratio <= config.max_segment_ratio:
            raise CalibrationError('not at rest (the envelope changes during the rest recording)',
                                   channel=name, segment_ratio=float(ratio),
                                   allowed=config.max_segment_ratio)
    return np.maximum(mean + config.k * std, config.min_ratio * mean)
