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
    G = contact_jacobian(points)
    WG = np.einsum("...ij,...jk->...ik", weight, G)
    M = np.einsum("...ji,...jk->...ik", G, WG)  # (..., 3, 3)
    b = np.einsum("...ji,...j->...i", WG, wrench)  # G^T W Gamma, (..., 3)
    c = np.einsum("...i,...ij,...j->...", wrench, weight, wrench)
    c = np.broadcast_to(c, M.shape[:-2])

    # apex: f = 0
    best_obj = c.copy()
    best_f = np.zeros((*M.shape[:-2], 3))

    def consider(obj: Array, f: Array, feasible: NDArray[np.bool_]) -> None:
        better = feasible & (obj < best_obj)
        best_obj[...] = np.where(better, obj, best_obj)
        best_f[...] = np.where(better[..., None], f, best_f)

    Me = np.einsum("...ij,...kj->...ki", M, edges)  # M e_k, (..., K, 3)
    eMe = np.einsum("...ki,...ki->...k", edges, Me)
    eb = np.einsum("...ki,...i->...k", edges, b)
    # edge rays: t = e.b / e'Me >= 0
    t = eb / eMe
    for k in range(edges.shape[-2]):
        consider(c - eb[..., k] * t[..., k], t[..., k, None] * edges[..., k, :], t[..., k] >= 0)
    # faces between adjacent edges k, k+1
    k_next = np.roll(np.arange(edges.shape[-2]), -1)
    e1, e2 = edges, edges[..., k_next, :]
    a11, a22 = eMe, eMe[..., k_next]
    a12 = np.einsum("...ki,...ki->...k", e1, Me[..., k_next, :])
    b1, b2 = eb, eb[..., k_next]
    det = a11 * a22 - a12 * a12
    safe = np.abs(det) > 1e-300
    det = np.where(safe, det, 1.0)
    al1 = (a22 * b1 - a12 * b2) / det
    al2 = (a11 * b2 - a12 * b1) / det
    for k in range(edges.shape[-2]):
        f = al1[..., k, None] * e1[..., k, :] + al2[..., k, None] * e2[..., k, :]
        obj = c - (b1[..., k] * al1[..., k] + b2[..., k] * al2[..., k])
        consider(obj, f, safe[..., k] & (al1[..., k] >= 0) & (al2[..., k] >= 0))
    # interior: unconstrained f* inside every face's half-space
    f_star = np.linalg.solve(M, b[..., None])[..., 0]
    face_normals = np.cross(e1, e2)  # outward-or-inward; orient towards the cone axis (mean edge)
    axis = edges.mean(axis=-2)
    sign = np.sign(np.einsum("...ki,...i->...k", face_normals, axis))
    inside = (np.einsum("...ki,...i->...k", face_normals, f_star) * sign >= 0).all(axis=-1)
    consider(c - np.einsum("...i,...i->...", b, f_star), f_star, inside)
    return ContactFit(objective=np.maximum(best_obj, 0.0), force=best_f)
