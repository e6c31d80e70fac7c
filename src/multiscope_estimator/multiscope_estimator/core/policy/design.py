"""Sequential Bayesian design of the next poke (``PolicyConfig.objective = "design"``, the default).

The particles' spread after a few pokes is far narrower than the error (the filter's particle set ends 0.6-0.8 mm
wide with errors 4-10 times that), so a score read from it stops seeing what is still unknown. The design does not
read the spread: it is sequential optimal design on the linearised outcome model (``outcomes``). The Fisher
information of the prior box plus that of every earlier poke (its line rebuilt from the estimated contact,
``past_lines``) is what is known (``known_information``); a candidate scores the gain its own Fisher information
would bring (D-optimal: in log det of the information; A-optimal: in the lever-weighted pose variance), so the
next poke goes where the earlier ones saw least (``design_gain``). ``policy.rank`` takes the expectation of the
gain over the particles (each linearised at its own pose, a line that misses it gaining nothing there: Bayesian
design), not its value at the mean, which after 0-1 pokes lies 1-3 cm from most particles; one linearised poke
tells far more than the prior box, so the A-optimal gain of nearly every first poke is the whole prior variance,
where the D-optimal one still ranks.

Written by hand: a central-difference Jacobian of the traced outcomes and one log-determinant per candidate and
pose; no experimental-design library works on a sphere-traced outcome model.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.outcomes import predicted_outcomes

Array = NDArray[np.float64]


def contact_centres(contacts_ee: list[tuple[Array, Array]]) -> Array:
    """Each earlier poke's weighted mean estimated contact (P, 3; EE frame) from its points (n, 3) and weights (n,)."""
    return np.stack([np.asarray(w, dtype=np.float64) @ np.asarray(p) / np.sum(w) for p, w in contacts_ee])


def past_lines(tool: ObjectModel, mean_pose: Array, contacts_ee: list[tuple[Array, Array]]) -> tuple[Array, Array]:
    """The lines of earlier pokes (points, inward approaches; EE frame) at the mean pose, from their contact estimates.

    ``contacts_ee``: per earlier poke the tool's estimated contact points (n, 3, EE frame) and weights (n,). The
    weighted mean contact is moved onto the tool's surface at ``mean_pose`` (one step along the SDF gradient) and
    the poke taken as pushing along the inward normal there, as a candidate line is built.
    """
    if not contacts_ee:
        return np.zeros((0, 3)), np.zeros((0, 3))
    m = se2_to_matrix(mean_pose)
    rot, t = m[:3, :3], m[:3, 3]
    obj = (contact_centres(contacts_ee) - t) @ rot  # x_obj = R^T (x_ee - t)
    outward = tool.sdf.gradient(obj)
    on_surface = obj - tool.sdf(obj)[:, None] * outward
    inward = -tool.sdf.gradient(on_surface)
    return on_surface @ rot.T + t, inward @ rot.T


def _perturbed(poses: Array, config: PolicyConfig) -> Array:
    """Each pose (M, 3) stepped by +-``design_step`` in x, z and theta: (6M, 3), +step and -step of each in turn."""
    steps = np.asarray(config.design_step, dtype=np.float64)
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    perturbed = np.repeat(poses, 6, axis=0)
    perturbed[0::2] += np.tile(np.diag(steps), (len(poses), 1))
    perturbed[1::2] -= np.tile(np.diag(steps), (len(poses), 1))
    return perturbed


def _fisher(outcomes: Array, hits: Array, noise_inv: Array, config: PolicyConfig) -> Array:
    """Linearised information J^T R^-1 J (L, 3, 3) of L lines from their outcomes at one pose's perturbations.

    ``outcomes`` (L, 6, 7) and ``hits`` (L, 6) as ``predicted_outcomes`` gives them at ``_perturbed`` of one pose;
    J (7 x 3; 1 x 3, the depth's row, with ``design_outcome = "depth"``) by central differences, R the matching
    block of the noise (block-diagonal: wrench, depth); a line that misses or slides at any perturbation gives none.
    """
    steps = np.asarray(config.design_step, dtype=np.float64)
    used = slice(6, 7) if config.design_outcome == "depth" else slice(0, 7)  # the outcome's measured components
    jac = (outcomes[:, 0::2, used] - outcomes[:, 1::2, used]).transpose(0, 2, 1) / (2 * steps)  # (L, 7 or 1, 3)
    ok = np.asarray(hits.all(axis=1), dtype=bool)
    r_inv = noise_inv[used, used]
    return np.asarray(np.einsum("kai,ab,kbj->kij", jac, r_inv, jac) * ok[:, None, None], dtype=np.float64)


