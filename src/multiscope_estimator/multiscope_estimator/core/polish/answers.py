"""Competing answers: the pose pairs a set of pokes cannot yet rule out (a diagnosis, not an estimate).

Why it exists: with a frictional point contact each poke tells the tool's pose one equation, that its surface passes
through the contact point (the wrench fixes the line of action, the probe's pose where along it; the friction cone
leaves the normal free within about 27 deg). The probe's tip is pinned by two pokes, so after three pokes the tool's
three unknowns meet exactly three equations, and other poses than the truth may explain every poke. On tuning sim
seeds 1000-1009 (wrench, random truth, the active policy, 32 starts; ``diagnose competing_answers`` at 608e418,
benchmarks/results/competing_answers.jsonl) every run searched after 3 pokes had such an answer (9 of 9, the
farthest a median 7.3 mm from the estimate), 3 of 10 after 4 pokes and 2 of 10 after 5.

Found by polishing pairs drawn from both priors on the same contact model as the estimate
(``refine.explaining_pairs``); each basin a start falls into is one answer.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.grasp import GripperModel, pair_within
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import wrap_angle
from multiscope_estimator.core.polish.config import RefineConfig
from multiscope_estimator.core.polish.problem import PokeData
from multiscope_estimator.core.polish.refine import explaining_pairs

Array = NDArray[np.float64]


def competing_answers(
    models: tuple[ObjectModel, ObjectModel],
    pokes: Sequence[PokeData],
    estimate: Array,
    estimate_cost: float,
    starts: Array,
    config: RefineConfig,
    gripper: GripperModel,
) -> tuple[Array, Array]:
    """The estimate (6,) first, then the distinct pairs polished from ``starts`` (n, 6) that explain ``pokes``.

    Kept: a cost per poke at most ``config.retry_cost_per_poke`` (the polish's own bound for "explained"), a valid
    grasp of both objects within ``sigma_gap_m`` (as the estimator accepts its polished pair), and a tool pose
    outside the ``answer_merge`` cell (m, rad) of every answer kept before it (lowest cost first). Returns the
    answers (M, 6) and their costs (M,).
    """
    pairs, costs = explaining_pairs(*models, pokes, estimate, starts, config, gripper)
    bound = config.retry_cost_per_poke * len(pokes)
    kept, kept_costs = [np.asarray(estimate, dtype=np.float64)], [float(estimate_cost)]
    for i in np.argsort(costs, kind="stable"):
        if costs[i] > bound:
            break
        if not pair_within(models, pairs[i], gripper, config.sigma_gap_m):
            continue
        if not any(
            abs(float(wrap_angle(pairs[i, 2] - k[2]))) < config.answer_merge[1]
            and float(np.hypot(*(pairs[i, :2] - k[:2]))) < config.answer_merge[0]
            for k in kept
        ):
            kept.append(pairs[i])
            kept_costs.append(float(costs[i]))
    return np.asarray(kept, dtype=np.float64), np.asarray(kept_costs, dtype=np.float64)
