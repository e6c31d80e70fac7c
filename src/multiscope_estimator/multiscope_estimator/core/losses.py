"""SCOPE and MultiSCOPE losses over all tool/probe OPP pairs (paper Eqs. 1-5 and 8).

Shapes: ``T`` tool OPPs, ``P`` probe OPPs, ``a``/``b`` CLPs. World-frame quantities come from each arm's
``w_T_ee`` at the poke. Pairwise CLP sums are evaluated in chunks of tool OPPs so memory stays bounded at large
particle counts (cost is O(T P a b), quadratic in the OPP count).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.objects import ObjectModel
from multiscope_estimator.core.se3 import invert, rotate_vectors, transform_points

Array = NDArray[np.float64]
_CHUNK_ELEMENTS = 4_000_000


def contact_and_alignment(
    w_t: Array, r_t: Array, f_t: Array, w_p: Array, r_p: Array, f_p: Array
) -> tuple[Array, Array]:
    """L_C (Eq. 2, m) and L_F (Eq. 3, N) for every pair.

    Args:
        w_t: (T, a) tool CLP weights.
        r_t: (T, a, 3) tool world contact points, m.
        f_t: (T, a, 3) world contact forces on the tool, N.
        w_p: (P, b) probe CLP weights.
        r_p: (P, b, 3) probe world contact points, m.
        f_p: (P, b, 3) world contact forces on the probe (equal and opposite to the tool's when consistent).

    Returns:
        (T, P) ``sum s_t s_p |r_t - r_p|`` and ``sum s_t s_p |f_t + f_p|``.

    """
    n_t, n_a = w_t.shape
    n_p, n_b = w_p.shape
    chunk = max(1, _CHUNK_ELEMENTS // max(1, n_p * n_a * n_b))
    l_c = np.empty((n_t, n_p))
    l_f = np.empty((n_t, n_p))
    ww_all = w_t[:, None, :, None] * w_p[None, :, None, :]
    for s in range(0, n_t, chunk):
        e = min(n_t, s + chunk)
        ww = ww_all[s:e]
        dr = np.linalg.norm(r_t[s:e, None, :, None, :] - r_p[None, :, None, :, :], axis=-1)
        df = np.linalg.norm(f_t[s:e, None, :, None, :] + f_p[None, :, None, :, :], axis=-1)
        l_c[s:e] = (ww * dr).sum(axis=(-1, -2))
        l_f[s:e] = (ww * df).sum(axis=(-1, -2))
    return l_c, l_f


def penetration(
    tool: ObjectModel,
    w_T_tool: Array,
    probe_points_obj: Array,
    w_T_probe: Array,
    depth_tolerance: float,
    threshold: float,
) -> Array:
    """L_P (Eq. 1): ``max(0, N_pen - threshold)`` per pair, N_pen the probe points deeper than ``depth_tolerance``.

    Args:
        tool: the tool model (its SDF is looked up).
        w_T_tool: (T, 4, 4) world from tool object frame per tool OPP.
        probe_points_obj: (Q, 3) probe surface points in the probe object frame.
        w_T_probe: (P, 4, 4) world from probe object frame per probe OPP.
        depth_tolerance: penetration depth below which a point does not count, m.
        threshold: epsilon_pp, the count tolerated.

    """
    tool_T_probe = np.einsum("tij,pjk->tpik", invert(w_T_tool), w_T_probe)
    pts = transform_points(
        tool_T_probe, np.broadcast_to(probe_points_obj, (*tool_T_probe.shape[:2], *probe_points_obj.shape))
    )
    n_pen = (tool.sdf(pts) < -depth_tolerance).sum(axis=-1)
    return np.asarray(np.maximum(0.0, n_pen - threshold), dtype=np.float64)


def wrench_error(weights: Array, wrenches_est: Array, wrench_meas: Array) -> Array:
    """epsilon_Gamma (Eq. 4) per OPP: ``sum_i s_i |Gamma_i - Gamma_EE|`` (Euclidean norm, SI units); (n_opp,)."""
    return np.asarray((weights * np.linalg.norm(wrenches_est - wrench_meas, axis=-1)).sum(axis=-1), dtype=np.float64)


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
