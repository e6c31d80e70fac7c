"""What a candidate poke would measure, for each tool particle: the line sphere-traced on the tool's SDF.

A candidate is a line in the tool arm's EE frame: the probe moves along ``approach_ee`` from ``standoff_m`` before
``point_ee`` until it touches. For each tool particle the line is sphere-traced against the tool's SDF in that
particle's pose (``SdfGrid``, vectorised over all candidates and particles); the first hit predicts the outcome
the estimator would measure:

- the tool arm's wrench (core convention, environment on tool): a frictionless push of ``force_n`` N along the
  inward normal at the hit, and its torque about the EE origin;
- the depth along the line at which the probe stops (the probe arm's kinematics measure it).

A contact more oblique than ``min_incidence_cos`` counts as a miss: the probe would slide off an edge, and such
outcomes jump between particles (a Gaussian measure of their spread would overrate them).

Written by hand rather than taken from a library: the ray casts are sphere tracing on the estimator's own SDF grid
(the one home of the tool geometry here); a mesh ray caster (trimesh) would trace the mesh, not the surface the
estimator scores.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import cross, se2_to_matrix
from multiscope_estimator.core.policy.config import PolicyConfig

Array = NDArray[np.float64]


def trace(tool: ObjectModel, origins: Array, directions: Array, max_dist: float, config: PolicyConfig) -> Array:
    """Distance along each ray (object frame, (R, 3)) to the tool's surface; ``inf`` where it misses."""
    t = np.zeros(len(origins))
    hit = np.zeros(len(origins), dtype=bool)
    live = np.ones(len(origins), dtype=bool)
    for _ in range(config.max_steps):
        if not live.any():
            break
        d = tool.sdf(origins[live] + t[live, None] * directions[live])
        now = d < config.hit_tolerance_m
        ids = np.flatnonzero(live)
        hit[ids[now]] = True
        t[ids[~now]] += np.maximum(d[~now], config.hit_tolerance_m / 2)
        live[ids[now]] = False
        live[ids[t[ids] > max_dist]] = False
    return np.where(hit, t, np.inf)


def predicted_outcomes(
    tool: ObjectModel, poses: Array, points_ee: Array, approaches_ee: Array, config: PolicyConfig
) -> tuple[Array, Array]:
    """Outcomes (K, N, 7): tool wrench (6, EE frame) and stop depth along the line (m); and hits (K, N)."""
    k, n = len(points_ee), len(poses)
    ee_t_obj = np.stack([se2_to_matrix(p) for p in poses])  # (N, 4, 4)
    rot, trans = ee_t_obj[:, :3, :3], ee_t_obj[:, :3, 3]
    starts_ee = points_ee - config.standoff_m * approaches_ee  # (K, 3)
    # into each particle's object frame: x_obj = R^T (x_ee - t)
    o = np.einsum("nji,knj->kni", rot, starts_ee[:, None, :] - trans[None])
    d = np.einsum("nji,kj->kni", rot, approaches_ee)
    depth = trace(tool, o.reshape(-1, 3), d.reshape(-1, 3), 2 * config.standoff_m, config).reshape(k, n)
    hits = np.isfinite(depth)
    contact_obj = o + np.where(hits, depth, 0.0)[..., None] * d
    outward = tool.sdf.gradient(contact_obj.reshape(-1, 3)).reshape(k, n, 3)
    # an oblique contact (an edge, a grazing face) is no poke: the probe slides; counted with the misses
    hits &= -np.sum(outward * d, axis=-1) >= config.min_incidence_cos
    force_ee = -config.force_n * np.einsum("nij,knj->kni", rot, outward)  # pushed along the inward normal
    contact_ee = np.einsum("nij,knj->kni", rot, contact_obj) + trans[None]
    outcomes = np.concatenate([force_ee, cross(contact_ee, force_ee), np.where(hits, depth, 0.0)[..., None]], -1)
    return outcomes, hits
