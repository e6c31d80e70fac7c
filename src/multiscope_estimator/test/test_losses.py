"""Losses against hand computations, and the pruning bounds against the exact losses they bound."""

from __future__ import annotations

import numpy as np
import pytest

from multiscope_estimator.core.filter import losses
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import se2_to_matrix


def test_contact_and_alignment_by_hand() -> None:
    # one pair: tool CLPs at x = 0 and x = 2 mm (weights 0.25, 0.75), probe CLP at x = 1 mm (weight 1)
    w_t = np.array([[0.25, 0.75]])
    r_t = np.array([[[0.0, 0, 0], [0.002, 0, 0]]])
    f_t = np.array([[[1.0, 0, 0], [0.0, 2.0, 0]]])
    w_p = np.array([[1.0]])
    r_p = np.array([[[0.001, 0, 0]]])
    f_p = np.array([[[-1.0, 0, 0]]])
    l_c, l_f = losses.contact_and_alignment(w_t, r_t, f_t, w_p, r_p, f_p)
    assert l_c[0] == pytest.approx(0.25 * 0.001 + 0.75 * 0.001)
    # |f_t + f_p|: (0, 0, 0) -> 0 and (-1, 2, 0) -> sqrt(5)
    assert l_f[0] == pytest.approx(0.75 * np.sqrt(5.0))


def test_mean_contact_consistency_by_hand() -> None:
    # the same CLPs as above: the tool's mean contact is at x = 1.5 mm, its mean force (0.25, 1.5, 0); a second
    # probe OPP at z = 3 mm pushing with (0, -1.5, 0)
    w_t = np.array([[0.25, 0.75]])
    r_t = np.array([[[0.0, 0, 0], [0.002, 0, 0]]])
    f_t = np.array([[[1.0, 0, 0], [0.0, 2.0, 0]]])
    w_p = np.array([[1.0], [2.0]])  # unnormalised weights are normalised
    r_p = np.array([[[0.001, 0, 0]], [[0.0015, 0, 0.003]]])
    f_p = np.array([[[-1.0, 0, 0]], [[0.0, -1.5, 0]]])
    d_c, d_f = losses.mean_contact_consistency(w_t, r_t, f_t, w_p, r_p, f_p)
    assert d_c.shape == d_f.shape == (1, 2)
    np.testing.assert_allclose(d_c[0], [0.0005, 0.003], atol=1e-15)
    np.testing.assert_allclose(d_f[0], [np.hypot(0.75, 1.5), 0.25], atol=1e-15)


def test_pair_losses_and_bounds_equal_the_broadcast_sums() -> None:
    # the compiled loops against the plain (K, a, b) broadcast of Eqs. 2-3 and the bound's one-side sums
    rng = np.random.default_rng(7)
    n_t, n_p, a, b = 5, 4, 9, 6
    w_t, w_p = rng.random((n_t, a)), rng.random((n_p, b))
    r_t, f_t = rng.normal(0, 0.01, (n_t, a, 3)), rng.normal(0, 1, (n_t, a, 3))
    r_p, f_p = rng.normal(0, 0.01, (n_p, b, 3)), rng.normal(0, 1, (n_p, b, 3))
    ti, pj = np.divmod(np.arange(n_t * n_p), n_p)
    ww = w_t[ti][:, :, None] * w_p[pj][:, None, :]
    ex_c = (ww * np.linalg.norm(r_t[ti][:, :, None] - r_p[pj][:, None], axis=-1)).sum(axis=(1, 2))
    ex_f = (ww * np.linalg.norm(f_t[ti][:, :, None] + f_p[pj][:, None], axis=-1)).sum(axis=(1, 2))
    l_c, l_f = losses.contact_and_alignment(w_t[ti], r_t[ti], f_t[ti], w_p[pj], r_p[pj], f_p[pj])
    np.testing.assert_allclose(l_c, ex_c, rtol=1e-13)
    np.testing.assert_allclose(l_f, ex_f, rtol=1e-13)
    mean_p = np.einsum("pb,pbi->pi", w_p, r_p) / w_p.sum(axis=1)[:, None]
    mean_t = np.einsum("ta,tai->ti", w_t, r_t) / w_t.sum(axis=1)[:, None]
    side_t = np.einsum("ta,tpa->tp", w_t, np.linalg.norm(r_t[:, None] - mean_p[None, :, None], axis=-1))
    side_p = np.einsum("pb,ptb->pt", w_p, np.linalg.norm(r_p[:, None] - mean_t[None, :, None], axis=-1))
    expected = np.maximum(side_t * w_p.sum(axis=1)[None], side_p.T * w_t.sum(axis=1)[:, None])
    lb_c, _ = losses.contact_and_alignment_bounds(w_t, r_t, f_t, w_p, r_p, f_p)
    np.testing.assert_allclose(lb_c, expected, rtol=1e-13)
    # views and non-float64 inputs are taken as the numpy version took them
    half = losses.contact_and_alignment(w_t[ti][:, ::2], r_t[ti][:, ::2], f_t[ti][:, ::2], w_p[pj], r_p[pj], f_p[pj])
    ww = w_t[ti][:, ::2, None] * w_p[pj][:, None, :]
    ex = (ww * np.linalg.norm(r_t[ti][:, ::2, None] - r_p[pj][:, None], axis=-1)).sum(axis=(1, 2))
    np.testing.assert_allclose(half[0], ex, rtol=1e-13)


