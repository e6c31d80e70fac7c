"""What one MultiSCOPE update returns: per-object estimates (``ObjectEstimate``) and the update's record."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ContactEstimate:
    """CLPs of one object for the best pair: EE-frame points (n, 3) m, forces (n, 3) N, weights (n,)."""

    points_ee: Array
    forces_ee: Array
    weights: Array


@dataclass(frozen=True)
class ObjectEstimate:
    """Weighted OPPs (n, 3) ``(x, z, theta)`` of one object, their point estimate (3,) and covariance (3, 3)."""

    poses: Array
    weights: Array
    mean: Array
    covariance: Array
    contacts: ContactEstimate


@dataclass(frozen=True)
class ActionResult:
    """Output of one MultiSCOPE update: per-object estimates, per-pair loss terms of the final selection."""

    action_index: int
    stamp_ns: int
    tool: ObjectEstimate
    probe: ObjectEstimate
    pair_losses: dict[str, Array]
    memory_dropped: bool
    duration_s: float
    # diversity of the selection per SCOPE step: "ess" (n_scope_steps,) the effective sample size 1 / sum w^2 of the
    # selected pairs' weights, "parents" (n_scope_steps - 1,) the distinct pairs the resampling kept
    selection: dict[str, Array] = field(default_factory=dict)
    # the polish of the point estimate (``refine.py``): "cost_start", "cost", "evaluations", "seconds", "applied"
    # (1.0 when the means are the polished pair), "retried" (1.0: wider starts were tried), "pokes" (the pokes it
    # fitted), "wrench_offset_rel" (the relative wrench offset its line tolerance allowed), "noise_cost" (the part of
    # "cost" that offset is expected to leave at the truth; 0 without one); empty when it did not run
    refinement: dict[str, float] = field(default_factory=dict)
    # the competing answers (``refine.answer_starts``): pose pairs (M, 6: tool x, z, theta, probe x, z, theta) that
    # explain the pokes (the polish's cost per poke at most its retry bound), the reported estimate first, and their
    # costs (M,); empty where not searched (the default)
    answers: Array = field(default_factory=lambda: np.zeros((0, 6)))
    answer_costs: Array = field(default_factory=lambda: np.zeros(0))
