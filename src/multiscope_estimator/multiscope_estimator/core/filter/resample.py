"""The one resampler (low-variance, systematic: weights to indices) and the effective sample size of weights.

Thrun, Burgard and Fox, Probabilistic Robotics (2005), Table 4.4, written 0-based: ``u_m = (r + m) / M`` for
``m = 0 .. M-1`` with ``r ~ U[0, 1)``. (The SCOPE reference used the 1-based ``r + (m - 1) / M`` with 0-based m, which
returns the first particle twice and the last never under equal weights.)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def low_variance_resample(
    weights: NDArray[np.float64], rng: np.random.Generator, n: int | None = None
) -> NDArray[np.intp]:
    """Indices drawn by low-variance resampling along the last axis of ``weights``.

    Args:
        weights: (..., M) non-negative weights; each row is normalised here (an all-zero row is treated as uniform).
        rng: the random generator (one offset per row).
        n: number of draws per row (default M).

    Returns:
        (..., n) indices into the last axis, sorted ascending within each row.

    """
    w = np.asarray(weights, dtype=np.float64)
    m = w.shape[-1]
    n = m if n is None else n
    total = w.sum(axis=-1, keepdims=True)
    w = np.where(total > 0, w / np.where(total > 0, total, 1.0), 1.0 / m)
    cdf = np.cumsum(w, axis=-1)
    cdf[..., -1] = 1.0  # guard the last bin against round-off so every u < 1 lands in a bin
    offsets = rng.uniform(0.0, 1.0, size=(*w.shape[:-1], 1))
    u = (offsets + np.arange(n)) / n
    # one searchsorted for every row: row r's cdf and draws are shifted by r, so the rows form one ascending array
    # (row r's values lie in [r, r + 1], its draws in [r, r + 1)) and a draw can only land in its own row
    shift = np.arange(cdf.size // m, dtype=np.float64)[:, None]
    flat = np.searchsorted((cdf.reshape(-1, m) + shift).ravel(), (u.reshape(-1, n) + shift).ravel(), side="right")
    idx = flat.reshape(-1, n) - (m * shift).astype(np.intp)
    return np.asarray(np.minimum(idx, m - 1).reshape((*w.shape[:-1], n)), dtype=np.intp)


def effective_sample_size(weights: NDArray[np.float64]) -> float:
    """Kish's effective sample size ``(sum w)^2 / sum w^2`` of non-negative weights: M when uniform, 1 when one."""
    w = np.asarray(weights, dtype=np.float64)
    total = float(w.sum())
    if total <= 0:
        raise ValueError("effective_sample_size needs weights with a positive sum")
    return total * total / float(np.sum(w * w))
