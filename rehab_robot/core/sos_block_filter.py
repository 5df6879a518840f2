"""A multi-channel SOS cascade run block-wise as one matrix product per block.

``scipy.signal.sosfilt`` costs ≈ 25-40 µs per call in its Python wrapper whatever the block, which
alone eats the whole budget of a 10 ms, 8-channel block at 200× real time. The filter is linear and
time-invariant, so a block of n samples maps (state, inputs) to (outputs, next state) by a fixed
matrix M_n built once from the cascade's state-space form:

    [ y_0 … y_{n-1} ; z_n ] = M_n · [ z_0 ; x_0 … x_{n-1} ],   M_n = [[O_n, T_n], [A^n, K_n]]

with O_n rows C·A^i, T_n the lower-triangular Toeplitz matrix of the impulse response
(h_0 = D, h_m = C·A^(m-1)·B) and K_n columns A^(n-1-j)·B. All channels go through the same product.
The state z is sosfilt's ``zi`` for one channel flattened (section-major, two delays per section, the
transposed direct form II that sosfilt uses), so ``sosfilt_zi`` initial states carry over.
Blocks longer than ``max_chunk`` are cut into chunks; matrices are cached for a few block sizes.
"""
from __future__ import annotations

import numpy as np


def cascade_state_space(sos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(A, B, C, D) of an SOS cascade in sosfilt's transposed direct form II, state = zi.ravel()."""
    sos = np.asarray(sos, dtype=float)
    n_sec = sos.shape[0]
    n_state = 2 * n_sec
    a_mat = np.zeros((n_state, n_state))
    b_vec = np.zeros(n_state)
    c_in = np.zeros(n_state)   # the section's input u_k = c_in · z + d_in · x
    d_in = 1.0
    for k, (b0, b1, b2, a0, a1, a2) in enumerate(sos):
        b0, b1, b2, a1, a2 = b0 / a0, b1 / a0, b2 / a0, a1 / a0, a2 / a0
        i1, i2 = 2 * k, 2 * k + 1
        e1 = np.zeros(n_state)
        e1[i1] = 1.0
        e2 = np.zeros(n_state)
        e2[i2] = 1.0
        # y = b0·u + z1;  z1' = b1·u − a1·y + z2;  z2' = b2·u − a2·y
        a_mat[i1] = (b1 - a1 * b0) * c_in - a1 * e1 + e2
        b_vec[i1] = (b1 - a1 * b0) * d_in
        a_mat[i2] = (b2 - a2 * b0) * c_in - a2 * e1
        b_vec[i2] = (b2 - a2 * b0) * d_in
        c_in, d_in = b0 * c_in + e1, b0 * d_in
    return a_mat, b_vec, c_in, d_in


def block_matrix(a_mat: np.ndarray, b_vec: np.ndarray, c_vec: np.ndarray, d: float, n: int) -> np.ndarray:
    """M_n of shape (n + S, S + n) mapping [z_0; x_0…x_{n-1}] to [y_0…y_{n-1}; z_n]."""
    s = a_mat.shape[0]
    powers = np.empty((n + 1, s, s))
    powers[0] = np.eye(s)
    for i in range(1, n + 1):
        powers[i] = a_mat @ powers[i - 1]
    h = np.empty(n)
    h[0] = d
    if n > 1:
        h[1:] = (powers[:n - 1] @ b_vec) @ c_vec
    m = np.zeros((n + s, s + n))
    m[:n, :s] = c_vec @ powers[:n]                                  # O_n: rows C·A^i
    lag = np.arange(n)[:, None] - np.arange(n)[None, :]
    m[:n, s:] = np.where(lag >= 0, h[np.clip(lag, 0, None)], 0.0)   # T_n
    m[n:, :s] = powers[n]
    m[n:, s:] = (powers[n - 1::-1] @ b_vec).T                      # K_n: columns A^(n-1-j)·B
    return m


class SosBlockFilter:
    """Stateful SOS cascade over (n_samples, n_channels) blocks; same output as sosfilt with kept zi."""

    def __init__(self, sos: np.ndarray, n_channels: int, *, max_chunk: int = 128, cache_size: int = 16):
        self.sos = np.asarray(sos, dtype=float)
        self.n_channels = n_channels
        self.max_chunk = max_chunk
        self._cache_size = cache_size
        self._ss = cascade_state_space(self.sos)
        self.n_state = self._ss[0].shape[0]
        self._cache: dict[int, np.ndarray] = {}
        self.state = np.zeros((self.n_state, n_channels))

    def set_state(self, zi: np.ndarray) -> None:
        """Set the state from sosfilt's layout (n_sections, 2, n_channels)."""
        self.state = np.asarray(zi, dtype=float).reshape(self.n_state, self.n_channels).copy()

    def _matrix(self, n: int) -> np.ndarray:
        m = self._cache.get(n)
        if m is None:
            if len(self._cache) >= self._cache_size:
                del self._cache[next(iter(self._cache))]
            m = self._cache[n] = block_matrix(*self._ss, n)
        return m

    def process(self, x: np.ndarray) -> np.ndarray:
        """Filter a block x, shape (n, n_channels), n ≥ 0; the state carries over to the next."""
        n = x.shape[0]
        if n <= self.max_chunk:
            return self._chunk(x)
        return np.concatenate([self._chunk(x[i:i + self.max_chunk]) for i in range(0, n, self.max_chunk)])

    def _chunk(self, x: np.ndarray) -> np.ndarray:
        n = x.shape[0]
        if n == 0:
            return np.empty_like(x)
        out = self._matrix(n) @ np.concatenate((self.state, x))
        self.state = out[n:]
        return out[:n]