def known_information(
    tool: ObjectModel, pose: Array, past: tuple[Array, Array], noise_inv: Array, config: PolicyConfig
) -> Array:
    """What is known of the tool pose at ``pose`` (3,): Lambda = Lambda_0 + sum_past J^T R^-1 J (3, 3).

    Lambda_0 is the prior box's (``design_prior_std``); ``past`` the earlier pokes' lines rebuilt at ``pose``
    (``past_lines``), each adding its linearised information (``_fisher``).
    """
    known = np.diag(1.0 / np.square(config.design_prior_std))
    if len(past[0]):
        outcomes, hits = predicted_outcomes(tool, _perturbed(pose, config), past[0], past[1], config)
        known = known + _fisher(outcomes, hits, noise_inv, config).sum(0)
    return np.asarray(known, dtype=np.float64)


def laplace_points(
    tool: ObjectModel,
    mean: Array,
    past_contacts_ee: list[tuple[Array, Array]],
    noise_inv: Array,
    config: PolicyConfig,
) -> Array:
    """The poses the design averages over with ``design_laplace`` = k > 0: (7, 3), the mean and mean +- k sigma_i v_i.

    sigma_i^2, v_i: the eigenvalues and eigenvectors of Lambda^-1 at ``mean`` (``known_information``, the earlier
    pokes' lines rebuilt there): the linearised posterior of the prior box and the earlier pokes, whose long axes
    are what the pokes have not yet seen. Its spread is what is still unknown; the filter's particles end far
    narrower than the error (0.6-0.8 mm wide at errors 4-10 times that) and so do not show it.
    """
    lam = known_information(tool, mean, past_lines(tool, mean, past_contacts_ee), noise_inv, config)
    var, vec = np.linalg.eigh(np.linalg.inv(lam))
    offsets = config.design_laplace * (vec * np.sqrt(np.maximum(var, 0.0))).T  # row i: k sigma_i v_i
    mean = np.asarray(mean, dtype=np.float64)
    return np.asarray(np.vstack([mean, mean + offsets, mean - offsets]), dtype=np.float64)


def followed_logdet(known: Array, added: Array, later: int, followers: int) -> Array:
    """Per candidate (K,) log det of ``known`` (3, 3) plus its ``added`` (K, 3, 3) and the best ``later`` followers'.

    The followers are ``later`` distinct candidates other than itself among the ``followers`` of highest own log
    det: the most the candidate's poke and that many later ones can know together (a non-myopic D-optimal design).
    ``later`` 0, or fewer followers than that: the candidate's own. Exhaustive over the followers' combinations
    (``followers`` choose ``later``, a few dozen), since the best companions of one poke are not the best ones alone
    (the greedy choice's shortfall).
    """
    own = np.asarray(np.linalg.slogdet(known[None] + added)[1], dtype=np.float64)
    if later == 0 or followers < later:
        return own
    best = np.argsort(-own, kind="stable")[:followers]
    combos = np.array(list(itertools.combinations(best, later)), dtype=np.intp)
    companions = added[combos].sum(axis=1)  # (C, 3, 3)
    logdet = np.linalg.slogdet(known[None, None] + added[:, None] + companions[None])[1]  # (K, C)
    repeats = (combos[None, :, :] == np.arange(len(added))[:, None, None]).any(axis=2)  # a follower is the candidate
    return np.asarray(np.where(repeats, -np.inf, logdet).max(axis=1), dtype=np.float64)


def design_gain(
    tool: ObjectModel,
    poses: Array,
    lines: tuple[Array, Array],
    past: list[tuple[Array, Array]],
    noise_inv: Array,
    config: PolicyConfig,
    later: int = 0,
) -> Array:
    """Sequential design (``objective = "design"``): each candidate's gain at each of ``poses``, (M, K).

    At each of ``poses`` (M, 3), with ``past[m]`` the earlier pokes' lines rebuilt at pose m, Lambda is what is
    known (``known_information``) and a candidate adds its own J^T R^-1 J (``_fisher``); the gain is the rise in
    log det Lambda (``design_criterion = "d"``) or the fall in tr(S Lambda^-1 S), S = diag(1, 1, lever) (``"a"``).
    ``later`` > 0 (``"d"`` only; ``PolicyConfig.design_horizon``): the rise with the best ``later`` further pokes
    among the ``design_followers`` candidates of highest own gain at that pose (``followed_logdet``).
    """
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    m, k = len(poses), len(lines[0])
    outcomes, hits = predicted_outcomes(tool, _perturbed(poses, config), lines[0], lines[1], config)  # (K, 6M, 7)
    s = np.diag([1.0, 1.0, config.lever_m])
    gain = np.zeros((m, k))
    for i in range(m):
        cols = slice(6 * i, 6 * i + 6)
        known = known_information(tool, poses[i], past[i], noise_inv, config)
        added = _fisher(outcomes[:, cols], hits[:, cols], noise_inv, config)
        if config.design_criterion == "d":  # log det of the information (S would only add a constant)
            gain[i] = followed_logdet(known, added, later, config.design_followers) - np.linalg.slogdet(known)[1]
            continue
        before = np.trace(s @ np.linalg.inv(known) @ s)
        after = np.trace(s @ np.linalg.inv(known[None] + added) @ s, axis1=1, axis2=2)
        gain[i] = before - after
    return gain
