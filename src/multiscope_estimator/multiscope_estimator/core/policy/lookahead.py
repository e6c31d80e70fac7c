"""Look-ahead for a poke: the tool poses the earlier pokes leave open, and how well a line tells them apart.

Why: a poke tells the tool pose one equation, that its surface passes through the contact point (the wrench's
line of action places it, the probe's pose where along it; the friction cone leaves the normal free within about
27 deg). After two pokes the tool's three unknowns (x, z, theta) meet two equations, so the poses that explain them
form curves through the prior box. The linearised design (``design.design_gain``) sees the curve's tangent at the
estimate only; the estimate after two pokes lies 1 cm from the truth on average, and a line that cuts the curve
steeply there may meet it twice (two poses that predict the same stop depth) or miss the tool further along it.
On tuning seeds 1300-1369 the design scored the first 12 candidates of a third poke within 20 % of each other while
the best of them gave task success in every trial the poke oracle tried (``multiscope diagnose poke_oracle``).

``explaining_curve`` samples those curves: the estimated contacts of the earlier pokes (EE frame, moved onto the
surface at the estimate, ``design.past_lines``) are held fixed, a grid over a prior-sized box about the estimate
keeps the poses whose surface passes near every contact, and a few Gauss-Newton steps in (x, z) at each kept
pose's theta put it on the surface. Kept: contacts met within ``lookahead_cone`` of the measured push (the
friction cone, with slack) and with the tool's outside in front of them along the push (the probe came from there).

``ambiguity`` scores each candidate line by a discrete Bayes over the curve's poses, each equally likely: a pose
predicts a stop depth (or a miss, or a slide off an edge: no depth); the truth's depth is read with noise
``sigma``; the posterior over the poses is what stays open. The score is minus the expected root-mean-square
lever-weighted distance between the truth and a pose drawn from that posterior (m): 0 where the line tells every
pose apart, the curve's own spread where it tells none.

Written by hand: the curve is two SDF lookups per grid pose and a 2 x 2 Gauss-Newton step, on the estimator's own
SDF grid (the one home of the tool's geometry); no library samples the zero set of two such functions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import se2_to_matrix

Array = NDArray[np.float64]


def _in_object(poses: Array, points_ee: Array) -> tuple[Array, Array]:
    """Each pose's rotation (M, 3, 3) and the points (P, 3; EE frame) in each pose's object frame (M, P, 3)."""
    m = se2_to_matrix(poses)
    rot, t = m[:, :3, :3], m[:, :3, 3]
    return rot, np.einsum("mji,mpj->mpi", rot, points_ee[None] - t[:, None])  # x_obj = R^T (x_ee - t)


def _distances(tool: ObjectModel, poses: Array, points_ee: Array) -> Array:
    """Signed distance (M, P) of each point from the tool's surface at each pose."""
    obj = _in_object(poses, points_ee)[1]
    return np.asarray(tool.sdf(obj.reshape(-1, 3)).reshape(obj.shape[:2]), dtype=np.float64)


def _residuals(tool: ObjectModel, poses: Array, contacts_ee: Array) -> tuple[Array, Array]:
    """``_distances`` of the contacts, and the SDF's gradient there (M, P, 3; EE axes)."""
    rot, obj = _in_object(poses, contacts_ee)
    dist = tool.sdf(obj.reshape(-1, 3)).reshape(obj.shape[:2])
    grad = tool.sdf.gradient(obj.reshape(-1, 3)).reshape(obj.shape)
    return dist, np.einsum("mij,mpj->mpi", rot, grad)


