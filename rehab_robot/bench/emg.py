"""`rehab-robot bench emg`: real-time factor of the EMG pipeline, 8 channels at 2 kHz.

The node's block is 20 samples (10 ms: one envelope/trigger message per 100 Hz period); other block
sizes show the per-call overhead (1 sample) and the throughput limit (1 s blocks). The signal is
synthetic sEMG with bursts on every channel (≈ 25 % of the time active) and 50 Hz hum, so the
trigger's transition path is exercised, not only its at-rest shortcut. Also measured in the same run:
the band-pass as one ``scipy.signal.sosfilt`` call per block versus the block-matrix cascade the
pipeline uses, and the onset latency of the triggers on this signal.
"""
from __future__ import annotations

import time

import numpy as np
from scipy import signal

from rehab_robot.core.emg_faults import FaultConfig
from rehab_robot.core.emg_filter import EmgBandpass, EmgFilterConfig
from rehab_robot.core.emg_pipeline import EmgPipeline, EmgPipelineConfig
from rehab_robot.core.emg_synth import EmgSynthesizer
from rehab_robot.core.emg_trigger import EmgMuscleMap, Movement

FS = 2000.0
N_CHANNELS = 8
NODE_BLOCK = 20
BLOCKS = (1, 5, NODE_BLOCK, 100, 2000)
REST = 5.0  # [µV]


def _muscle_map() -> EmgMuscleMap:
    channels = tuple(f'ch{i}' for i in range(N_CHANNELS))
    pairs = [(channels[i], channels[(i + 1) % N_CHANNELS]) for i in range(0, N_CHANNELS, 2)]
    movements = [Movement(name=f'single{i}', channels=(c,)) for i, c in enumerate(channels[::2])]
    movements += [Movement(name=f'pair{i}', channels=p) for i, p in enumerate(pairs)]
    return EmgMuscleMap(channels=channels, movements=tuple(movements))


def _signal(seconds: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rest recording, test signal, burst onsets [sample] on channel 0) with 5× bursts."""
    synth = EmgSynthesizer(n_channels=N_CHANNELS, sample_rate=FS, hum_amplitude=10.0, dc_offset=100.0, seed=seed)
    rest = synth.generate(np.full((int(2 * FS), N_CHANNELS), REST))
    n = int(seconds * FS)
    profile = np.full((n, N_CHANNELS), REST)
    period, on = int(2.0 * FS), int(0.5 * FS)
    onsets = np.arange(int(0.5 * FS), n - on, period)
    for ch in range(N_CHANNELS):
        for s in onsets + (ch % 4) * int(0.1 * FS):
            profile[s:s + on, ch] = 5 * REST
    return rest, synth.generate(profile), onsets


def _pipeline(rest: np.ndarray) -> EmgPipeline:
    p = EmgPipeline(EmgPipelineConfig(muscle_map=_muscle_map(), filter=EmgFilterConfig(notch_hz=50.0),
                                      faults=FaultConfig(mains_hz=50.0)))
    p.calibrate(rest)
    return p


def _best_time(fn, repeats: int) -> float:
    best = float('inf')
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _stream(pipeline: EmgPipeline, x: np.ndarray, block: int) -> list:
    pipeline.reset()
    return [pipeline.process(x[i:i + block]) for i in range(0, x.shape[0], block)]


def _sosfilt_vs_block_matrix(x: np.ndarray, repeats: int) -> dict:
    cfg = EmgFilterConfig(notch_hz=50.0)
    bandpass = EmgBandpass(cfg, N_CHANNELS)
    zi = np.zeros((bandpass.sos.shape[0], 2, N_CHANNELS))
    blocks = [x[i:i + NODE_BLOCK] for i in range(0, x.shape[0], NODE_BLOCK)]

    def with_sosfilt():
        z = zi
        for b in blocks:
            _, z = signal.sosfilt(bandpass.sos, b, axis=0, zi=z)

    def with_block_matrix():
        bandpass.reset()
        for b in blocks:
            bandpass.process_checked(b)

    t_sos = _best_time(with_sosfilt, repeats) / len(blocks)
    t_mat = _best_time(with_block_matrix, repeats) / len(blocks)
    return {'sosfilt_us_per_block': round(t_sos * 1e6, 2), 'block_matrix_us_per_block': round(t_mat * 1e6, 2),
            'speedup': round(t_sos / t_mat, 1)}


def run(quick: bool = False) -> dict:
    seconds = 10.0 if quick else 60.0
    repeats = 1 if quick else 3
    rest, x, onsets = _signal(seconds)
    pipeline = _pipeline(rest)
    by_block = {}
    for block in BLOCKS:
        span = x if block >= 5 else x[:int(min(seconds, 10.0) * FS)]   # 1-sample blocks: 10 s is enough
        elapsed = _best_time(lambda: _stream(pipeline, span, block), repeats)
        audio_seconds = span.shape[0] / FS
        by_block[str(block)] = {'block_ms': block / FS * 1e3, 'us_per_block': round(elapsed / (span.shape[0] / block) * 1e6, 2),
                                'real_time_factor': round(audio_seconds / elapsed, 1)}
    results = _stream(pipeline, x, NODE_BLOCK)
    trigger = np.concatenate([r.trigger for r in results])
    latency = [np.flatnonzero(trigger[s:s + int(0.5 * FS), 0])[:1] for s in onsets]
    found = [int(v[0]) / FS * 1e3 for v in latency if v.size]
    return {
        'benchmark': 'emg',
        'channels': N_CHANNELS, 'sample_rate_hz': FS, 'signal_seconds': seconds,
        'node_block_samples': NODE_BLOCK,
        'real_time_factor_node_block': by_block[str(NODE_BLOCK)]['real_time_factor'],
        'target_real_time_factor': 200,
        'by_block_size': by_block,
        'bandpass_per_node_block': _sosfilt_vs_block_matrix(x, repeats),
        'trigger_onset_ms_5x_burst': {'median': round(float(np.median(found)), 2) if found else None,
                                      'max': round(max(found), 2) if found else None,
                                      'bursts': len(onsets), 'detected': len(found)},
    }
