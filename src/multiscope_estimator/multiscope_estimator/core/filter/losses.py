"""SCOPE and MultiSCOPE losses over all tool/probe OPP pairs (paper Eqs. 1-5 and 8).

Shapes: ``T`` tool OPPs, ``P`` probe OPPs, ``K`` pairs, ``a``/``b`` CLPs. World-frame quantities come from each
arm's ``w_T_ee`` at the poke. The costly losses (L_C, L_F: O(a b) per pair; L_P: O(Q) per pair) are evaluated for
given pairs; cheap lower bounds of L_C and L_F over all T x P pairs let the filter evaluate them only where they can
change its selection (``PairScores.top``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.common.jit import contiguous, kernel
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import invert, norm3, rotate_vectors, transform_points

Array = NDArray[np.float64]


@kernel(
    "void(float64[:, ::1], float64[:, :, ::1], float64[:, :, ::1], float64[:, ::1], float64[:, :, ::1],"
    " float64[:, :, ::1], float64[::1], float64[::1])"
)
def _pair_sums(w_t: Array, r_t: Array, f_t: Array, w_p: Array, r_p: Array, f_p: Array, l_c: Array, l_f: Array) -> None:
    """``l_c[k] = sum_ab w_t[k, a] w_p[k, b] |r_t[k, a] - r_p[k, b]|``, ``l_f[k]`` the same of ``|f_t + f_p|``.

    A compiled double loop: the array program over (K, a, b, 3) temporaries (chunked to bound memory) was a tenth
    of an update.
    """
    for k in range(w_t.shape[0]):
        s_c = 0.0
        s_f = 0.0
        for i in range(w_t.shape[1]):
            for j in range(w_p.shape[1]):
                ww = w_t[k, i] * w_p[k, j]
                dx, dy, dz = r_t[k, i, 0] - r_p[k, j, 0], r_t[k, i, 1] - r_p[k, j, 1], r_t[k, i, 2] - r_p[k, j, 2]
                s_c += ww * np.sqrt(dx * dx + dy * dy + dz * dz)
                fx, fy, fz = f_t[k, i, 0] + f_p[k, j, 0], f_t[k, i, 1] + f_p[k, j, 1], f_t[k, i, 2] + f_p[k, j, 2]
                s_f += ww * np.sqrt(fx * fx + fy * fy + fz * fz)
        l_c[k] = s_c
        l_f[k] = s_f


def contact_and_alignment(
    w_t: Array, r_t: Array, f_t: Array, w_p: Array, r_p: Array, f_p: Array
) -> tuple[Array, Array]:
    """L_C (Eq. 2, m) and L_F (Eq. 3, N) of K given tool/probe pairs.

    Args:
        w_t: (K, a) tool CLP weights.
        r_t: (K, a, 3) tool world contact points, m.
        f_t: (K, a, 3) world contact forces on the tool, N.
        w_p: (K, b) probe CLP weights.
        r_p: (K, b, 3) probe world contact points, m.
        f_p: (K, b, 3) world contact forces on the probe (equal and opposite to the tool's when consistent).

    Returns:
        (K,) ``sum s_t s_p |r_t - r_p|`` and ``sum s_t s_p |f_t + f_p|``.

    """
    l_c = np.empty(len(w_t))
    l_f = np.empty(len(w_t))
    _pair_sums(
        contiguous(w_t), contiguous(r_t), contiguous(f_t), contiguous(w_p), contiguous(r_p), contiguous(f_p), l_c, l_f
    )
    return l_c, l_f


@kernel("void(float64[:, ::1], float64[:, :, ::1], float64[:, ::1], float64, float64[:, ::1])")
def _one_side_kernel(w: Array, x: Array, other_mean: Array, sign: float, out: Array) -> None:
    """``out[k, j] = sum_a w[k, a] |x[k, a] + sign * other_mean[j]|`` (the bound's sum over one side's CLPs)."""
    for k in range(w.shape[0]):
        for j in range(other_mean.shape[0]):
            m0, m1, m2 = sign * other_mean[j, 0], sign * other_mean[j, 1], sign * other_mean[j, 2]
            acc = 0.0
            for i in range(w.shape[1]):
                d0, d1, d2 = x[k, i, 0] + m0, x[k, i, 1] + m1, x[k, i, 2] + m2
                acc += w[k, i] * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            out[k, j] = acc


def _one_side(w: Array, x: Array, other_mean: Array, sign: float) -> Array:
    """(N, a) weights, (N, a, 3) values, (M, 3) means -> (N, M) ``sum_a w_a |x_a + sign * mean|``."""
    out = np.empty((len(w), len(other_mean)))
    _one_side_kernel(contiguous(w), contiguous(x), contiguous(other_mean), sign, out)
    return out


def _weighted_means(w: Array, points: Array, forces: Array) -> tuple[Array, Array]:
    """Per OPP the weighted mean (K, 3) of its CLP points and of its forces (K, a, 3), weights (K, a) normalised."""
    total = w.sum(axis=1)[:, None]
    return np.einsum("ka,kai->ki", w, points) / total, np.einsum("ka,kai->ki", w, forces) / total


def mean_contact_consistency(
    w_t: Array, r_t: Array, f_t: Array, w_p: Array, r_p: Array, f_p: Array
) -> tuple[Array, Array]:
    """``|rbar_t - rbar_p|`` (m) and ``|fbar_t + fbar_p|`` (N) for every (tool, probe) OPP pair, (T, P) each.

    ``rbar`` and ``fbar`` are an OPP's weighted-mean CLP point and force (world): the distance between the two
    objects' contact estimates and the imbalance of their forces, at O(T P) cost (the terms of a past poke in
    ``MultiScopeConfig.past_pokes``). Arguments as ``contact_and_alignment_bounds``.
    """
    r_mt, f_mt = _weighted_means(w_t, r_t, f_t)
    r_mp, f_mp = _weighted_means(w_p, r_p, f_p)
    d_c = norm3(r_mt[:, None, :] - r_mp[None, :, :])
    d_f = norm3(f_mt[:, None, :] + f_mp[None, :, :])
    return np.asarray(d_c, dtype=np.float64), np.asarray(d_f, dtype=np.float64)


def contact_and_alignment_bounds(
    w_t: Array, r_t: Array, f_t: Array, w_p: Array, r_p: Array, f_p: Array
) -> tuple[Array, Array]:
    """Lower bounds of L_C and L_F for every (tool, probe) OPP pair, (T, P) each, at O(T P (a + b)) cost.

    The norm is convex, so averaging one side first cannot increase it (Jensen):
    ``sum_ab s_a s_b |r_a - r_b| >= sum_a s_a |r_a - rbar_p| W_p`` with ``rbar_p`` the probe CLPs' weighted mean and
    ``W`` the weight sums, and the same with the roles swapped; the larger of the two is the bound (likewise for
    ``|f_a + f_b|``). Arguments as ``contact_and_alignment`` but per OPP: (T, a, ...) tool, (P, b, ...) probe.
    """
    wt, wp = w_t.sum(axis=1), w_p.sum(axis=1)
    mean_t = _weighted_means(w_t, r_t, f_t)
    mean_p = _weighted_means(w_p, r_p, f_p)

    l_c = np.maximum(
        _one_side(w_t, r_t, mean_p[0], -1.0) * wp[None, :], _one_side(w_p, r_p, mean_t[0], -1.0).T * wt[:, None]
    )
    l_f = np.maximum(
        _one_side(w_t, f_t, mean_p[1], 1.0) * wp[None, :], _one_side(w_p, f_p, mean_t[1], 1.0).T * wt[:, None]
    )
    return l_c, l_f


def penetration_pairs(
    tool: ObjectModel,
    w_T_tool: Array,
    probe_points_obj: Array,
    w_T_probe: Array,
    depth_tolerance: float,
    threshold: float,
) -> Array:
    """L_P (Eq. 1) of K given pairs: ``max(0, N_pen - threshold)``, N_pen the probe points deeper than the tolerance.

    Args:
        tool: the tool model (its SDF is looked up).
        w_T_tool: (K, 4, 4) world from tool object frame per pair.
        probe_points_obj: (Q, 3) probe surface points in the probe object frame.
        w_T_probe: (K, 4, 4) world from probe object frame per pair.
        depth_tolerance: penetration depth below which a point does not count, m.
        threshold: epsilon_pp, the count tolerated.

    Returns:
        (K,) per pair.

    """
    tool_T_probe = np.einsum("kij,kjl->kil", invert(w_T_tool), w_T_probe)
    pts = transform_points(
        tool_T_probe, np.broadcast_to(probe_points_obj, (len(tool_T_probe), *probe_points_obj.shape))
    )
    n_pen = (tool.sdf(pts) < -depth_tolerance).sum(axis=-1)
    return np.asarray(np.maximum(0.0, n_pen - threshold), dtype=np.float64)


def wrench_error(weights: Array, wrenches_est: Array, wrench_meas: Array, weight: Array | None = None) -> Array:
    """epsilon_Gamma (Eq. 4) per OPP: ``sum_i s_i |Gamma_i - Gamma_EE|``; (n_opp,).

    ``weight`` None: the Euclidean norm in SI units (N and N m mixed, as the paper writes it). ``weight`` W (6, 6),
    the inverse of the measured Sigma_m: the Mahalanobis norm ``sqrt(d^T W d)``, so force and torque errors count in
    units of their own noise (dimensionless).
    """
    d = wrenches_est - wrench_meas
    if weight is None:
        norm = np.linalg.norm(d, axis=-1)
    else:
        norm = np.sqrt(np.maximum(np.einsum("...i,ij,...j->...", d, weight, d), 0.0))
    return np.asarray((weights * norm).sum(axis=-1), dtype=np.float64)


def memory(model: ObjectModel, ee_T_obj: Array, cloud_ee: Array, cloud_w: Array) -> Array:
    """One object's term of L_M (Eq. 8) per OPP: ``sum_i w_i |SDF(obj_T_ee r_cc,i)|`` (m); (n_opp,).

    ``cloud_ee`` (C, 3) are contact-cloud points in the holding arm's EE frame, ``cloud_w`` (C,) their weights.
    """
    if len(cloud_ee) == 0:
        return np.zeros(ee_T_obj.shape[0])
    pts = transform_points(invert(ee_T_obj), np.broadcast_to(cloud_ee, (ee_T_obj.shape[0], *cloud_ee.shape)))
    return np.asarray(np.abs(model.sdf(pts)) @ cloud_w, dtype=np.float64)


def to_world(w_T_ee: Array, points_ee: Array, forces_ee: Array) -> tuple[Array, Array]:
    """EE-frame CLP points and forces (..., 3) to the world frame of one arm's ``w_T_ee`` (4, 4)."""
    return transform_points(w_T_ee, points_ee), rotate_vectors(w_T_ee, forces_ee)
