"""Exact friction-cone fit of a point contact to a measured wrench (the CPFGrasp measurement model).

SCOPE's per-CLP problem is the QP ``min_a 1/2 (Gamma - B a)^T W (Gamma - B a)`` s.t. ``a >= 0`` with ``W = S^-1``
and ``B = [e_1..e_K; r x e_1..r x e_K]`` (6 x K, K cone edges ``e_k`` at contact point ``r``). Because the contact
transmits force only, ``B a = G f`` with ``G = [I; [r]x]`` (6 x 3) and ``f = sum a_k e_k`` ranging over the friction
cone C. The problem is therefore the projection of ``f* = M^-1 G^T W Gamma`` onto the polyhedral cone C in the
metric ``M = G^T W G``. The optimum lies in C's interior, in the relative interior of one of its K faces (adjacent
edge pairs), on one of its K edge rays, or at the apex; each case is an unconstrained least-squares problem of size
3, 2, 1 or 0, and the optimum is the best feasible candidate. This is exact (equal to NNLS; tested against
``scipy.optimize.nnls``) and fully vectorised over any leading batch dimensions, with no iteration.
Written here because no library solves millions of tiny cone projections in one array program.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.se3 import skew

Array = NDArray[np.float64]


def friction_cone_edges(normals_in: Array, mu: float, n_edges: int) -> Array:
    """Edges ``e_k = n + mu (cos phi_k t1 + sin phi_k t2)`` of the linearised cone; (..., 3) -> (..., K, 3).

    ``normals_in`` are unit inward normals (the direction the environment pushes the object).
    """
    n = np.asarray(normals_in, dtype=np.float64)
    helper = np.where(np.abs(n[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    t2 = np.cross(n, t1)
    phi = 2.0 * np.pi * np.arange(n_edges) / n_edges
    edges = n[..., None, :] + mu * (np.cos(phi)[:, None] * t1[..., None, :] + np.sin(phi)[:, None] * t2[..., None, :])
    return np.asarray(edges, dtype=np.float64)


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


def fit_contact(points: Array, edges: Array, wrench: Array, weight: Array) -> ContactFit:
    """Best non-negative combination of cone edges explaining ``wrench``; exact, batched.

    Args:
        points: (..., 3) contact points in the wrench's frame, m.
        edges: (..., K, 3) cone edges at those points (``friction_cone_edges``), ordered around the cone.
        wrench: (..., 6) measured external wrench [F (N); T (N m)] about the same origin; broadcasts.
        weight: (..., 6, 6) inverse noise covariance W; broadcasts.

    Returns:
        ``ContactFit`` with objective (...,) and force (..., 3).

    """
    pts = np.asarray(points, dtype=np.float64)
    batch = np.broadcast_shapes(pts.shape[:-1], np.shape(wrench)[:-1], np.shape(weight)[:-2])
    W = np.broadcast_to(weight, (*batch, 6, 6))
    S = skew(np.broadcast_to(pts, (*batch, 3)))
    # M = G^T W G with G = [I; S]: expanded by blocks so that every product is a batched 3x3 matmul (fast), not einsum
    w_ff, w_ft, w_tt = W[..., :3, :3], W[..., :3, 3:], W[..., 3:, 3:]
    ws = w_ft @ S
    M = w_ff + ws + np.swapaxes(ws, -1, -2) + np.swapaxes(S, -1, -2) @ w_tt @ S
    wg = (W @ np.broadcast_to(wrench, (*batch, 6))[..., None])[..., 0]  # W Gamma = [u; v]
    b = wg[..., :3] - (S @ wg[..., 3:, None])[..., 0]  # G^T W Gamma = u + S^T v = u - S v
    c = np.einsum("...i,...i->...", np.broadcast_to(wrench, (*batch, 6)), wg)

    Me = edges @ M  # rows are (M e_k)^T since M is symmetric, (..., K, 3)
    eMe = np.sum(edges * Me, axis=-1)
    eb = (edges @ b[..., None])[..., 0]
    cands_obj = [c[..., None]]  # apex, f = 0
    cands_f = [np.zeros((*batch, 1, 3))]
    # edge rays: t = e.b / e'Me, feasible when t >= 0
    t = eb / eMe
    cands_obj.append(np.where(t >= 0, c[..., None] - eb * t, np.inf))
    cands_f.append(t[..., None] * edges)
    # faces between adjacent edges k, k+1: 2x2 normal equations
    k_next = np.roll(np.arange(edges.shape[-2]), -1)
    e2 = edges[..., k_next, :]
    a11, a22 = eMe, eMe[..., k_next]
    a12 = np.sum(edges * Me[..., k_next, :], axis=-1)
    b1, b2 = eb, eb[..., k_next]
    det = a11 * a22 - a12 * a12
    safe = np.abs(det) > 1e-300
    det = np.where(safe, det, 1.0)
    al1 = (a22 * b1 - a12 * b2) / det
    al2 = (a11 * b2 - a12 * b1) / det
    cands_obj.append(np.where(safe & (al1 >= 0) & (al2 >= 0), c[..., None] - (b1 * al1 + b2 * al2), np.inf))
    cands_f.append(al1[..., None] * edges + al2[..., None] * e2)
    # interior: the unconstrained f* lies inside every face's half-space
    f_star = np.linalg.solve(M, b[..., None])[..., 0]
    face_normals = np.cross(edges, e2)
    axis = edges.mean(axis=-2)
    sign = np.sign(np.sum(face_normals * axis[..., None, :], axis=-1))
    inside = (np.sum(face_normals * f_star[..., None, :], axis=-1) * sign >= 0).all(axis=-1)
    cands_obj.append(np.where(inside, c - np.sum(b * f_star, axis=-1), np.inf)[..., None])
    cands_f.append(f_star[..., None, :])
    objs = np.concatenate(cands_obj, axis=-1)
    forces = np.concatenate(cands_f, axis=-2)
    best = np.argmin(objs, axis=-1)
    best_obj = np.take_along_axis(objs, best[..., None], axis=-1)[..., 0]
    best_f = np.take_along_axis(forces, best[..., None, None], axis=-2)[..., 0, :]
    return ContactFit(objective=np.maximum(best_obj, 0.0), force=best_f)
