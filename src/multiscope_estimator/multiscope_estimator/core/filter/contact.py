"""Exact friction-cone fit of a point contact to a measured wrench (the CPFGrasp measurement model).

SCOPE's per-CLP problem is the QP ``min_a 1/2 (Gamma - B a)^T W (Gamma - B a)`` s.t. ``a >= 0`` with ``W = S^-1``
and ``B = [e_1..e_K; r x e_1..r x e_K]`` (6 x K, K cone edges ``e_k`` at contact point ``r``). Because the contact
transmits force only, ``B a = G f`` with ``G = [I; [r]x]`` (6 x 3) and ``f = sum a_k e_k`` ranging over the friction
cone C. The problem is therefore the projection of ``f* = M^-1 G^T W Gamma`` onto the polyhedral cone C in the
metric ``M = G^T W G``. The optimum lies in C's interior, in the relative interior of one of its K faces (adjacent
edge pairs), on one of its K edge rays, or at the apex; each case is an unconstrained least-squares problem of size
3, 2, 1 or 0, and the optimum is the best feasible candidate. This is exact (equal to NNLS; tested against
``scipy.optimize.nnls``), batched over any leading dimensions, with no iteration.

Each problem is solved in its contact's local frame ``F = [t1 t2 n]``, where the cone edges are the same constants
for every problem: the metric there is ``F^T M F = H^T W H`` with ``H = G F`` (columns ``[a; r x a]`` for the axes
``a`` of F). Written here because no library solves millions of tiny cone projections (NNLS per problem is 30-40x
slower); compiled per problem (``core.jit``): as a numpy array program over the batch it spent most of its time in
interpreter overhead on arrays of a few hundred elements (0.9 ms against 0.15 ms for the filter's 800 problems).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.common.jit import contiguous, kernel
from multiscope_estimator.core.geometry.se3 import cross, skew

Array = NDArray[np.float64]


def contact_frames(normals_in: Array) -> Array:
    """Local contact frames ``[t1 t2 n]`` (..., 3, 3) as columns, for unit inward normals ``n`` (..., 3)."""
    n = contiguous(normals_in)
    rows = np.empty((*n.shape[:-1], 3, 3))
    _frames_kernel(n.reshape(-1, 3), rows.reshape(-1, 3, 3))
    return np.swapaxes(rows, -1, -2)


def cone_edges_local(mu: float, n_edges: int) -> Array:
    """Cone edges ``(mu cos phi_k, mu sin phi_k, 1)`` in the local contact frame, (K, 3), ordered around the cone."""
    phi = 2.0 * np.pi * np.arange(n_edges) / n_edges
    return np.stack([mu * np.cos(phi), mu * np.sin(phi), np.ones(n_edges)], axis=1)


@functools.cache
def _cone_constants(mu: float, n_edges: int) -> tuple[Array, Array]:
    """The local edges (K, 3) of one linearised cone and the inward normals of its K faces (k, k+1) (K, 3).

    Computed once per cone for ``fit_contact`` (private: writeable only because the kernel's signature is).
    """
    eps = cone_edges_local(mu, n_edges)
    face_normals = cross(eps, np.roll(eps, -1, axis=0))  # point into the cone (towards +z): counter-clockwise edges
    return contiguous(eps), contiguous(face_normals)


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


@kernel("void(float64, float64, float64, float64[:, ::1])")
def _frame_rows(n0: float, n1: float, n2: float, out: Array) -> None:
    """Write the rows ``t1``, ``t2`` and ``n`` of the contact frame of the unit normal ``n`` into ``out`` (3, 3).

    ``t1 = n x e_x`` (``n x e_y`` where ``|n_x| >= 0.9``, far from parallel), normalised; ``t2 = n x t1``.
    """
    if abs(n0) < 0.9:
        t0, t1, t2 = 0.0, n2, -n1
    else:
        t0, t1, t2 = -n2, 0.0, n0
    s = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    t0, t1, t2 = t0 / s, t1 / s, t2 / s
    out[0, 0], out[0, 1], out[0, 2] = t0, t1, t2
    out[1, 0], out[1, 1], out[1, 2] = n1 * t2 - n2 * t1, n2 * t0 - n0 * t2, n0 * t1 - n1 * t0
    out[2, 0], out[2, 1], out[2, 2] = n0, n1, n2


@kernel("void(float64[:, ::1], float64[:, :, ::1])")
def _frames_kernel(normals: Array, out: Array) -> None:
    """``out[i]`` (3, 3): the frame rows of ``normals[i]`` (``_frame_rows``)."""
    for i in range(normals.shape[0]):
        _frame_rows(normals[i, 0], normals[i, 1], normals[i, 2], out[i])


@kernel(
    "void(float64[:, ::1], float64[:, ::1], float64[:, ::1], float64[::1], float64, float64[:, ::1], float64[:, ::1],"
    " float64[::1], float64[:, ::1])"
)
def _fit_kernel(
    points: Array,
    normals: Array,
    weight: Array,
    wg: Array,
    c: float,
    eps: Array,
    face_normals: Array,
    objective: Array,
    force: Array,
) -> None:
    """Per problem i: the cone projection of the module docstring; writes ``objective[i]`` and ``force[i]`` (EE axes).

    ``wg`` = W Gamma, ``c`` = Gamma^T W Gamma; ``eps`` (K, 3) local cone edges ordered around the cone,
    ``face_normals`` (K, 3) inward normals of the faces (k, k+1). Candidates are compared in the order apex, edges,
    faces, interior, the first of equal objectives kept.
    """
    n_edges = eps.shape[0]
    ax = np.empty((3, 3))  # rows t1, t2, n: the local contact frame
    h = np.empty((3, 6))  # h_j = G a_j = [a_j; r x a_j] for the frame's axes a_j
    wh = np.empty((3, 6))
    m = np.empty((3, 3))  # the metric in the local frame: m_jk = h_j^T W h_k (= (F^T G^T W G F)_jk)
    b = np.empty(3)  # b_j = h_j^T W Gamma (= F^T G^T W Gamma)
    e_m_e = np.empty(n_edges)
    e_b = np.empty(n_edges)
    for i in range(points.shape[0]):
        _frame_rows(normals[i, 0], normals[i, 1], normals[i, 2], ax)
        r0, r1, r2 = points[i, 0], points[i, 1], points[i, 2]
        for j in range(3):
            a0, a1, a2 = ax[j, 0], ax[j, 1], ax[j, 2]
            h[j, 0], h[j, 1], h[j, 2] = a0, a1, a2
            h[j, 3], h[j, 4], h[j, 5] = r1 * a2 - r2 * a1, r2 * a0 - r0 * a2, r0 * a1 - r1 * a0
            for q in range(6):
                acc = 0.0
                for p in range(6):
                    acc += weight[q, p] * h[j, p]
                wh[j, q] = acc
        for j in range(3):
            acc = 0.0
            for p in range(6):
                acc += h[j, p] * wg[p]
            b[j] = acc
            for k in range(j, 3):
                acc = 0.0
                for p in range(6):
                    acc += h[j, p] * wh[k, p]
                m[j, k] = acc
                m[k, j] = acc
        best, case, best_k, coef1, coef2 = c, 0, 0, 0.0, 0.0  # case 0 apex, 1 edge, 2 face, 3 interior
        for k in range(n_edges):
            e0, e1, e2 = eps[k, 0], eps[k, 1], eps[k, 2]
            me0 = m[0, 0] * e0 + m[0, 1] * e1 + m[0, 2] * e2
            me1 = m[1, 0] * e0 + m[1, 1] * e1 + m[1, 2] * e2
            me2 = m[2, 0] * e0 + m[2, 1] * e1 + m[2, 2] * e2
            e_m_e[k] = e0 * me0 + e1 * me1 + e2 * me2
            e_b[k] = e0 * b[0] + e1 * b[1] + e2 * b[2]
        for k in range(n_edges):  # edge rays: 1 x 1 normal equation
            t = e_b[k] / e_m_e[k]
            if t >= 0:  # False for NaN
                obj = c - e_b[k] * t
                if obj < best:
                    best, case, best_k, coef1 = obj, 1, k, t
        for k in range(n_edges):  # faces (k, k+1): 2 x 2 normal equations
            kn = (k + 1) % n_edges
            f0, f1, f2 = eps[kn, 0], eps[kn, 1], eps[kn, 2]
            mf0 = m[0, 0] * f0 + m[0, 1] * f1 + m[0, 2] * f2
            mf1 = m[1, 0] * f0 + m[1, 1] * f1 + m[1, 2] * f2
            mf2 = m[2, 0] * f0 + m[2, 1] * f1 + m[2, 2] * f2
            e_m_n = eps[k, 0] * mf0 + eps[k, 1] * mf1 + eps[k, 2] * mf2
            det = e_m_e[k] * e_m_e[kn] - e_m_n * e_m_n
            if abs(det) > 1e-300:
                al1 = (e_m_e[kn] * e_b[k] - e_m_n * e_b[kn]) / det
                al2 = (e_m_e[k] * e_b[kn] - e_m_n * e_b[k]) / det
                if al1 >= 0 and al2 >= 0:
                    obj = c - (e_b[k] * al1 + e_b[kn] * al2)
                    if obj < best:
                        best, case, best_k, coef1, coef2 = obj, 2, k, al1, al2
        # interior: the 3 x 3 system by cofactors (symmetric positive definite)
        m00, m01, m02, m11, m12, m22 = m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2]
        c00, c01, c02 = m11 * m22 - m12 * m12, m02 * m12 - m01 * m22, m01 * m12 - m02 * m11
        c11, c12, c22 = m00 * m22 - m02 * m02, m01 * m02 - m00 * m12, m00 * m11 - m01 * m01
        det = m00 * c00 + m01 * c01 + m02 * c02
        x0 = (c00 * b[0] + c01 * b[1] + c02 * b[2]) / det
        x1 = (c01 * b[0] + c11 * b[1] + c12 * b[2]) / det
        x2 = (c02 * b[0] + c12 * b[1] + c22 * b[2]) / det
        inside = True
        for k in range(n_edges):
            if not x0 * face_normals[k, 0] + x1 * face_normals[k, 1] + x2 * face_normals[k, 2] >= 0:
                inside = False
                break
        if inside:
            obj = c - (b[0] * x0 + b[1] * x1 + b[2] * x2)
            if obj < best:
                best, case = obj, 3
        objective[i] = max(best, 0.0)
        l0 = l1 = l2 = 0.0  # the force in the local frame
        if case == 1:
            l0, l1, l2 = coef1 * eps[best_k, 0], coef1 * eps[best_k, 1], coef1 * eps[best_k, 2]
        elif case == 2:
            kn = (best_k + 1) % n_edges
            l0 = coef1 * eps[best_k, 0] + coef2 * eps[kn, 0]
            l1 = coef1 * eps[best_k, 1] + coef2 * eps[kn, 1]
            l2 = coef1 * eps[best_k, 2] + coef2 * eps[kn, 2]
        elif case == 3:
            l0, l1, l2 = x0, x1, x2
        for q in range(3):
            force[i, q] = l0 * ax[0, q] + l1 * ax[1, q] + l2 * ax[2, q]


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
    r = contiguous(points).reshape(-1, 3)
    normals = contiguous(normals_in).reshape(-1, 3)
    if normals.shape != r.shape or np.shape(wrench) != (6,) or np.shape(weight) != (6, 6):
        raise ValueError("fit_contact needs points and normals (..., 3) alike, wrench (6,) and weight (6, 6)")
    w = contiguous(weight)
    gamma = np.asarray(wrench, dtype=np.float64)
    wg = contiguous(w @ gamma)
    eps, face_normals = _cone_constants(float(mu), int(n_edges))
    objective = np.empty(len(r))
    force = np.empty((len(r), 3))
    _fit_kernel(r, normals, w, wg, float(gamma @ wg), eps, face_normals, objective, force)
    return ContactFit(objective=objective.reshape(shape), force=force.reshape((*shape, 3)))
