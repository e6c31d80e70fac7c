"""The next-poke design (policy/design.py): the Bayesian expectation, the Laplace points and the horizon."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.design import followed_logdet, laplace_points, past_lines
from multiscope_estimator.core.policy.outcomes import predicted_outcomes
from multiscope_estimator.core.policy.ranking import candidate_lines, rank

COV = np.diag([4e-4] * 3 + [2.5e-5] * 3)


def test_the_bayesian_design_is_the_weighted_expectation_of_each_particles_gain(wrench: ObjectModel) -> None:
    """``design_particles``: two modes 3 cm apart, equal weights; each line's score is the mean of its gains with
    either mode alone the one particle used (the other's weight a hair lower or higher, so the lines, built at the
    weighted mean, are the same), and neither mode's gain alone; at the mean pose it is something else again."""
    a, b = np.array([0.0, 0.0, 0.1]), np.array([0.03, 0.0, 0.1])
    poses = np.array([a, b])
    eps = 1e-9

    def ranked(weights: list[float], used: int) -> dict[tuple[float, ...], float]:
        cfg = PolicyConfig(design_particles=used, min_hit_fraction=1e-6, novelty_bin=0.0)
        r = rank(wrench, poses, np.array(weights), COV, cfg)
        return {
            tuple(np.round(np.r_[p, d], 6)): s for p, d, s in zip(r.points_ee, r.approaches_ee, r.score, strict=True)
        }

    both = ranked([0.5, 0.5], 2)
    only_a, only_b = ranked([0.5 + eps, 0.5 - eps], 1), ranked([0.5 - eps, 0.5 + eps], 1)
    at_mean = ranked([0.5, 0.5], 0)
    lines = [k for k in both if k in only_a and k in only_b and k in at_mean]
    assert len(lines) >= 0.8 * len(both)
    expected = np.array([(only_a[k] + only_b[k]) / 2 for k in lines])
    got = np.array([both[k] for k in lines])
    np.testing.assert_allclose(got, expected, rtol=1e-4, atol=1e-6)
    assert np.any(np.abs(np.array([only_a[k] - only_b[k] for k in lines])) > 0.1)  # the modes disagree
    assert np.any(np.abs(np.array([at_mean[k] for k in lines]) - got) > 0.1)  # and the mean is neither


def _depth_noise_inv(cfg: PolicyConfig) -> np.ndarray:
    noise = np.eye(7)
    noise[6, 6] = cfg.depth_sigma_m**2
    return np.asarray(np.linalg.inv(noise))


def test_laplace_points_without_pokes_are_the_prior_boxs_standard_deviations_about_the_mean(
    wrench: ObjectModel,
) -> None:
    """No earlier poke: Lambda is the prior box's, diagonal, so the points are the mean and mean +- k std per axis."""
    cfg = PolicyConfig(design_laplace=0.5)
    mean = np.array([0.004, -0.002, 0.2])
    got = laplace_points(wrench, mean, [], _depth_noise_inv(cfg), cfg)
    std = np.array([0.0173, 0.0173, 0.453])  # PolicyConfig.design_prior_std, by hand
    expected = np.vstack([mean, mean + 0.5 * np.diag(std), mean - 0.5 * np.diag(std)])
    key = lambda rows: sorted(map(tuple, np.round(rows, 9)))  # noqa: E731 (the eigenvectors' order and sign are free)
    assert key(got) == key(expected)


def test_a_poke_shrinks_the_laplace_spread_along_what_its_depth_tells(wrench: ObjectModel) -> None:
    """One earlier poke: Lambda = Lambda0 + j j^T / sigma^2 with j the depth's finite-difference gradient along its
    line (the rank-one update by hand): the points' spread is that posterior's, and it knows the line's depth."""
    cfg = PolicyConfig(design_laplace=1.0)
    mean = np.array([0.004, -0.002, 0.2])
    points, _ = candidate_lines(wrench, mean, PolicyConfig(n_candidates=20))
    past = [(points[3][None], np.ones(1))]
    line_p, line_a = past_lines(wrench, mean, past)
    steps = np.asarray(cfg.design_step)
    sign = np.tile([[1.0], [-1.0]], (3, 1))
    moved = np.repeat(mean[None], 6, axis=0) + np.repeat(np.diag(steps), 2, axis=0) * sign
    out, hits = predicted_outcomes(wrench, moved, line_p, line_a, cfg)
    assert hits.all()
    j = (out[0, 0::2, 6] - out[0, 1::2, 6]) / (2 * steps)
    lam0 = np.diag(1.0 / np.square(cfg.design_prior_std))
    cov = np.linalg.inv(lam0 + np.outer(j, j) / cfg.depth_sigma_m**2)
    got = laplace_points(wrench, mean, past, _depth_noise_inv(cfg), cfg)
    np.testing.assert_allclose(got[0], mean)
    offsets = got[1:4] - mean
    np.testing.assert_allclose(offsets.T @ offsets, cov, rtol=1e-6, atol=1e-12)  # sum of k^2 sigma_i^2 v_i v_i^T
    np.testing.assert_allclose(got[4:], mean - offsets)
    # the depth along the poke's line is then known to within its noise, far better than the prior box tells it
    assert j @ cov @ j < cfg.depth_sigma_m**2 < 0.1 * (j @ np.linalg.inv(lam0) @ j)


