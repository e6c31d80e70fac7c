"""The next-poke policy's settings (``PolicyConfig``, SI units) and the wrench noise it assumes before any poke.

Read by the ranking (``ranking``), the outcome model (``outcomes``), the design (``design``) and the stopping
rule (``stopping``). How each tuned default was chosen (sim seeds >= 1000 only, never the benchmark's):
``docs/TUNING.md``; the runs are in ``benchmarks/results/policy_tuning.jsonl``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.policy.probe_touch import tilt_candidates

Array = NDArray[np.float64]

# the tool arm's Sigma_m before any poke has measured it, for ranking the first poke: a Franka's external-wrench
# estimate at rest (about 0.02 N and 0.005 N m standard deviation per axis)
PRIOR_WRENCH_COV: Array = np.diag([4e-4] * 3 + [2.5e-5] * 3)


@dataclass(frozen=True)
class PolicyConfig:
    """Candidate generation, tracing and scoring settings (SI units).

    How each default marked (tuned) was chosen (the rule, the seeds, the runs, the decision): ``docs/TUNING.md``,
    under ``PolicyConfig.<name>``.
    """

    n_candidates: int = 60
    standoff_m: float = 0.03  # the line starts this far before the believed surface
    min_z_m: float = 0.01  # clear of the gripper, as the simulator's planner (object frame z)
    max_normal_y: float = 0.3  # rims, not flat sides, as the simulator's planner
    force_n: float = 3.0
    depth_sigma_m: float = 0.002  # where along the line the probe stops: the probe's in-hand uncertainty, detection
    # the caller passes the probe tip's spread over the probe's particles (``tip_spread_m``) as the depth's noise
    # (at least ``depth_sigma_m``): the wrench says where the line of action is, the probe's pose where along it
    depth_from_probe: bool = False
    wrench_sigma_floor: tuple[float, float] = (0.01, 0.001)  # N, N m per axis, added to Sigma_m
    # candidates that miss the tool for more than this share of the particles are not proposed (tuned)
    min_hit_fraction: float = 0.3
    hit_tolerance_m: float = 2e-4
    min_incidence_cos: float = 0.7  # a contact more oblique than 45 deg is a slide along an edge, not a poke
    max_steps: int = 96
    # the ranking's objective: "design" (sequential design on the linearised outcome model), "pose" (the
    # particles' lever-weighted pose variance) or "information" (the whole outcome's) (tuned)
    objective: str = "design"
    # the first poke's objective (no earlier poke yet; "": ``objective``) (tuned)
    first_objective: str = ""
    # "design": the outcome's Jacobian by central differences of these steps (m, m, rad), and the prior box's
    # standard deviations (uniform 3 cm, 3 cm, 45 deg half-widths: MultiScopeConfig.prior_tool)
    design_step: tuple[float, float, float] = (5e-4, 5e-4, float(np.deg2rad(0.5)))
    design_prior_std: tuple[float, float, float] = (0.0173, 0.0173, 0.453)
    # "design": > 0 averages the gain over this many of the highest-weighted particles (the Bayesian
    # design); 0: at the mean (tuned)
    design_particles: int = 40
    # "design", once a poke exists: > 0 averages the gain over the Laplace points at +- this many standard
    # deviations instead of the particles; 0: the particles (tuned)
    design_laplace: float = 0.0
    # "design" with criterion "d": > 0 plans this many pokes in all, a candidate scored with the best later
    # pokes among the ``design_followers`` of highest own gain; 0: greedy (tuned)
    design_horizon: int = 0
    design_followers: int = 12
    # > 0: with exactly this many earlier pokes, score by the look-ahead over the poses they leave open
    # (``lookahead.py``; grid m, m, rad; cone rad; at most ``lookahead_points`` poses); 0: off (tuned)
    lookahead_at: int = 0
    lookahead_grid: tuple[float, float, float] = (0.002, 0.002, float(np.deg2rad(3.0)))
    lookahead_cone: float = float(np.deg2rad(35.0))
    lookahead_points: int = 60
    # "design": "d" (D-optimal: the gain in log det of the information) or "a" (A-optimal: the
    # lever-weighted pose variance's reduction) (tuned)
    design_criterion: str = "d"
    # "design": what a poke's outcome tells, "depth" (the stop depth along the line) or "wrench" (the
    # frictionless wrench and the depth) (tuned)
    design_outcome: str = "depth"
    lever_m: float = 0.1  # "pose": a rotation error counts as the displacement it causes this far from the grasp
    # > 0: candidates ordered first by novelty (the largest cosine with an earlier measured push, scaled by
    # ``novelty_line_m``) in bins of this width, by the score within a bin; 0: the score alone (tuned)
    novelty_bin: float = 0.5
    novelty_after: int = 2  # ... once at least this many earlier pokes were made (before: the score alone)
    # True: a push against an earlier one counts as alike (|cosine|: the same axis), so after pushes from both sides
    # along one axis the next goes across it; False: the cosine (the opposite direction is the most novel)
    novelty_axis: bool = False
    # > 0: an earlier push counts as alike only near its line, its cosine scaled by exp(-(d / this)^2), d
    # the distance from its line of action (m); 0: the direction alone (tuned)
    novelty_line_m: float = 0.01
    stop_information: float = 0.25  # nats: below it, another poke is not expected to help
    # ``settled``: stop once, after at least ``settle_pokes`` pokes (0: off), the polished estimate explains
    # every poke (``settle_cost_per_poke``) and moved less than ``settle_m`` / ``settle_rad`` (tuned)
    settle_pokes: int = 4
    settle_cost_per_poke: float = 0.6
    settle_m: float = 4e-3
    settle_rad: float = float(np.deg2rad(3.0))
    # which point of the probe's tip leads the next poke (``probe_touch.next_lead``): the first touch turned
    # by one of these (rad, about the probe EE's y); (): the tip's end (tuned)
    probe_tilts: tuple[float, ...] = tilt_candidates(float(np.deg2rad(30.0)))
    # True: the ranking reads the filter's particles moved rigidly onto the reported (polished) estimate
    # (``ranking_belief``); False: as the filter left them (tuned)
    at_estimate: bool = True
    stop_std_m: float = 0.001  # ... nor once the tool's x and z standard deviations are below this
    stop_std_rad: float = float(np.deg2rad(0.5))  # ... and its rotation's

    def __post_init__(self) -> None:
        if self.n_candidates < 1 or self.standoff_m <= 0 or self.force_n <= 0 or self.depth_sigma_m <= 0:
            raise ValueError("n_candidates >= 1, standoff_m, force_n and depth_sigma_m > 0 required")
        if self.objective not in ("information", "pose", "design") or self.lever_m <= 0:
            raise ValueError("objective is 'information', 'pose' or 'design', lever_m > 0")
        if self.first_objective not in ("", "information", "pose", "design"):
            raise ValueError("first_objective is '' (objective's), 'information', 'pose' or 'design'")
        if not 0 < self.min_hit_fraction <= 1 or self.max_steps < 1 or self.hit_tolerance_m <= 0:
            raise ValueError("min_hit_fraction in (0, 1], max_steps >= 1, hit_tolerance_m > 0 required")
        if self.settle_pokes < 0 or min(self.settle_cost_per_poke, self.settle_m, self.settle_rad) <= 0:
            raise ValueError("settle_pokes >= 0 (0: off) and positive settle_cost_per_poke, settle_m, settle_rad")
        if self.design_criterion not in ("a", "d"):
            raise ValueError("design_criterion is 'a' (A-optimal) or 'd' (D-optimal)")
        if self.design_outcome not in ("wrench", "depth"):
            raise ValueError("design_outcome is 'wrench' (the frictionless wrench and depth) or 'depth' (the depth)")
        if self.design_laplace < 0:
            raise ValueError("design_laplace >= 0 required (0: the particles)")
        if self.lookahead_at < 0 or self.lookahead_points < 2 or min(self.lookahead_grid) <= 0:
            raise ValueError("lookahead_at >= 0 (0: off), lookahead_points >= 2 and a positive lookahead_grid required")
        if self.design_horizon < 0 or self.design_followers < 1:
            raise ValueError("design_horizon >= 0 (0: greedy) and design_followers >= 1 required")
        if self.design_horizon > 0 and self.design_criterion != "d":
            raise ValueError("design_horizon > 0 plans log det gains: it needs design_criterion 'd'")
        if self.design_particles < 0:
            raise ValueError("design_particles >= 0 required (0: the design at the mean)")
        if any(abs(t) > np.deg2rad(60.0) for t in self.probe_tilts):
            raise ValueError("probe_tilts within +-60 deg of the probe's axis (the rounded tip, not its flank)")
        if self.novelty_line_m < 0:
            raise ValueError("novelty_line_m >= 0 required (0: the push's direction alone)")
        if not 0 <= self.novelty_bin <= 2 or self.novelty_after < 1:
            raise ValueError("novelty_bin in [0, 2] (a cosine bin width; 0: off) and novelty_after >= 1 required")
