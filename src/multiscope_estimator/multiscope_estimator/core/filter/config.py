"""Frozen, validated configuration of the MultiSCOPE filter, with documented defaults."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from multiscope_estimator.core.filter.cpf import CpfConfig
from multiscope_estimator.core.filter.segmentation import SegmentationConfig
from multiscope_estimator.core.geometry.grasp import GripperModel, PriorRange
from multiscope_estimator.core.polish.config import RefineConfig


@dataclass(frozen=True)
class LossWeights:
    """Weights eta of the pair score (Eqs. 6-7) and switches for the loss ablation.

    Units: ``eta_c`` and ``eta_m`` per metre, ``eta_f`` and ``eta_gamma`` per N (wrench norms mix N and N m),
    ``eta_p`` per penetrating point. The defaults are the SCOPE reference's scale (contact scaler 20 on distances
    in metres, alignment 1, penetration 0.005; ``shared/SCOPE_REFERENCE.md``). The earlier 2000 per metre read the
    reference's 20 as per centimetre: 100x, so 1 mm of L_C cost a factor e^-1 and the selection collapsed; on tuning
    seeds (1000-1005, ``multiscope diagnose tune``, ``benchmarks/results/tuning.jsonl``) the reference scale took the
    random-truth tool error from 1.22 to 1.04 cm (mean over the four tools) and |rotation| from 11.8 to 9.2 deg.
    """

    eta_p: float = 0.005
    eta_c: float = 20.0
    eta_f: float = 1.0
    eta_gamma: float = 2.0
    eta_m: float = 20.0
    use_p: bool = True
    use_c: bool = True
    use_f: bool = True
    use_gamma: bool = True
    use_m: bool = True

    def __post_init__(self) -> None:
        if min(self.eta_p, self.eta_c, self.eta_f, self.eta_gamma, self.eta_m) < 0:
            raise ValueError("loss weights must be non-negative")


@dataclass(frozen=True)
class MultiScopeConfig:
    """Every setting of the filter. Particle counts are at least the SCOPE reference's (10 OPPs, 20 CLPs, 8 edges).

    Attributes:
        n_opp: object pose particles per object (and selected pairs per step).
        n_scope_steps: SCOPE steps per action (N_os).
        cpf_steps_first: CPF steps at the first SCOPE step of an action (fresh CLPs).
        cpf_steps: CPF steps at later SCOPE steps (CLPs warm-started from the parent OPP).
        n_clp_min: fewest CLPs per OPP; segmentation may give more (one per face and ``n_per_face``).
        n_per_face: CLPs seeded on every segmented face (N_face).
        clp_init: ``"faces"`` (tool segmentation) or ``"random"`` (uniform over the surface, the paper's baseline).
        noise_trans / noise_rot: half-width of the uniform OPP noise at step 0, m and rad.
        noise_decay / noise_min_scale: noise scale ``max(min_scale, decay**step)``.
        dropout_noise_scale: noise factor for the rest of an action after memory dropout.
        delta_c: memory dropout ratio Delta_C.
        score_temperature: pair weights are ``exp(-0.5 (S - S_min) / temperature)``.
        pen_depth_tolerance / pen_threshold: L_P depth tolerance (m) and epsilon_pp (points).
        n_probe_points: probe surface points used for L_P.
        wrench_sigma_floor: (sigma_F N, sigma_T N m) added in quadrature to the measured Sigma_m.
        max_noise_tries: capped re-draws of a perturbed OPP that is not a valid grasp.
        memory_summed: L_M sums every kept action's contact cloud (Eq. 8) instead of averaging them.
        wrench_loss_mahalanobis: epsilon_Gamma in units of the measured noise (Sigma_m) instead of N and N m mixed.
        past_pokes: the memory term re-scores every kept earlier poke instead of L_M's contact clouds: per pair and
            past poke, eta_C |rbar_t - rbar_p| + eta_F |fbar_t + fbar_p| + eta_Gamma (eps_t + eps_p) from one CPF
            measurement of CLPs that follow their OPP (``losses.mean_contact_consistency``). L_M remembers where the
            contacts were *believed* to be under the pose estimate of their time, so it holds on to that estimate's
            error; the earlier pokes' own data do not (tuning seeds 1000-1005, wrench: the truth scored better than
            the final estimate on the summed S_C of all pokes in 6 of 6 runs, on L_C alone in 6 of 6).
        past_pokes_max: the most recent earlier pokes that ``past_pokes`` re-scores (older ones drop out).
        past_cpf_steps: CPF steps per SCOPE step at each re-scored earlier poke; 1 only re-weights the CLPs
            carried from that poke's own action, more also resamples and moves them, so an earlier contact can slide
            over the surface as the OPP moves away from the pose it was found under.
        search_fraction: the share of the resampled OPPs whose perturbation is ``search_scale`` times the
            step's (every k-th row, k = round(1 / fraction)); the rest as before. The selection keeps the previous
            step's pairs in competition, so a wide move survives only where it scores better.
        search_scale: the wide perturbation's factor on the step's half-widths.
        max_pairs_per_opp: a cap on how many of a step's selected pairs may share one tool OPP or one probe OPP
            (0: none, plain truncation to the n best). Uncapped, the n best of the n x n cross pairs often hold only
            3-12 distinct tool poses (the best tool OPP with many probe partners), so the next step's OPPs descend
            from a few parents whatever the pair weights' ESS says.
        keep_previous: each SCOPE step selects among its new pairs and the previous step's selected pairs, which
            keep the scores they were measured with (off: among the new pairs only, as the SCOPE reference). The
            CPF measurement is random, so a kept pair's score is the best of its draws: in the late steps of an
            action 85-100 % of the selected pairs are kept ones (synthetic wrench pokes), and the search stalls.
        init_oversample: the first poke's first SCOPE step draws this many times ``n_opp`` OPPs per object from the
            prior and keeps the ``n_opp`` best of their cross pairs (1: the paper's n_opp); the n_opp particles
            cover a +-3 cm, +-45 deg prior about 2 cm and 30 deg apart, coarser than the basin the noise explores.
        confine_to_prior: a perturbed OPP outside its object's prior box is re-drawn like an invalid grasp (the
            prior is uniform over the box, so the posterior has no mass outside it); off, OPPs may walk out of it.

    """

    # tuning seeds 1000-1005: 10 -> 20 -> 30 OPPs, 1.04 -> 1.00 -> 0.69 cm (pruned selection). 40 OPPs with 20
    # SCOPE steps (about the same cost per update) adopted against 30 with 30 (10 sets x 2 seeds on sim seeds
    # 1000-1009 at 62bdbff and 1010-1019 at 8ed4a2e, against pairs_per_opp_2 at 92d85c6 / 499efee, the same code;
    # tuning.jsonl): wrench tool cm 0.36 / 0.35 -> 0.29 / 0.35 (medians 0.27 / 0.27 -> 0.26 / 0.21), task success
    # 15 / 14 -> 16 / 16 of 20; converged trials of the four tools 29 -> 36 of 160; the four tools' mean 0.50 ->
    # 0.48 cm (median 0.26 -> 0.25), hex key 0.56 / 0.17 -> 0.46 / 0.18, pawl 0.31 / 0.68 -> 0.54 / 0.68, gear
    # 0.78 / 0.77 -> 0.50 / 0.82; the probe worse, 0.32 -> 0.35 cm (mean of the eight). 20 steps with 30 OPPs was
    # worse on three tools (0.46 / 0.48 / 0.31 / 0.92 cm, block 1000-1009)
    n_opp: int = 40
    n_scope_steps: int = 20
    cpf_steps_first: int = 30
    # 8 tried (10 sets x 2 seeds, sim seeds 1000-1009, tuning.jsonl at 721b3d9-dirty, that commit plus the candidate):
    # search failures fell on every tool (wrench 14 -> 9 of 20, gear 15 -> 11) but became ambiguities, and the tool
    # error rose (0.38 / 0.19 / 0.29 / 0.68 -> 0.42 / 0.23 / 0.33 / 0.82 cm) at 1.3x the CPF cost: not adopted
    cpf_steps: int = 5
    n_clp_min: int = 20
    n_per_face: int = 1
    clp_init: str = "faces"
    noise_trans: float = 2.5e-3
    noise_rot: float = float(np.deg2rad(2.5))
    noise_decay: float = 0.93
    # tuning (10 sets x 2 seeds, sim seeds 1000-1009, with past_pokes): a floor of 0.2 -> 0.5 took the four tools'
    # mean error from 0.56 to 0.48 cm and wrench task success from 10/20 to 13/20
    noise_min_scale: float = 0.5
    dropout_noise_scale: float = 2.0
    delta_c: float = 4.0
    score_temperature: float = 1.0
    pen_depth_tolerance: float = 5e-4
    pen_threshold: float = 0.0
    n_probe_points: int = 300
    wrench_sigma_floor: tuple[float, float] = (0.02, 0.002)
    max_noise_tries: int = 20
    memory_summed: bool = False
    wrench_loss_mahalanobis: bool = False
    # adopted at these defaults against the paper's L_M (tuning, as above): probe 0.43 -> 0.33 cm and tool
    # 0.54 -> 0.48 cm (means over the four tools), wrench task success 5/20 -> 13/20; the wrench's ambiguities
    # (the estimate scored as well as the truth) 18 -> 6 of 20, the rest search failures (the truth scores better)
    past_pokes: bool = True
    # re-scoring costs a CPF measurement per earlier poke and step, so only the most recent are kept; with all 23
    # earlier pokes of the 1 kHz load benchmark's run the latency reached 1.74-1.98 s (load.json at efca0b1).
    # Tuning (10 sets x 2 seeds, sim seeds 1000-1009, dee55cb; that run's record was lost before it was committed;
    # "default" re-run at 0870f87, in tuning.jsonl, gave the same table to the digit): the 2 most recent instead
    # of 4 took the tool error from 0.41 / 0.40 / 0.34 / 0.76 cm (wrench, hex key, pawl, gear; bbcaae8) to
    # 0.38 / 0.19 / 0.29 / 0.68 cm and the probe's on every tool too (likely: an older poke's term, one CPF step
    # per SCOPE step at a pose the filter has moved on from, adds more noise than information)
    past_pokes_max: int = 2
    # tried, not adopted (10 sets x 2 seeds, sim seeds 1000-1009, in tuning.jsonl as 2a2731a-dirty: the speed changes of
    # de754a1 plus this field): 2 steps took the tool error from 0.38 / 0.19 / 0.29 / 0.68 cm (wrench, hex key, pawl,
    # gear; "default" in the same run, equal to the 0870f87 run to the digit) to 0.39 / 0.14 / 0.25 / 0.71 cm and the
    # probe's from 0.35 / 0.19 / 0.24 / 0.39 to 0.29 / 0.26 / 0.36 / 0.40 cm: within noise, and the wrench's search
    # failures stayed (13 of 20 against 14)
    past_cpf_steps: int = 1
    # the particle set ends 0.6-0.8 mm wide with errors 4-10 times that, and most failures are search failures (the
    # truth scores better than the estimate): a share of wider moves keeps searching (0: off)
    search_fraction: float = 0.0
    search_scale: float = 4.0
    # adopted (tuning.jsonl): on sim seeds 1000-1009 x 2 (92d85c6) and 1010-1019 x 2 (499efee, "default" beside it),
    # tool cm mean (median) per block, wrench 0.38 (0.28) / 0.40 (0.24) -> 0.36 (0.27) / 0.35 (0.27), task success
    # 13/20 / 13/20 -> 15/20 / 14/20, probe 0.35 / 0.36 -> 0.28 / 0.25; gear 0.68 (0.47) / 1.09 (0.71) -> 0.78 (0.26)
    # / 0.77 (0.31); pawl 0.29 / 0.71 -> 0.31 / 0.68; hex key 0.19 / 0.15 -> 0.56 / 0.17 (one trial ~5 cm off in the
    # first block, median 0.17 -> 0.16). 4 (first block) was worse than 2 on the wrench and the pawl and in converged
    # trials (6 of 80 against 20), better in the mean on the hex key and the gear. Costs about 12 % more per update
    # (2.2x the pairs with exact losses)
    max_pairs_per_opp: int = 2
    # tried, not adopted (10 sets x 2 seeds, sim seeds 1000-1009, tuning.jsonl at 82df93f): the tool error went from
    # 0.38 / 0.19 / 0.29 / 0.68 cm (wrench, hex key, pawl, gear; "default" at 0870f87, the same code) to
    # 0.44 / 0.34 / 0.39 / 0.53 cm, the probe's from 0.35 / 0.19 / 0.24 / 0.39 to 0.40 / 0.26 / 0.34 / 0.33 cm
    confine_to_prior: bool = False
    # tried, not adopted (10 sets x 2 seeds, sim seeds 1000-1009, tuning.jsonl at 74fd77f): tool cm mean (median)
    # wrench, hex key, pawl, gear 0.36 (0.27) / 0.56 (0.16) / 0.31 (0.26) / 0.78 (0.26) at 1 (pairs_per_opp_2 at
    # 92d85c6, the same code), 0.39 (0.31) / 0.70 (0.11) / 0.75 (0.29) / 0.65 (0.21) at 4, 0.37 (0.35) / 0.36 (0.13) /
    # 0.55 (0.26) / 0.78 (0.45) at 8, wrench task success 15 -> 14 -> 13 of 20: the best pairs of one poke among more
    # draws are not nearer the truth (one poke leaves most of the pose pair free), and the first update costs more
    init_oversample: int = 1
    # off tried, not adopted (10 sets x 2 seeds, sim seeds 1000-1009, tuning.jsonl at 62bdbff): tool cm 0.36 / 0.56 /
    # 0.31 / 0.78 (wrench, hex key, pawl, gear; pairs_per_opp_2 at 92d85c6, the same code) -> 0.44 / 0.47 / 0.32 /
    # 0.76, wrench task success 15 -> 11 of 20, gear probe 0.29 -> 0.65 cm: the kept pairs hold more than they block
    keep_previous: bool = True
    cpf: CpfConfig = field(default_factory=lambda: CpfConfig(qp_scaler=4.0, step_decay=0.85))
    losses: LossWeights = field(default_factory=LossWeights)
    gripper: GripperModel = field(default_factory=GripperModel)
    prior_tool: PriorRange = field(default_factory=PriorRange)
    prior_probe: PriorRange = field(default_factory=lambda: PriorRange(half_x=0.01, half_z=0.01))
    segmentation_tool: SegmentationConfig = field(default_factory=SegmentationConfig)
    segmentation_probe: SegmentationConfig = field(default_factory=SegmentationConfig)
    refine: RefineConfig = field(default_factory=RefineConfig)

    def __post_init__(self) -> None:
        counts = (
            self.n_opp,
            self.n_scope_steps,
            self.cpf_steps_first,
            self.cpf_steps,
            self.n_clp_min,
            self.n_per_face,
            self.past_pokes_max,
            self.past_cpf_steps,
            self.init_oversample,
        )
        if min(counts) < 1:
            raise ValueError("particle and step counts must be >= 1")
        if self.clp_init not in ("faces", "random"):
            raise ValueError(f"clp_init must be 'faces' or 'random', not {self.clp_init!r}")
        if self.noise_trans < 0 or self.noise_rot < 0 or not 0 < self.noise_decay <= 1:
            raise ValueError("noise half-widths must be >= 0 and noise_decay in (0, 1]")
        if self.delta_c <= 0 or self.score_temperature <= 0 or self.max_noise_tries < 1:
            raise ValueError("delta_c and score_temperature must be > 0, max_noise_tries >= 1")
        if self.max_pairs_per_opp < 0:
            raise ValueError("max_pairs_per_opp must be >= 0 (0: no cap)")
        if not 0 <= self.search_fraction <= 1 or self.search_scale <= 0:
            raise ValueError("search_fraction must be in [0, 1] and search_scale > 0")
        if min(self.wrench_sigma_floor) <= 0 or self.n_probe_points < 1:
            raise ValueError("wrench_sigma_floor must be > 0 and n_probe_points >= 1")