def test_the_laplace_design_reads_the_pokes_not_the_particles_spread(wrench: ObjectModel) -> None:
    """``design_laplace``: particles spread about a mean and collapsed onto it rank alike once a poke was made
    (the points come from the mean and the pokes); the particle design tells them apart."""
    mean = np.array([0.004, -0.002, 0.2])
    spread = mean + np.array([[0.004, 0.0, 0.05], [-0.004, 0.0, -0.05], [0.0, 0.003, 0.0], [0.0, -0.003, 0.0]])
    collapsed = np.repeat(mean[None], 4, axis=0)
    points, _ = candidate_lines(wrench, mean, PolicyConfig(n_candidates=20))
    past = [(points[3][None], np.ones(1))]
    kw: dict[str, Any] = {"min_hit_fraction": 1e-6, "novelty_bin": 0.0}
    w = np.ones(4)
    lap, part = PolicyConfig(design_laplace=1.0, **kw), PolicyConfig(**kw)

    def scores(cfg: PolicyConfig, poses: np.ndarray) -> dict[tuple[float, ...], float]:
        """Score per line, of the lines every particle's pose meets (a line the belief misses is not proposed)."""
        r = rank(wrench, poses, w, COV, cfg, past_contacts_ee=past)
        lines = zip(r.points_ee, r.approaches_ee, r.score, r.hit_fraction, strict=True)
        return {tuple(np.round(np.r_[p, a], 9)): s for p, a, s, h in lines if h == 1.0}

    a, b = scores(lap, spread), scores(lap, collapsed)
    both = [k for k in a if k in b]
    assert len(both) >= 0.8 * len(b)
    np.testing.assert_allclose([a[k] for k in both], [b[k] for k in both], atol=1e-12)
    assert max(a.values()) > 0
    c, d = scores(part, spread), scores(part, collapsed)
    assert not np.allclose([c[k] for k in both if k in c], [d[k] for k in both if k in c])


def test_the_horizon_scores_a_poke_by_its_best_companions_not_its_own_gain() -> None:
    """``followed_logdet`` against a brute force over every pair of distinct followers, on rank-1 informations (one
    equation per poke, as ``design_outcome = "depth"``): the strongest row alone (5.1 long, between two axes) spans
    57.6 with its best companions, the three axis rows (4 long) 64 together, so the horizon changes the pick."""
    rows = np.array([[3.6, 3.6, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0], [1.0, 1.0, 1.0]])
    added = np.einsum("ki,kj->kij", rows, rows)
    known = np.eye(3) * 1e-2
    got = followed_logdet(known, added, 2, len(rows))
    for k in range(len(rows)):
        others = [j for j in range(len(rows)) if j != k]
        best = max(
            np.linalg.slogdet(known + added[k] + added[i] + added[j])[1]
            for n, i in enumerate(others)
            for j in others[n + 1 :]
        )
        assert got[k] == pytest.approx(best, rel=1e-12)
    own = followed_logdet(known, added, 0, len(rows))
    np.testing.assert_allclose(own, np.linalg.slogdet(known[None] + added)[1])
    assert np.argmax(own) == 0 and np.argmax(got) != 0  # the strongest row alone is not the start of the best three
    # the followers are the three of highest own gain (rows 0, 1, 2: row 0 the longest, the axis rows tied after it)
    top = followed_logdet(known, added, 2, 3)
    for k in range(len(rows)):
        pairs = [(i, j) for i, j in ((0, 1), (0, 2), (1, 2)) if k not in (i, j)]
        best = max(np.linalg.slogdet(known + added[k] + added[i] + added[j])[1] for i, j in pairs)
        assert top[k] == pytest.approx(best, rel=1e-12)
    # fewer followers than later pokes: the candidate's own
    np.testing.assert_allclose(followed_logdet(known, added, 2, 1), own)


def test_the_horizon_is_the_greedy_design_at_its_last_poke(wrench: ObjectModel) -> None:
    """``design_horizon``: with as many earlier pokes as the horizon leaves none to come, the ranking is the greedy
    one exactly; before that it differs (the first poke of three)."""
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(-0.03, 0.03, 80), rng.uniform(-0.03, 0.03, 80), rng.uniform(-0.8, 0.8, 80)])
    w = np.ones(80)
    greedy, planned = PolicyConfig(), PolicyConfig(design_horizon=3)
    first = rank(wrench, poses, w, COV, greedy), rank(wrench, poses, w, COV, planned)
    assert not np.array_equal(first[0].score, first[1].score)
    horizon_one = PolicyConfig(design_horizon=1)
    one = rank(wrench, poses, w, COV, horizon_one)
    np.testing.assert_array_equal(one.score, first[0].score)
    np.testing.assert_array_equal(one.points_ee, first[0].points_ee)
    with pytest.raises(ValueError, match="design_criterion 'd'"):  # the A-optimal gain has no horizon
        PolicyConfig(design_horizon=3, design_criterion="a")
