"""CLPs on the measured wrench's line of action: deterministic contact candidates per OPP (``clp_init = "line"``).

A point contact transmits a force with no moment about the contact point, so the contact lies on the wrench's line
of action ``{p0 + t u}``, ``u = f / |f|``, ``p0 = (f x tau) / |f|^2`` (EE frame: it does not depend on the pose).
Under an OPP the line is fixed in the object frame as well, and the contact is where it meets the surface with the
force pushing the object inward. CPFGrasp finds such points by a random walk on the surface, so one pose scores
differently from run to run: on tuning seed 1000 (wrench) a fresh CPF gave the same pose pair's score a standard
deviation of 0.3-0.45 while the filter's 30 selected pairs differed by 0.02, so the pair selection ranked CPF luck.
Here the CLPs are the surface samples nearest the line, inward-facing ones first: the same pose always gets the
same CLPs, and ``cpf.measure`` weighs them by the exact friction-cone fit as before. Sampling the line every
``spacing`` and snapping each point (``ObjectModel.snap_index``) finds those samples without a search over the
whole surface. No library intersects many lines with a point-sampled surface in one batch.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.cpf import ClpSet
from multiscope_estimator.core.objects import ObjectModel
from multiscope_estimator.core.se3 import invert, rotate_vectors, transform_points

Array = NDArray[np.float64]
MIN_FORCE = 0.2  # N: below this the line of action is not defined well enough (torque noise / force)
_OUTWARD_PENALTY = 1.0  # m^2 added to an outward-facing sample's squared distance: only if no inward one is near
_REPEAT_PENALTY = 10.0  # m^2 added to a sample already taken for this OPP


def line_of_action(wrench_ee: Array) -> tuple[Array, Array] | None:
    """(p0, u): the line of action's point nearest the origin (m) and unit direction, EE frame.

    None if the force of the wrench [F; T] is under ``MIN_FORCE``.
    """
    f, tau = wrench_ee[:3], wrench_ee[3:]
    norm = float(np.linalg.norm(f))
    if norm < MIN_FORCE:
        return None
    return np.cross(f, tau) / norm**2, f / norm


def line_clps(model: ObjectModel, ee_T_obj: Array, wrench_ee: Array, n_clp: int, spacing: float) -> ClpSet | None:
    """``n_clp`` CLPs per OPP (``ee_T_obj`` (n, 4, 4)) nearest the wrench's line of action; None if it has none.

    Per OPP: the line is sampled every ``spacing`` m (at most) where it crosses the box around the surface samples,
    each point snapped to a sample, and the ``n_clp`` distinct samples nearest the line taken, those whose inward
    normal has the force pushing in (``u . n_in > 0``) before the others.
    """
    line = line_of_action(wrench_ee)
    if line is None:
        return None
    obj_T_ee = invert(ee_T_obj)
    p0 = transform_points(obj_T_ee, line[0][None, :])[:, 0]  # (n, 3) object frame
    u = rotate_vectors(obj_T_ee, line[1][None, :])[:, 0]
    lo, hi = model.surface_bounds
    lo, hi = lo - spacing, hi + spacing
    with np.errstate(divide="ignore", invalid="ignore"):  # axis-parallel lines: slabs at +-inf
        t1, t2 = (lo - p0) / u, (hi - p0) / u
    t1 = np.where(np.isnan(t1), -np.inf, t1)
    t2 = np.where(np.isnan(t2), np.inf, t2)
    t_in = np.minimum(t1, t2).max(axis=1)
    t_out = np.maximum(t1, t2).min(axis=1)
    misses = ~(t_out > t_in) | ~np.isfinite(t_in) | ~np.isfinite(t_out)
    t_in, t_out = np.where(misses, -spacing, t_in), np.where(misses, spacing, t_out)  # misses: near p0 (outside)
    n_points = int(np.ceil(np.linalg.norm(hi - lo) / spacing)) + 1
    t = t_in[:, None] + (t_out - t_in)[:, None] * np.linspace(0.0, 1.0, n_points)[None, :]
    points = p0[:, None, :] + t[..., None] * u[:, None, :]  # (n, M, 3)
    idx = model.snap_index(points.reshape(-1, 3)).reshape(points.shape[:2])
    repeat = np.zeros(idx.shape, dtype=bool)  # neighbouring line points snap to the same sample
    repeat[:, 1:] = idx[:, 1:] == idx[:, :-1]
    samples = model.surface_points[idx]
    normals = model.surface_normals[idx]
    rel = samples - p0[:, None, :]
    along = np.einsum("nmi,ni->nm", rel, u)
    distance = np.einsum("nmi,nmi->nm", rel, rel) - along**2  # squared distance to the line (orders the same)
    inward = np.einsum("nmi,ni->nm", normals, u) > 0.0
    key = distance + _OUTWARD_PENALTY * ~inward + _REPEAT_PENALTY * repeat
    if key.shape[1] > n_clp:
        take = np.argpartition(key, n_clp - 1, axis=1)[:, :n_clp]
    else:  # fewer line points than CLPs: repeat the best
        take = np.argsort(key, axis=1)
        take = np.concatenate([take, np.repeat(take[:, :1], n_clp - take.shape[1], axis=1)], axis=1)
    rows = np.arange(len(idx))[:, None]
    chosen = idx[rows, take]
    return ClpSet(model.surface_points[chosen], model.surface_normals[chosen])
