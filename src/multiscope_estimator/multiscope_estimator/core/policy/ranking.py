"""Active next-poke selection: rank candidate pokes by how much their outcome differs across the particle set.

A candidate is a line in the tool arm's EE frame: the probe moves along ``approach_ee`` through ``point_ee`` (where
the current mean estimate puts the tool's surface) until it touches, as a real cell would execute it
(``candidate_lines``). What each tool particle predicts the poke would measure, its wrench and the depth at which
the probe stops, is ``outcomes.predicted_outcomes``.

The estimator reads a wrench through a friction cone, so of the tool a poke tells it where the surface crosses the
line, not the normal there: the design counts the depth alone (``design_outcome = "depth"``, the default);
``"wrench"`` counts the frictionless wrench too, as if the push measured the normal (see the field's comment for
the tuning that chose between them).

Candidates are ranked by the expected reduction of the tool pose's variance (linear-Gaussian, rotation weighted by
``lever_m``: what the task needs; ``objective = "pose"``) or by the expected information of the whole outcome.
Both read the particles' spread, which after a few pokes is far narrower than the error, so they stop seeing what
is still unknown. ``objective = "design"`` (the default) does not read the spread: sequential Bayesian design on
the linearised outcome model (``design``), averaged over the highest-weighted particles. With ``lookahead_at``
the candidates are scored by the look-ahead over the poses the earlier pokes leave open (``lookahead``), and with
``novelty_bin`` ordered first by how unlike every earlier push they are (``push_similarity``).
The expected information of a candidate (reported either way, and what the stopping rule reads) is the Gaussian
mutual information between the particle (drawn with its weight) and the noisy outcome,
``0.5 log det(I + R^-1 Sigma_y)``, with ``Sigma_y`` the weighted covariance of the predicted outcomes and ``R`` the
measurement noise (Sigma_m of the last poke plus the filter's floor, and ``depth_sigma_m``), times the weighted
fraction of particles for which the line meets the tool at all (a poke that may miss costs a poke). Candidates
where the particles disagree most (the modes the diagnosis calls ambiguous) score highest; a direction every
particle predicts alike scores zero. When to stop is ``stopping``. Deterministic: no randomness at all.

Written by hand rather than taken from a library: the scores are a few log-determinants per candidate on the
estimator's own outcome model.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.objects import ObjectModel, tip_point
from multiscope_estimator.core.geometry.se3 import moved_onto, se2_to_matrix, weighted_se2_mean
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.design import contact_centres, design_gain, laplace_points, past_lines
from multiscope_estimator.core.policy.lookahead import ambiguity, explaining_curve
from multiscope_estimator.core.policy.outcomes import predicted_outcomes
from multiscope_estimator.core.policy.ranked import Ranking
from multiscope_estimator.core.policy.stopping import stop_rule

Array = NDArray[np.float64]


def facing_ee(w_t_ee: Array, from_w: Array, to_w: Array) -> Array:
    """The horizontal world direction ``from_w -> to_w`` in the EE frame of ``w_t_ee`` (``rank``'s ``facing_ee``).

    For example from the tool to the probe arm's base: the side the probe arm can reach.
    """
    towards = np.asarray(to_w, dtype=np.float64) - np.asarray(from_w, dtype=np.float64)
    towards[2] = 0.0
    return np.asarray(np.asarray(w_t_ee)[:3, :3].T @ towards, dtype=np.float64)


def tip_spread_m(probe: ObjectModel, poses: Array, weights: Array) -> float:
    """RMS per-axis spread (m) of the probe's tip over its particles (``poses`` (N, 3), ``weights``), EE frame.

    Where along a poke's line the contact lies is read from the probe's pose: this is how well (``rank``'s
    ``depth_sigma_m``).
    """
    tip = tip_point(probe.mesh)
    m = np.stack([se2_to_matrix(p) for p in np.asarray(poses, dtype=np.float64)])
    tips = m[:, :3, :3] @ tip + m[:, :3, 3]
    w = np.asarray(weights, dtype=np.float64) / np.sum(weights)
    resid = tips - w @ tips
    return float(np.sqrt(w @ np.sum(resid**2, axis=1) / 2))  # in the arm's plane: two axes


def candidate_lines(
    tool: ObjectModel, mean_pose: Array, config: PolicyConfig, facing_ee: Array | None = None
) -> tuple[Array, Array]:
    """Candidate lines (points, unit approach directions), EE frame: surface samples of the tool at its mean pose.

    The samples are spread over the usable surface (every k-th of the model's even-ish samples); ``facing_ee``
    (the direction from the tool towards the probe arm, EE frame) keeps only faces the probe arm can reach.
    """
    rot, t = se2_to_matrix(mean_pose)[:3, :3], se2_to_matrix(mean_pose)[:3, 3]
    pts, inward = tool.surface_points, tool.surface_normals
    ok = (pts[:, 2] > config.min_z_m) & (np.abs(inward[:, 1]) <= config.max_normal_y)
    if facing_ee is not None:
        ok &= (inward @ rot.T) @ np.asarray(facing_ee, dtype=np.float64) < 0.0  # outward normal towards the arm
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    idx = idx[np.linspace(0, len(idx) - 1, min(config.n_candidates, len(idx))).round().astype(int)]
    return pts[idx] @ rot.T + t, inward[idx] @ rot.T


def ranking_belief(result: ActionResult, config: PolicyConfig) -> tuple[Array, Array]:
    """The tool particles (N, 3) and weights (N,) that ``rank`` reads after ``result`` (``config.at_estimate``).

    Where the polish was applied, the particles moved rigidly onto the reported estimate (``se3.moved_onto``): the
    candidates are built on, and the design averaged over, the belief the estimate states, with the filter's
    spread; else the filter's particles as they are.
    """
    poses, weights = result.tool.poses, result.tool.weights
    if not config.at_estimate or result.refinement.get("applied") != 1.0:
        return poses, weights
    return moved_onto(poses, weights / weights.sum(), result.tool.mean), weights


def past_contacts(results: Sequence[ActionResult]) -> list[tuple[Array, Array]]:
    """The tool's estimated contacts (EE-frame points, weights) of each update: ``rank``'s ``past_contacts_ee``."""
    return [(r.tool.contacts.points_ee, r.tool.contacts.weights) for r in results]


def past_pushes(results: Sequence[ActionResult]) -> Array:
    """Unit push directions on the tool (P, 3; EE frame) of each update: ``rank``'s ``past_pushes_ee``.

    The weighted mean of the tool's contact forces, which the filter fits to the measured wrench: the direction the
    probe pushed, the tool's inward normal at the contact, read from the measurement, not from the pose estimate.
    """
    forces = [np.asarray(r.tool.contacts.weights, dtype=np.float64) @ r.tool.contacts.forces_ee for r in results]
    pushes = [f / np.linalg.norm(f) for f in forces if np.linalg.norm(f) > 0]
    return np.asarray(pushes, dtype=np.float64).reshape(-1, 3)


def push_similarity(
    points_ee: Array,
    approaches_ee: Array,
    pushes_ee: Array,
    contacts_ee: list[tuple[Array, Array]] | None,
    config: PolicyConfig,
) -> Array:
    """How alike each candidate (K) is to its most alike earlier push (``novelty_bin`` orders by it), in [-1, 1].

    The cosine of the candidate's approach and the push's direction (its absolute value with ``novelty_axis``);
    with ``novelty_line_m`` > 0 and the earlier pushes' contacts, scaled by exp(-(d / novelty_line_m)^2), d the
    candidate point's distance from the push's line of action (``line_distances``).
    """
    pushes = np.asarray(pushes_ee, dtype=np.float64).reshape(-1, 3)
    cosines = np.asarray(approaches_ee, dtype=np.float64) @ pushes.T
    cosines = np.abs(cosines) if config.novelty_axis else cosines
    if config.novelty_line_m > 0 and contacts_ee is not None and len(contacts_ee) == len(pushes):
        far = line_distances(points_ee, contacts_ee, pushes) / config.novelty_line_m
        cosines = cosines * np.exp(-np.square(far))
    return np.asarray(cosines.max(axis=1), dtype=np.float64)


def line_distances(points_ee: Array, contacts_ee: list[tuple[Array, Array]], pushes_ee: Array) -> Array:
    """Distance (K, P; m) of each candidate point from each earlier push's line of action, EE frame.

    The line of poke p passes through its weighted mean estimated contact (``contacts_ee[p]``: points, weights)
    along its push direction ``pushes_ee[p]`` (unit): the distance is the point's offset across it.
    """
    offsets = np.asarray(points_ee, dtype=np.float64)[:, None, :] - contact_centres(contacts_ee)[None]  # (K, P, 3)
    return np.asarray(np.linalg.norm(np.cross(offsets, np.asarray(pushes_ee)[None]), axis=-1), dtype=np.float64)


def rank(
    tool: ObjectModel,
    poses: Array,
    weights: Array,
    wrench_cov: Array,
    config: PolicyConfig,
    facing_ee: Array | None = None,
    past_contacts_ee: list[tuple[Array, Array]] | None = None,
    past_pushes_ee: Array | None = None,
    depth_sigma_m: float | None = None,
) -> Ranking:
    """Rank candidate pokes for the current tool particles (``poses`` (N, 3), ``weights`` (N,)); see the docstring.

    ``wrench_cov`` is the tool arm's Sigma_m (6, 6) of the last poke (the noise the next one will likely see).
    ``past_contacts_ee``: the earlier pokes' estimated tool contacts (``past_lines``), read by ``"design"`` and by
    the novelty's line distance (``novelty_line_m``); ``past_pushes_ee``: their push directions (``past_pushes``),
    read where ``novelty_bin > 0`` (``push_similarity``).
    ``depth_sigma_m``: how well the stop depth along a line is known (the probe's ``tip_spread_m``), at least
    ``config.depth_sigma_m``; None: ``config.depth_sigma_m``.
    """
    objective = config.first_objective if config.first_objective and not past_contacts_ee else config.objective
    w = np.asarray(weights, dtype=np.float64)
    w = w / w.sum()
    mean, pose_cov = weighted_se2_mean(poses, w)
    points, approaches = candidate_lines(tool, mean, config, facing_ee)
    if len(points) == 0:
        none = np.zeros(0)
        return Ranking(points, approaches, none, none, True, "no candidate poke faces the probe arm", none)
    outcomes, hits = predicted_outcomes(tool, poses, points, approaches, config)
    floor = np.repeat(np.square(np.asarray(config.wrench_sigma_floor)), 3)
    noise = np.zeros((7, 7))
    noise[:6, :6] = np.asarray(wrench_cov) + np.diag(floor)
    noise[6, 6] = max(config.depth_sigma_m, depth_sigma_m or 0.0) ** 2
    noise_inv = np.asarray(np.linalg.inv(noise), dtype=np.float64)
    hit_fraction = hits.astype(np.float64) @ w
    info = np.zeros(len(points))
    gain = np.zeros(len(points))
    for c in range(len(points)):
        if hit_fraction[c] < config.min_hit_fraction:
            continue
        wc = np.where(hits[c], w, 0.0)
        wc = wc / wc.sum()
        y = outcomes[c] - wc @ outcomes[c]
        spread = (y * wc[:, None]).T @ y
        sign, logdet = np.linalg.slogdet(np.eye(7) + noise_inv @ spread)
        info[c] = 0.5 * logdet * hit_fraction[c] if sign > 0 else 0.0
        if objective == "pose":
            gain[c] = hit_fraction[c] * _pose_variance_reduction(poses, wc, y, spread, noise, config.lever_m)
    contacts_past = past_contacts_ee or []
    pushes = np.zeros((0, 3)) if past_pushes_ee is None else np.asarray(past_pushes_ee, dtype=np.float64)
    look = 0 < config.lookahead_at == len(contacts_past) == len(pushes)
    if look:
        on_surface, _ = past_lines(tool, mean, contacts_past)
        curve = explaining_curve(
            tool,
            mean,
            on_surface,
            pushes,
            np.sqrt(3.0) * np.asarray(config.design_prior_std),  # the prior box's half-widths
            config.lookahead_grid,
            config.lookahead_cone,
            config.lookahead_points,
        )
        curve_outcomes, curve_hits = predicted_outcomes(tool, curve, points, approaches, config)
        gain = ambiguity(curve_outcomes[..., 6], curve_hits, curve, float(np.sqrt(noise[6, 6])), config.lever_m)
    elif objective == "design":
        # at the mean, or the expectation over the highest-weighted particles (their weights renormalised)
        at = np.argsort(-w, kind="stable")[: config.design_particles]
        at_poses = poses[at] if config.design_particles else mean[None]
        at_w = w[at] / w[at].sum() if config.design_particles else np.ones(1)
        if config.design_laplace > 0 and past_contacts_ee:  # the linearised posterior's spread, not the filter's
            at_poses = laplace_points(tool, mean, past_contacts_ee, noise_inv, config)
            at_w = np.full(len(at_poses), 1.0 / len(at_poses))
        past = [past_lines(tool, pose, past_contacts_ee or []) for pose in at_poses]
        later = max(0, config.design_horizon - len(contacts_past) - 1)  # pokes still to come within the horizon
        gain = np.where(hit_fraction >= config.min_hit_fraction, 1.0, 0.0) * (
            at_w @ design_gain(tool, at_poses, (points, approaches), past, noise_inv, config, later)
        )
    score = info if objective == "information" and not look else gain
    if config.novelty_bin > 0 and past_pushes_ee is not None and len(past_pushes_ee) >= config.novelty_after:
        similar = push_similarity(points, approaches, past_pushes_ee, past_contacts_ee, config)
        bins = np.round(similar / config.novelty_bin)
        unproposed = hit_fraction < config.min_hit_fraction
        order = np.lexsort((-score, bins, unproposed))  # the most novel bin first, the best score first within it
    else:
        order = np.argsort(-score, kind="stable")
    stop, reason = stop_rule(np.sqrt(np.diag(pose_cov)), info, config)
    return Ranking(points[order], approaches[order], info[order], hit_fraction[order], stop, reason, score[order])


def _pose_variance_reduction(poses: Array, w: Array, y: Array, spread: Array, noise: Array, lever_m: float) -> float:
    """Linear-Gaussian expected reduction of tr(S Sigma_pose S) with S = diag(1, 1, lever), m^2.

    What the poke tells of the tool pose in displacement units, from the particles' joint spread of pose and
    predicted (centred) outcome ``y``: a rotation counts as the displacement it makes ``lever`` from the grasp.
    """
    mean = w @ poses
    dp = poses - mean
    dp[:, 2] = np.arctan2(np.sin(dp[:, 2]), np.cos(dp[:, 2]))
    dp[:, 2] *= lever_m
    cross_cov = (dp * w[:, None]).T @ y  # (3, 7)
    return float(np.trace(cross_cov @ np.linalg.solve(spread + noise, cross_cov.T)))
