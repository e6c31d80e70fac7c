"""Low-variance resampling: invariants and statistics."""

from __future__ import annotations

import numpy as np
import pytest

from multiscope_estimator.core.filter.resample import effective_sample_size, low_variance_resample


def test_uniform_weights_keep_every_index_exactly_once() -> None:
    rng = np.random.default_rng(0)
    for m in (1, 2, 7, 10, 100):
        for _ in range(20):
            idx = low_variance_resample(np.full(m, 1.0 / m), rng)
            assert sorted(idx.tolist()) == list(range(m))


def test_expected_counts_and_zero_weights() -> None:
    rng = np.random.default_rng(1)
    w = np.array([0.5, 0.0, 0.25, 0.125, 0.125])
    counts = np.zeros(5)
    for _ in range(2000):
        counts += np.bincount(low_variance_resample(w, rng, n=8), minlength=5)
    np.testing.assert_allclose(counts / counts.sum(), w, atol=1e-12)  # systematic: exact for dyadic weights
    w2 = rng.dirichlet(np.ones(6))
    counts2 = np.zeros(6)
    for _ in range(4000):
        counts2 += np.bincount(low_variance_resample(w2, rng, n=6), minlength=6)
    np.testing.assert_allclose(counts2 / counts2.sum(), w2, atol=0.01)
    # each index appears floor(n w) or ceil(n w) times: the low-variance property
    idx = low_variance_resample(w2, rng, n=100)
    c = np.bincount(idx, minlength=6)
    assert np.all(c >= np.floor(100 * w2) - 1e-9) and np.all(c <= np.ceil(100 * w2) + 1e-9)


def test_rows_are_independent_and_all_zero_row_is_uniform() -> None:
    rng = np.random.default_rng(2)
    w = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    idx = low_variance_resample(w, rng)
    assert idx[0].tolist() == [0, 0, 0]
    assert sorted(idx[1].tolist()) == [0, 1, 2]


def test_a_batch_of_rows_never_draws_across_rows() -> None:
    """Every row of a (4, 5, m) batch resampled at once lands on its own one-hot index, next to rows whose weight
    sits at the other end (last index then first), so a draw that crossed into a neighbour row would show."""
    rng = np.random.default_rng(3)
    m = 6
    hot = np.array([m - 1, 0, 0, m - 1, 3] * 4).reshape(4, 5)
    w = np.zeros((4, 5, m))
    np.put_along_axis(w, hot[..., None], 0.7, axis=-1)
    for _ in range(20):
        idx = low_variance_resample(w, rng, n=9)
        assert idx.shape == (4, 5, 9)
        assert np.array_equal(idx, np.broadcast_to(hot[..., None], idx.shape))


def test_effective_sample_size_against_hand_values() -> None:
    """Uniform weights count fully, one weight counts once, and two equal of four unequal: (1)^2 / (2 * 0.25) = 2."""
    assert effective_sample_size(np.full(30, 1 / 30)) == pytest.approx(30.0)
    assert effective_sample_size(np.array([0.0, 3.0, 0.0])) == pytest.approx(1.0)
    assert effective_sample_size(np.array([0.5, 0.5, 0.0, 0.0])) == pytest.approx(2.0)
    assert effective_sample_size(np.array([2.0, 1.0, 1.0])) == pytest.approx(16 / 6)  # (4)^2 / (4 + 1 + 1)
    with pytest.raises(ValueError, match="positive sum"):
        effective_sample_size(np.zeros(3))
