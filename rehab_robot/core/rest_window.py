"""The rest window of a sample stream: its first ``seconds`` of samples, kept for a calibration.

The EMG thresholds (paper §IV.C.2) and the force sensors' tare are both computed from the first
seconds of a session, while the patient is relaxed. The window is counted in samples
(``round(seconds · sample_rate)``), i.e. seconds of data, whatever the block sizes and whatever
wall time the blocks took to arrive; rows beyond the window are not taken.
"""
from __future__ import annotations

import numpy as np

from .errors import ConfigurationError, InvalidInput


class RestWindow:
    """Collects the first ``seconds`` [s] of a ``sample_rate`` [Hz] stream of (n, n_channels) blocks."""

    def __init__(self, seconds: float, sample_rate: float, n_channels: int):
        if not 0.0 < seconds <= 3600.0:
            raise ConfigurationError('rest window seconds', seconds, 'must be within (0, 3600] s')
        if not 0.0 < sample_rate <= 1e6:
            raise ConfigurationError('sample_rate', sample_rate, 'must be within (0, 1e6] Hz')
        self.n_needed = max(1, int(round(seconds * sample_rate)))
        self._data = np.empty((self.n_needed, n_channels))
        self._fill = 0

    @property
    def complete(self) -> bool:
        return self._fill == self.n_needed

    @property
    def remaining(self) -> int:
        """Samples still needed."""
        return self.n_needed - self._fill

    @property
    def data(self) -> np.ndarray:
        """The samples collected so far (a copy), shape (n, n_channels)."""
        return self._data[:self._fill].copy()

    def restart(self) -> None:
        """Empty the window (a new rest period starts with the next block)."""
        self._fill = 0

    def add(self, block) -> bool:
        """Take the rows of ``block`` (n, n_channels) the window still needs; True once complete."""
        x = np.asarray(block, dtype=float)
        if x.ndim != 2 or x.shape[1] != self._data.shape[1]:
            raise InvalidInput('rest window block shape', x.shape, f'must be (n, {self._data.shape[1]})')
        take = min(self.remaining, x.shape[0])
        self._data[self._fill:self._fill + take] = x[:take]
        self._fill += take
        return self.complete