def explaining_curve(
    tool: ObjectModel,
    estimate: Array,
    contacts_ee: Array,
    pushes_ee: Array,
    half_widths: Array,
    grid: tuple[float, float, float],
    cone_rad: float,
    max_points: int,
) -> Array:
    """Tool poses (M, 3) about ``estimate`` (3,) whose surface passes through every contact (P, 3; EE frame).

    ``pushes_ee`` (P, 3): the measured push directions (the tool's inward normal within the friction cone);
    ``half_widths`` (m, m, rad) the box searched about the estimate, ``grid`` its spacing; ``cone_rad`` the largest
    angle kept between a pose's inward normal at a contact and the push. The estimate is always the first row;
    at most ``max_points`` rows, spread evenly over theta.
    """
    est = np.asarray(estimate, dtype=np.float64)
    half_widths = np.asarray(half_widths, dtype=np.float64)
    axes = [est[i] + np.arange(-half_widths[i], half_widths[i] + 1e-12, grid[i]) for i in range(3)]
    poses = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    poses = poses[np.all(np.abs(_distances(tool, poses, contacts_ee)) < max(grid[0], grid[1]), axis=1)]
    for _ in range(4):  # Gauss-Newton in (x, z) at fixed theta: r(t) = sdf(R^T (c - t)), dr/dt = -R grad
        dist, grad = _residuals(tool, poses, contacts_ee)
        jac = -grad[:, :, [0, 2]]  # (M, P, 2)
        # the least-norm step (a pseudo-inverse): where the contacts lie on one face, (x, z) along it is left as it is
        poses[:, :2] -= np.einsum("mip,mp->mi", np.linalg.pinv(jac, rcond=1e-3), dist)
    dist, grad = _residuals(tool, poses, contacts_ee)
    inward = -grad / np.maximum(np.linalg.norm(grad, axis=-1, keepdims=True), 1e-12)
    ok = np.all(np.abs(dist) < 3e-4, axis=1) & np.all(np.sum(inward * pushes_ee[None], -1) >= np.cos(cone_rad), 1)
    for back in (0.003, 0.008):  # outside the tool before each contact, along the push: where the probe came from
        ok &= np.all(_distances(tool, poses, contacts_ee - back * pushes_ee) > 0.0, axis=1)
    ok &= np.all(np.abs(poses - est) <= half_widths + 1e-9, axis=1)
    poses = poses[ok]
    if len(poses):  # one pose per cell of 1 mm and 1 deg
        _, first = np.unique(np.round(poses / [1e-3, 1e-3, np.deg2rad(1.0)]), axis=0, return_index=True)
        poses = poses[np.sort(first)]
        poses = poses[np.argsort(poses[:, 2], kind="stable")]
        if len(poses) > max_points - 1:
            poses = poses[np.linspace(0, len(poses) - 1, max_points - 1).round().astype(int)]
    return np.asarray(np.vstack([est, poses]), dtype=np.float64)


def ambiguity(depths: Array, hits: Array, poses: Array, sigma: float, lever_m: float) -> Array:
    """Minus the expected RMS lever-weighted distance (m) between the truth and the posterior, per line (K,).

    ``depths``, ``hits`` (K, M): each line's predicted stop depth at each of the curve's ``poses`` (M, 3) and whether
    it meets the tool there (a miss or a slide: no depth). The truth is each pose in turn, equally likely; the
    posterior over the poses weighs each by the Gaussian likelihood of the truth's depth (``sigma``, m) where both
    hit, 1 where both miss, 0 where one hits and the other misses.
    """
    step = np.asarray(poses, dtype=np.float64)[:, None, :] - np.asarray(poses)[None, :, :]  # (M, M, 3)
    step[..., 2] = lever_m * np.arctan2(np.sin(step[..., 2]), np.cos(step[..., 2]))
    d2 = np.sum(step**2, axis=-1)  # (M, M)
    diff = depths[:, :, None] - depths[:, None, :]  # (K, M, M)
    met = np.asarray(hits, dtype=bool)
    both = met[:, :, None] & met[:, None, :]
    neither = ~met[:, :, None] & ~met[:, None, :]
    like = np.where(both, np.exp(-0.5 * np.square(diff / sigma)), np.where(neither, 1.0, 0.0))
    post = like / like.sum(axis=-1, keepdims=True)  # rows: the truth; each row holds at least the truth itself
    return np.asarray(-np.sqrt(np.einsum("kij,ij->k", post, d2) / len(poses)), dtype=np.float64)