def test_pruning_bounds_never_exceed_the_exact_losses() -> None:
    rng = np.random.default_rng(0)
    n_t, n_p, a, b = 6, 5, 7, 4
    w_t, w_p = rng.random((n_t, a)), rng.random((n_p, b))
    w_t /= w_t.sum(axis=1, keepdims=True)
    w_p[0] *= 3.0  # unnormalised weights are bounded too
    r_t, f_t = rng.normal(0, 0.01, (n_t, a, 3)), rng.normal(0, 1, (n_t, a, 3))
    r_p, f_p = rng.normal(0, 0.01, (n_p, b, 3)), rng.normal(0, 1, (n_p, b, 3))
    lb_c, lb_f = losses.contact_and_alignment_bounds(w_t, r_t, f_t, w_p, r_p, f_p)
    ti, pj = np.divmod(np.arange(n_t * n_p), n_p)
    l_c, l_f = losses.contact_and_alignment(w_t[ti], r_t[ti], f_t[ti], w_p[pj], r_p[pj], f_p[pj])
    assert lb_c.shape == lb_f.shape == (n_t, n_p)
    assert np.all(lb_c.reshape(-1) <= l_c + 1e-15)
    assert np.all(lb_f.reshape(-1) <= l_f + 1e-15)
    assert np.mean(lb_c.reshape(-1) / l_c) > 0.5  # and close enough to prune (the filter's speed depends on it)
    # a single CLP per side makes the bound exact
    one_c, one_f = losses.contact_and_alignment_bounds(
        w_t[:, :1], r_t[:, :1], f_t[:, :1], w_p[:, :1], r_p[:, :1], f_p[:, :1]
    )
    ex_c, ex_f = losses.contact_and_alignment(
        w_t[ti, :1], r_t[ti, :1], f_t[ti, :1], w_p[pj, :1], r_p[pj, :1], f_p[pj, :1]
    )
    np.testing.assert_allclose(one_c.reshape(-1), ex_c, rtol=1e-12)
    np.testing.assert_allclose(one_f.reshape(-1), ex_f, rtol=1e-12)


def test_penetration_counts_points_inside_the_box(box: ObjectModel) -> None:
    # the box is 4 x 2 x 6 cm; probe "points" along x every 5 mm from -5 cm to +5 cm, pushed into it by offsets
    pts = np.stack([np.linspace(-0.05, 0.05, 21), np.zeros(21), np.zeros(21)], axis=1)
    tool = np.eye(4)[None]
    inside = np.abs(pts[:, 0]) < 0.02 - 5e-4  # deeper than the 0.5 mm tolerance
    probe_here = np.eye(4)[None]
    far = se2_to_matrix(np.array([[0.0, 0.2, 0.0]]))  # 20 cm up: nothing inside
    got = losses.penetration_pairs(box, np.repeat(tool, 2, 0), pts, np.concatenate([probe_here, far]), 5e-4, 2.0)
    assert got[0] == inside.sum() - 2.0  # epsilon_pp = 2 points tolerated
    assert got[1] == 0.0


def test_memory_loss_is_the_weighted_distance_to_the_surface(box: ObjectModel) -> None:
    # contact-cloud points 1 mm and 3 mm outside the +x face, weights 0.5 each: L_M = 2 mm with the box at the origin
    cloud = np.array([[0.021, 0.0, 0.0], [0.023, 0.0, 0.0]])
    at_origin = se2_to_matrix(np.zeros((1, 3)))
    shifted = se2_to_matrix(np.array([[0.002, 0.0, 0.0]]))  # box moved 2 mm toward the cloud: 1 mm, 1 mm (|SDF|)
    got = losses.memory(box, np.concatenate([at_origin, shifted]), cloud, np.array([0.5, 0.5]))
    np.testing.assert_allclose(got, [0.002, 0.001], atol=3e-4)
