"""Exact friction-cone fit of a point contact to a measured wrench (the CPFGrasp measurement model).

SCOPE's per-CLP problem is the QP ``min_a 1/2 (Gamma - B a)^T W (Gamma - B a)`` s.t. ``a >= 0`` with ``W = S^-1``
and ``B = [e_1..e_K; r x e_1..r x e_K]`` (6 x K, K cone edges ``e_k`` at contact point ``r``). Because the contact
transmits force only, ``B a = G f`` with ``G = [I; [r]x]`` (6 x 3) and ``f = sum a_k e_k`` ranging over the friction
cone C. The problem is therefore the projection of ``f* = M^-1 G^T W Gamma`` onto the polyhedral cone C in the
metric ``M = G^T W G``. The optimum lies in C's interior, in the relative interior of one of its K faces (adjacent
edge pairs), on one of its K edge rays, or at the apex; each case is an unconstrained least-squares problem of size
3, 2, 1 or 0, and the optimum is the best feasible candidate. This is exact (equal to NNLS; tested against
``scipy.optimize.nnls``) and fully vectorised over any leading batch dimensions, with no iteration.

Speed: with one W for the batch, M is a quadratic polynomial in r (assembled by two BLAS products), and in each
contact's local frame ``[t1 t2 n]`` the cone edges are the same constants for every problem, so all edge and face
quantities are (N, 9) x (9, K) products rather than N small matrix products.
Written here because no library solves millions of tiny cone projections in one array program.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.se3 import cross, norm3, skew

Array = NDArray[np.float64]
_SKEW_GENERATORS = skew(np.eye(3))  # (3, 3, 3): skew(e_k)


def contact_frames(normals_in: Array) -> Array:
    """Local contact frames ``[t1 t2 n]`` (..., 3, 3) as columns, for unit inward normals ``n`` (..., 3)."""
    n = np.asarray(normals_in, dtype=np.float64)
    helper = np.where(np.abs(n[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    t1 = cross(n, helper)
    t1 /= norm3(t1)[..., None]
    t2 = cross(n, t1)
    return np.stack([t1, t2, n], axis=-1)


def cone_edges_local(mu: float, n_edges: int) -> Array:
    """Cone edges ``(mu cos phi_k, mu sin phi_k, 1)`` in the local contact frame, (K, 3), ordered around the cone."""
    phi = 2.0 * np.pi * np.arange(n_edges) / n_edges
    return np.stack([mu * np.cos(phi), mu * np.sin(phi), np.ones(n_edges)], axis=1)


@functools.cache
def _cone_constants(mu: float, n_edges: int) -> tuple[Array, NDArray[np.intp], Array, Array, Array]:
    """The constants of one linearised cone for ``fit_contact``, computed once.

    Edges (K, 3), next-edge index (K,), the edge outer products flattened as (9, K) for ``e_k' M e_k`` and
    ``e_k' M e_k+1``, and the inward normals of the K faces (K, 3); read-only.
    """
    eps = cone_edges_local(mu, n_edges)
    nxt = (np.arange(n_edges) + 1) % n_edges
    outer_ee = np.ascontiguousarray((eps[:, :, None] * eps[:, None, :]).reshape(n_edges, 9).T)
    outer_en = np.ascontiguousarray((eps[:, :, None] * eps[nxt][:, None, :]).reshape(n_edges, 9).T)
    face_normals = cross(eps, eps[nxt])  # point into the cone (towards +z) for counter-clockwise edges
    for a in (eps, nxt, outer_ee, outer_en, face_normals):
        a.flags.writeable = False
    return eps, nxt, outer_ee, outer_en, face_normals


def friction_cone_edges(normals_in: Array, mu: float, n_edges: int) -> Array:
    """Edges ``e_k = n + mu (cos phi_k t1 + sin phi_k t2)`` of the linearised cone; (..., 3) -> (..., K, 3).

    ``normals_in`` are unit inward normals (the direction the environment pushes the object).
    """
    frames = contact_frames(normals_in)
    return np.asarray(np.einsum("...ij,kj->...ki", frames, cone_edges_local(mu, n_edges)), dtype=np.float64)


def contact_jacobian(points: Array) -> Array:
    """``G = [I; [r]x]`` (..., 6, 3): the wrench about the frame origin of a force at ``points`` (..., 3)."""
    g = np.zeros((*points.shape[:-1], 6, 3))
    g[..., :3, :] = np.eye(3)
    g[..., 3:, :] = skew(points)
    return g


@dataclass(frozen=True)
class ContactFit:
    """Result of ``fit_contact`` per problem: ``objective`` = (Gamma - G f)^T W (Gamma - G f); ``force`` f (..., 3)."""

    objective: Array
    force: Array

    @property
    def loss(self) -> Array:
        """The QP value ``1/2 objective`` (SCOPE's CLP loss)."""
        return np.asarray(0.5 * self.objective, dtype=np.float64)


_POLY_CACHE: dict[bytes, tuple[Array, Array, Array]] = {}


def _metric_polynomial(weight: Array) -> tuple[Array, Array, Array]:
    """``M(r) = A + r L + (r (x) r) Q`` for ``M = G^T W G``: A (9,), L (3, 9), Q (9, 9); memoised per W."""
    key = np.ascontiguousarray(weight, dtype=np.float64).tobytes()
    hit = _POLY_CACHE.get(key)
    if hit is not None:
        return hit
    w_ff, w_ft, w_tt = weight[:3, :3], weight[:3, 3:], weight[3:, 3:]
    a = w_ff.reshape(9)
    ws = np.einsum("ij,kjl->kil", w_ft, _SKEW_GENERATORS)  # w_ft E_k
    lin = (ws + np.swapaxes(ws, -1, -2)).reshape(3, 9)
    quad = np.einsum("kji,jm,lmn->klin", _SKEW_GENERATORS, w_tt, _SKEW_GENERATORS).reshape(9, 9)
    if len(_POLY_CACHE) > 64:  # bounded: one entry per distinct noise covariance
        _POLY_CACHE.clear()
    _POLY_CACHE[key] = (a, lin, quad)
    return a, lin, quad


def _solve_sym3(m: Array, b: Array) -> Array:
    """Solve symmetric positive-definite 3x3 systems (N, 3, 3) x = (N, 3) by cofactors (vectorised, no LAPACK call)."""
    m00, m01, m02 = m[:, 0, 0], m[:, 0, 1], m[:, 0, 2]
    m11, m12, m22 = m[:, 1, 1], m[:, 1, 2], m[:, 2, 2]
    c00 = m11 * m22 - m12 * m12
    c01 = m02 * m12 - m01 * m22
    c02 = m01 * m12 - m02 * m11
    c11 = m00 * m22 - m02 * m02
    c12 = m01 * m02 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    det = m00 * c00 + m01 * c01 + m02 * c02
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    x = np.stack(
        [c00 * b0 + c01 * b1 + c02 * b2, c01 * b0 + c11 * b1 + c12 * b2, c02 * b0 + c12 * b1 + c22 * b2], axis=1
    )
    return np.asarray(x / det[:, None], dtype=np.float64)


def fit_contact(points: Array, normals_in: Array, wrench: Array, weight: Array, mu: float, n_edges: int) -> ContactFit:
    """Best non-negative combination of friction-cone edges explaining ``wrench``; exact, batched.

    Args:
        points: (..., 3) contact points in the wrench's frame, m.
        normals_in: (..., 3) unit inward surface normals at those points (same frame).
        wrench: (6,) measured external wrench [F (N); T (N m)] about the frame origin.
        weight: (6, 6) inverse noise covariance W.
        mu: friction coefficient of the linearised cone.
        n_edges: number of cone edges K (ordered as in ``friction_cone_edges``).

    Returns:
        ``ContactFit`` with objective (...,) and force (..., 3) in the points' frame.

    """
    shape = np.shape(points)[:-1]
    r = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    frames = contact_frames(np.asarray(normals_in, dtype=np.float64).reshape(-1, 3))
    n_prob = len(r)
    a, lin, quad = _metric_polynomial(weight)
    M = (a + r @ lin + (r[:, :, None] * r[:, None, :]).reshape(n_prob, 9) @ quad).reshape(n_prob, 3, 3)
    wg = weight @ wrench  # [u; v]
    b = wg[:3] + cross(wg[3:], r)  # G^T W Gamma = u + [r]x^T v = u + v x r
    c = float(wrench @ wg)
    frames_t = np.swapaxes(frames, -1, -2)
    m_loc = frames_t @ M @ frames  # the metric in each local contact frame
    b_loc = (frames_t @ b[:, :, None])[:, :, 0]

    eps, nxt, outer_ee, outer_en, face_normals = _cone_constants(float(mu), int(n_edges))
    m_flat = m_loc.reshape(n_prob, 9)
    e_m_e = m_flat @ outer_ee  # (N, K) e_k' M e_k
    e_m_n = m_flat @ outer_en  # e_k' M e_k+1
    e_b = b_loc @ eps.T  # (N, K)

    t = e_b / e_m_e  # edge rays
    obj_edge = c - e_b * t
    obj_edge[~(t >= 0)] = np.inf  # also where t is NaN
    a22, b2 = e_m_e[:, nxt], e_b[:, nxt]  # faces (k, k+1): 2 x 2 normal equations
    det = e_m_e * a22
    det -= e_m_n * e_m_n
    safe = np.abs(det) > 1e-300
    det[~safe] = 1.0
    al1 = (a22 * e_b - e_m_n * b2) / det
    al2 = (e_m_e * b2 - e_m_n * e_b) / det
    obj_face = c - (e_b * al1 + b2 * al2)
    obj_face[~(safe & (al1 >= 0) & (al2 >= 0))] = np.inf
    f_star = _solve_sym3(m_loc, b_loc)  # interior
    inside = (f_star @ face_normals.T >= 0).all(axis=1)
    obj_in = np.where(inside, c - np.sum(b_loc * f_star, axis=1), np.inf)

    objs = np.concatenate([np.full((n_prob, 1), c), obj_edge, obj_face, obj_in[:, None]], axis=1)
    best = np.argmin(objs, axis=1)
    coef = np.zeros((n_prob, n_edges))  # f_loc = coef @ eps for edge and face optima
    rows = np.arange(n_prob)
    is_edge = (best >= 1) & (best <= n_edges)
    k = best[is_edge] - 1
    coef[rows[is_edge], k] = t[rows[is_edge], k]
    is_face = (best > n_edges) & (best <= 2 * n_edges)
    k = best[is_face] - 1 - n_edges
    coef[rows[is_face], k] = al1[rows[is_face], k]
    coef[rows[is_face], nxt[k]] += al2[rows[is_face], k]
    f_loc = np.where((best == 2 * n_edges + 1)[:, None], f_star, coef @ eps)
    force = (frames @ f_loc[:, :, None])[:, :, 0]
    best_obj = objs[rows, best]
    return ContactFit(
        objective=np.maximum(best_obj, 0.0).reshape(shape),
        force=force.reshape((*shape, 3)),
    )
