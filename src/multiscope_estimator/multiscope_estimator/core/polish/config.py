"""The polish's settings (``RefineConfig``, SI units): the contact model's tolerances, the prior term, the searches.

Read by the residual model (``problem``) and the polish (``refine``). How each tuned default was chosen (sim
seeds >= 1000 only, never the benchmark's): ``docs/TUNING.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RefineConfig:
    """Settings of the polish; ``enabled`` False leaves the filter's estimate as it is.

    How each default marked (tuned) was chosen (the rule, the seeds, the runs, the decision): ``docs/TUNING.md``,
    under ``RefineConfig.<name>``.

    Attributes:
        enabled: polish the estimate after every update (tuned).
        sigma_gap_m: tolerance of the gap and the contact candidate's SDF, m (about the SDF grid's accuracy).
        sigma_line_m: tolerance of a contact's distance to a measured line of action, m.
        sigma_line_rel: the contact wrench's relative error (share of |F| and |T|; 0: none), added to ``sigma_line_m``
            in quadrature per candidate point (``line_sigma``) (tuned).
        estimate_line_rel: read the line tolerance's relative offset off the pokes themselves
            (``sensor.relative_offset``), at least ``sigma_line_rel`` (tuned).
        mu / sigma_friction: friction coefficient of the cone, and the tolerance of a violation (share of |f|).
        prior_sigma_tool / prior_sigma_probe: the prior term's tolerances (x m, z m, theta rad) per object.
        sigma_grasp_m: tolerance of a grasp-validity violation, m (a gripper point off the material, or a palm point
            inside the object) (tuned).
        contact_radius_m: probe samples within this of the closest one (at a pass's start) are the candidates.
        sample_cell_m: the probe's surface samples thinned to one per cube of this edge for the polish, m (0: all, about
            350 per poke) (tuned).
        start_best_pair: start from the filter's best pair as well as from its weighted mean (tuned).
        passes: least-squares runs per start, each re-selecting the candidate samples at its start.
        max_evaluations: residual evaluations per pass (the Jacobian is by finite differences).
        tolerance: ``least_squares``' ftol, xtol and gtol (tuned).
        max_pokes: the most recent pokes used (bounded cost per update).
        min_pokes: pokes needed before the polish runs (one poke leaves most of the pair free).
        retry_cost_per_poke / retry_starts / retry_half_width_tool: where the polished cost exceeds
            ``retry_cost_per_poke`` per poke, ``retry_starts`` more tool starts (0: none) within the half-widths (m, m,
            rad) of the filter's estimate (tuned).
        retry_screen_evaluations / retry_keep: each wider start gets a short pass of this many evaluations (0: none) and
            the ``retry_keep`` lowest-cost ones are polished in full (tuned).
        global_starts: where the cost still exceeds the bound, this many tool starts (0: none) from the tool's whole
            prior, screened and polished like the wider ones (tuned).
        global_pair_starts: where it still does, this many pairs (0: none) from both objects' priors, polished with the
            prior term ``LOOSE_PRIOR`` times looser, kept at a lower cost (tuned).
        contact_starts / contact_cost_per_poke: where the polished cost exceeds ``contact_cost_per_poke`` per poke, up
            to this many start pairs (0: none) built from the pokes (``starts.ContactStarts``), polished before any
            wider start (tuned).
        contact_loose: polish each of those starts first with the prior term ``LOOSE_PRIOR`` times looser about itself
            (tuned).
        contact_loose_passes: the passes of that loose polish (``passes`` is the full polish's about the result).
        contact_screen_evaluations: the evaluations of the short pass that screens those starts (0:
            ``retry_screen_evaluations``) (tuned).
        contact_keep: > 0: polish in full only this many of those starts, the lowest after the short pass; 0: all
            (tuned).
        noise_allowance: raise the wider searches' bound by the cost the pokes' wrench offset is expected to leave at
            the truth (``PolishProblem.noise_cost``) (tuned).
        accept_cost_per_poke: the polished pair replaces the filter's estimate only at a cost per poke up to this
            (tuned).
        answer_starts / answer_keep / answer_min_pokes / answer_max_pokes / answer_merge: the competing answers
            (``ActionResult.answers``; 0 starts: off): after an update with min..max pokes, this many prior pairs
            polished, those explaining the pokes kept one per (m, rad) cell; ``answer_keep`` > 0: only that many in full
            (tuned).
        inject: the polished pair also replaces the filter's lowest-weight particle pair (else it is reported only)
            (tuned).

    """

    enabled: bool = True
    sigma_gap_m: float = 1e-3
    sigma_line_m: float = 1e-3
    sigma_line_rel: float = 0.0
    estimate_line_rel: bool = True
    mu: float = 0.5
    sigma_friction: float = 0.1
    prior_sigma_tool: tuple[float, float, float] = (1e-2, 1e-2, 0.17)
    prior_sigma_probe: tuple[float, float, float] = (2e-3, 2e-3, 0.035)
    sigma_grasp_m: float = 1e-4
    contact_radius_m: float = 4e-3
    sample_cell_m: float = 0.0
    passes: int = 2
    max_evaluations: int = 60
    tolerance: float = 1e-4
    max_pokes: int = 8
    min_pokes: int = 2
    retry_cost_per_poke: float = 0.6
    retry_starts: int = 8
    retry_half_width_tool: tuple[float, float, float] = (6e-3, 6e-3, 0.1)
    retry_screen_evaluations: int = 8
    retry_keep: int = 3
    global_starts: int = 8
    global_pair_starts: int = 32
    contact_starts: int = 3
    contact_cost_per_poke: float = 0.0
    contact_loose: bool = True
    contact_loose_passes: int = 1
    contact_screen_evaluations: int = 4
    contact_keep: int = 1
    noise_allowance: bool = True
    accept_cost_per_poke: float = 5.0
    inject: bool = False
    start_best_pair: bool = False
    answer_starts: int = 0
    answer_keep: int = 0
    answer_min_pokes: int = 2
    answer_max_pokes: int = 2
    answer_merge: tuple[float, float] = (2e-3, float(np.deg2rad(2.0)))

    def __post_init__(self) -> None:
        sigmas = (self.sigma_gap_m, self.sigma_line_m, self.sigma_friction, self.sigma_grasp_m, *self.prior_sigma_tool)
        if min(*sigmas, *self.prior_sigma_probe, self.contact_radius_m, self.tolerance) <= 0 or self.mu < 0:
            raise ValueError("refine tolerances, the contact radius and tolerance must be > 0, mu >= 0")
        if self.sigma_line_rel < 0 or self.sample_cell_m < 0:
            raise ValueError("refine sigma_line_rel and sample_cell_m must be >= 0")
        if min(self.passes, self.max_evaluations, self.max_pokes, self.min_pokes, self.contact_loose_passes) < 1:
            raise ValueError("refine passes, evaluations and poke counts must be >= 1")
        counts = (
            self.retry_starts,
            self.retry_screen_evaluations,
            self.global_starts,
            self.global_pair_starts,
            self.contact_starts,
            self.contact_keep,
            self.contact_screen_evaluations,
        )
        if min(counts) < 0 or self.retry_keep < 1:
            raise ValueError("refine retry, screen and global start counts must be >= 0, retry_keep >= 1")
        if self.accept_cost_per_poke <= 0 or self.contact_cost_per_poke < 0:
            raise ValueError("refine accept_cost_per_poke must be > 0, contact_cost_per_poke >= 0")
        if (
            min(self.answer_starts, self.answer_keep) < 0
            or not 1 <= self.answer_min_pokes <= self.answer_max_pokes
            or min(self.answer_merge) <= 0
        ):
            raise ValueError(
                "refine answer_starts, answer_keep >= 0, 1 <= answer_min_pokes <= answer_max_pokes, answer_merge > 0"
            )
