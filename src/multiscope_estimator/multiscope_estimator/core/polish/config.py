"""The polish's settings (``RefineConfig``, SI units): the contact model's tolerances, the prior term, the searches.

Read by the residual model (``problem``) and the polish (``refine``). Each tuned default's comment says how it
was chosen and by which run (sim seeds >= 1000 only, never the benchmark's).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RefineConfig:
    """Settings of the polish; ``enabled`` False leaves the filter's estimate as it is.

    Attributes:
        enabled: polish the estimate after every update. Adopted on tuning seeds (sim seeds 1000-1009 x filter
            seeds 1000-1001, ``scripts/tune.py``, tuning.jsonl at 64b0473, "no_refine" the same code without it):
            tool cm wrench 0.29 -> 0.17, hex key 0.46 -> 0.35, pawl 0.54 -> 0.36, gear 0.50 -> 0.45 (medians 0.26 /
            0.14 / 0.18 / 0.14 -> 0.09 / 0.03 / 0.03 / 0.08); |rotation| deg
            2.23 -> 1.20, 8.44 -> 5.96, 7.76 -> 5.65, 7.13 -> 6.91; wrench task success 16 -> 19 of 20; converged
            trials 23 -> 40 of 80; probe cm 0.32 -> 0.27 (mean of the four tools).
        sigma_gap_m: tolerance of the gap and the contact candidate's SDF, m (about the SDF grid's accuracy).
        sigma_line_m: tolerance of a contact's distance to a measured line of action, m.
        sigma_line_rel: the contact wrench's relative error (share of |F| and of |T|; 0: none), added to
            ``sigma_line_m`` in quadrature per candidate point (``line_sigma``: sqrt(2) times it times the lever arm
            |T| / |F| and the point's distance from the EE together). The figures below were measured when only the
            lever arm counted (``sqrt(2) sigma_line_rel |T| / |F|``, before 1965cc3). Off: a candidate for the wrench
            noise of the paper's Sec. V-C (a per-poke offset of n % of |F| and |T|) under which the polish's cost at the
            truth is 9-27 per poke at 5 %. On the 5 % noise wrench trials of sim seeds 1000-1009 (truth at the centre,
            filter seed = sim seed): 0 (the default) tool 0.30 cm, task success 6 of 10; 0.03 the same; 0.05 (the
            noise's own level) 0.27 cm, 8 of 10. Not adopted: the estimator is not told the noise (the paper's Sigma_m
            comes from the static window), and at 0.05 a 10 cm lever arm loosens the line tolerance from 1 to 7 mm on
            noiseless pokes as well: on sim seeds 1010-1019 x filter seeds 1000-1001 without noise the wrench went 0.125
            -> 0.122 cm (20 of 20 either way), the pawl 0.12 -> 0.19 cm, |rotation| 2.0 -> 2.9 deg.
        estimate_line_rel: the line tolerance's relative offset is read off the pokes themselves
            (``line_offset_share``: ``sensor.relative_offset``, the two arms' world forces' imbalance and each
            wrench's pitch F . T beyond the sensor noise, pooled over the pokes used), at least ``sigma_line_rel``:
            the wrench error the estimator is not told. Noiseless pokes show none (0 on every poke of sim seeds
            1010-1019, wrench and pawl, random truth: the floor explains both), so the tolerance and the estimates
            stay as they were there. Adopted on 5 % noise, truth at the centre, sim seeds 1000-1009, filter seed =
            sim seed (per-trial records, ``/tmp`` scripts, not kept): it read 0.031-0.059 (the truth 0.05) and
            the polish, accepted in every trial now, gave the wrench 0.11 cm mean (median 0.03), task success 10
            of 10 (without: 0.30 cm, 6 of 10, the filter's mean reported in all ten) and the hex key 0.09 cm
            (without: 0.25 cm; better in 10 of 10); the probe 0.29 cm on the hex key (0.31 the filter's), worse
            on the wrench in 3 of the first 4. The noisy hex-key fixture (``tests/test_bags.py``) is the
            counter-example: it reads 0.05, and the polish ends 2.1 mm off (0.92 x its baseline) and the probe 3.1
            mm (1.8 x) in a flat valley where the truth explains the pokes no better (cost 4.86 against 4.77).
        mu / sigma_friction: friction coefficient of the cone, and the tolerance of a violation (share of |f|).
        prior_sigma_tool / prior_sigma_probe: the prior term's tolerances (x m, z m, theta rad) per object.
        sigma_grasp_m: tolerance of a grasp-validity violation, m (a gripper point off the material beyond the
            gripper's contact tolerance, or a palm point inside the object). Why: on tuning seeds 1000-1019
            (wrench, the active policy) the polished pair was an invalid grasp, and so discarded for the filter's
            mean, after 7 of 20 third pokes, most by 0.2-0.3 mm of the palm in the tool. Adopted with
            ``global_starts`` (sim seeds 1010-1019 x 2, tuning.jsonl at 5603d93, against "default" at be46ff3 on the
            same trials): tool cm wrench 0.12 -> 0.12, hex key 0.06 -> 0.05, pawl 0.57 -> 0.14, gear 0.69 -> 0.55;
            probe cm 0.20 / 0.37 / 0.46 / 0.32 -> 0.22 / 0.34 / 0.64 / 0.36 (the pawl's probe worse).
        contact_radius_m: probe samples within this of the closest one (at a pass's start) are the candidates.
        sample_cell_m: the probe's surface samples thinned to one per cube of this edge for the polish
            (``ObjectModel.thinned_surface_points``; 0: all of them, about 350 candidates per poke on the probe).
            Off: on the load benchmark's bag 0.8 mm took the offline update median 1.50 -> 1.15 s, but by a rule
            written before the run (8b76e15's message) it failed on fresh sim seeds 1580-1649 (wrench, random truth,
            active, 4 pokes, 1 filter seed; policy_tuning.jsonl line 39): tool cm after 3 / 4 pokes 0.23 / 0.07 ->
            0.30 / 0.08 (allowed +0.02), successes of 70 58 / 68 -> 58 / 69, update median 1.06 -> 1.01 s (0.95x,
            0.85x needed: in the policy runs the ranking and the early, few-poke updates weigh as much).
        start_best_pair: start from the filter's best pair as well as from its weighted mean. Off: on tuning seeds
            1000-1007 (wrench, final estimates of filter seed 1000) the mean alone gave tool errors 0.04 / 0.30 /
            0.05 / 0.04 / 0.58 / 0.12 / 0.01 / 2.00 cm at 0.29 s, both starts 0.02 / 0.30 / 0.11 / 0.04 / 0.58 /
            0.12 / 0.02 / 2.00 at 0.52 s. A 3 mm ``contact_radius_m`` found seed 1007 (0.14 cm) but stalled on
            analytic pokes 2.5 mm off (``test_refine.py``), where 4 mm converges.
        passes: least-squares runs per start, each re-selecting the candidate samples at its start.
        max_evaluations: residual evaluations per pass (the Jacobian is by finite differences).
        tolerance: ``least_squares``' ftol, xtol and gtol (tuning seeds 1000, 1001, 1003, 1006, wrench: 1e-4 gave
            the estimates of 1e-8 to 0.01 cm and 0.1 deg at 0.6x the time).
        max_pokes: the most recent pokes used (bounded cost per update).
        min_pokes: pokes needed before the polish runs (one poke leaves most of the pair free).
        retry_cost_per_poke / retry_starts / retry_half_width_tool: where the polished cost exceeds
            ``retry_cost_per_poke`` times the pokes used, ``retry_starts`` more tool starts (0: none) are drawn within
            the half-widths (m, m, rad) of the filter's estimate, the probe at its estimate. On tuning seed 1007
            (wrench) the polish took the filter's 0.49 cm to 2.00 cm at cost 19; eight such starts found 0.03 cm
            (cost 4.9); converged trials end at costs of about 0.2-1.5 over five pokes. Adopted at 8 (sim seeds
            1000-1009 x 2, tuning.jsonl at b78e70d, "default" the same code with 0): tool cm wrench 0.21 -> 0.14,
            hex key 0.39 -> 0.39, pawl 0.38 -> 0.36, gear 0.44 -> 0.30; |rotation| deg 1.45 -> 1.12, 7.59 -> 7.54,
            5.86 -> 5.55, 7.02 -> 4.23; wrench task success 18 -> 20 of 20; probe 0.30 -> 0.29 cm (mean of four).
        retry_screen_evaluations / retry_keep: each wider start first gets one short pass of this many evaluations
            (0: none, every start polished in full), and only the ``retry_keep`` lowest-cost of them are polished in
            full. The cost at a start does not rank the starts (on tuning seed 1007 the start nearest in cost missed
            the 0.07 cm answer that the full polish of all eight found); a short pass does, at half the time.
            Adopted (sim seeds 1010-1019 x 2, tuning.jsonl at be46ff3, "refine_retry_unscreened" the same code with
            0): tool cm within 0.01 of polishing every start on all four tools (wrench 0.12, hex key 0.06 / 0.05,
            pawl 0.57, gear 0.69 / 0.68), wrench task success 20 of 20 either way. The same run confirmed the
            polish on a second block ("no_refine"): tool cm 0.35 -> 0.12, 0.18 -> 0.06, 0.68 -> 0.57, 0.82 -> 0.69.
        global_starts: where the cost still exceeds the bound after the wider starts, this many tool starts (0:
            none) drawn from the tool's whole prior (valid grasps, the probe at its estimate), screened and polished
            like the wider ones. Why: on tuning seeds 1000-1019 (wrench, the active policy) three trials stayed 1-3.5
            cm off after the third poke at costs of 2-1800 while the truth, polished, explained the pokes at 0.06-0.4:
            the filter had put no particle in the truth's basin, and the wider starts (+-6 mm, +-6 deg) do not reach it.
            Adopted (same run, "refine_no_global" the same code with 0): tool cm 0.12 / 0.06 / 0.32 / 0.51 -> 0.12 /
            0.05 / 0.14 / 0.55, converged trials 28 -> 34 of 80.
        global_pair_starts: where the cost is still above the bound after the tool's prior-wide starts, this many
            pairs (0: none) drawn from both objects' priors (``draw_pairs``), screened and polished on the same
            contact model with the prior term ``LOOSE_PRIOR`` times looser (the filter's estimate is what is in
            doubt), the result polished again with the prior term about itself and kept at a lower cost. The last
            accepted pair (``previous``) is tried before any draw, so an answer found once is kept while it explains
            the pokes. Why: on tuning seed 1019 (pawl, both filter seeds) the filter held both objects near the edge
            of their priors, turned 66-79 deg and 71-111 deg the wrong way, from the first poke on, at a polished
            cost of 485-591 where the truth explains the five pokes at 0.30; the probe's tight prior term
            (``prior_sigma_probe``) kept every earlier start at the filter's probe. Adopted on sim seeds 1010-1019
            x filter seeds 1000-1001 (per-trial records of ``multiscope_evaluation.trials.estimate``, the planner's
            default sequences; "refine_no_pairs" in ``scripts/tune.py`` is the same code without): pawl tool cm
            0.55 -> 0.12 (median 0.06 -> 0.04), |rotation| 12.8 -> 2.0 deg, probe 0.46 -> 0.34 cm (1019's probe
            still 1.0-1.1 cm off: its turn about the tip is unobserved, the tool within 0.1 mm); wrench tool cm
            0.127 -> 0.125, probe 0.20 -> 0.21, task success 20 of 20 either way.
            Widened to 32 pairs with ``retry_keep`` 3 (each screened start set polishes its 3 best in full): the
            competing-answer search (``answer_starts``, 32 starts, 6 kept) found an explaining answer 0.1-0.25 cm off
            on tuning seed 1006 after 4 pokes, where the polish's 8 pairs (1 kept) stayed 1.9 cm off at cost 17. On
            sim seeds 1000-1019 (wrench, random truth, the active policy, 1 filter seed; policy_tuning.jsonl at
            7aec8a0) tool cm / task success after 3, 4, 5 pokes: 0.59 / 45 %, 0.19 / 85 %, 0.03 / 100 % before; 32
            pairs alone 0.44 / 55 %, 0.28 / 90 %, 0.07 / 100 %; with ``retry_keep`` 3 (adopted) 0.28 / 55 %, 0.10 /
            90 %, 0.04 / 100 %. They run only where the pokes are not explained.
        contact_starts / contact_cost_per_poke: where the polished cost exceeds ``contact_cost_per_poke`` times the
            pokes used (below ``retry_cost_per_poke``: a wrong answer may explain a few pokes under that bound), up
            to this many start pairs (0: none) built from the pokes (``starts.ContactStarts``: the probe's
            tip on every probe line of action, the tool's outline through the contacts it places) are each polished
            with the prior term about themselves, before any wider start; a lower cost is kept. Why: on tuning seeds
            1020, 1034, 1036 and 1039 (wrench, random truth, the active policy) the estimate stayed 1.3-5 cm off
            after 2-5 pokes at polished costs of 0.24-34, accepted or not, while the truth, polished, explained the
            pokes at 0.03-0.27 (0.02-0.06 per poke); the prior-wide starts never reached its basin and took 20-30 s
            per update. From the pokes' own starts the polish ended 0.00-0.05 cm off after 5 pokes in 1034, 1036
            and 1039 (0.4 cm in 1039 after 4) at 1-4 s per update; 1020 stayed 0.8 cm off, in a flat valley of
            answers 0.1-0.8 cm off at one cost (the pokes do not tell them apart).
            Adopted on sim seeds 1000-1069 (wrench, random truth, the active policy's depth design, 1 filter seed;
            policy_tuning.jsonl at 1a33234 against c5679d4 and 7d4d713, the same trials without): tool cm mean
            (median) / task success after 3, 4, 5 pokes 0.72 (0.32) / 54 %, 0.35 (0.04) / 83 %, 0.22 (0.02) / 93 %
            -> 0.38 (0.21) / 67 %, 0.10 (0.03) / 93 %, 0.08 (0.02) / 96 %. Cut from 8 to the draw's first 3 (it
            orders them best first): in the latency benchmark's live runs the slowest update (seed 1's 2nd poke, 4.0 s
            against the 1.5 s budget) spent 1.5 s of its 2.7 s offline polishing the 8. By a rule written before a
            run on fresh tuning seeds 1440-1509 (wrench, random truth, active, 5 pokes, 1 filter seed; all arms at
            a6ab65d, policy_tuning.jsonl line 37): a candidate's task successes after 3-5 pokes together no fewer than
            the default's less 2, its sum of tool means after 3-5 pokes at most 0.02 cm higher, its probe mean after 5
            pokes at most 0.03 cm higher; of two that pass, the lower mean update time. Tool cm after 3 / 4 / 5 pokes
            (medians), successes of 70, probe cm after 5, mean update s (beside the run's other worker): 8 starts 0.24 /
            0.07 / 0.03 (0.15 / 0.04 / 0.02), 56 / 69 / 70, 0.27, 3.27 s; 3 starts 0.24 / 0.05 / 0.03 (0.15 / 0.04 /
            0.02), 56 / 70 / 70, 0.28, 2.87 s (adopted); 8 screened to 3 (``contact_keep``) 0.23 / 0.07 / 0.03, 56 /
            69 / 70, 0.29, 2.88 s.
            ``contact_cost_per_poke`` 0 (the starts at every update; was 0.15): after 3 pokes a wrong answer explains
            the pokes well under 0.15 per poke. ``scripts/truth_basin.py`` on tuning seeds 1990-2009 (3 pokes, at
            04207ae, truth_basin.jsonl line 1): the truth's basin, polished, was cheaper than the reported estimate in
            8 of 20 runs, estimates 0.03-1.37 cm off at 0.04-0.11 per poke. Adopted by a rule written before a run on
            fresh tuning seeds 2030-2069 (wrench, random truth, active, 4 pokes, 1 filter seed; both arms at 943f70f,
            policy_tuning.jsonl line 49): at least 2 more task successes after 3 pokes, the tool mean after 3 not
            higher, after 4 at most 1 success fewer and 0.02 cm higher, the probe's mean after 4 at most 0.03 cm
            higher, the update median at most 1.5x. Tool cm mean (median) after 3 / 4 pokes, successes of 40, probe cm
            after 4, update median: 0.15 0.226 (0.182) / 0.048, 31 / 40, 0.288, 0.38 s; 0 0.210 (0.126) / 0.035, 34 /
            40, 0.307, 0.52 s. Under wrench noise they ran at every update already (no noise allowance, below), so the
            noisy speed is unchanged.
        contact_loose: each of those starts is first polished with the prior term ``LOOSE_PRIOR`` times looser
            about itself (as the prior-wide pairs are): a start's probe angle is the filter's, nearest among the
            poses that put the tip there, and the tight probe term held all 8 starts of tuning seed 1039 after 4
            pokes at costs of 0.48-0.59 where the truth, polished, costs 0.09. Adopted on sim seeds 1000-1069
            (wrench, random truth, the active policy, 1 filter seed; policy_tuning.jsonl at de0b0aa against
            1a33234-dirty, the same code with it off): tool cm mean (median) / task success after 3, 4, 5 pokes
            0.26 (0.18) / 44, 0.08 (0.03) / 67, 0.06 (0.02) / 67 of 70 -> 0.24 (0.16) / 47, 0.07 (0.02) / 66, 0.05
            (0.02) / 67, at about 1.5 times the time of these starts.
        contact_loose_passes: the passes of that loose polish (``passes`` is the full polish's about the result).
        contact_screen_evaluations: the evaluations of the short pass that screens these starts (``contact_keep``;
            0: the retry screen's ``retry_screen_evaluations``). Why: under noise the starts run at every update,
            and their screen (8 evaluations) and two loose passes took 69 % of the polish's residual evaluations
            (tuning seeds 1070-1071 at 8 %, 10 updates: 218 of 312 per update). 4 evaluations and 1 loose pass
            adopted by a rule written before the runs (7da339a's message), both arms side by side. Under noise
            (fresh sim seeds 1075-1089 at 5 % and 8 %, 30 runs, ``scripts/tune_noise.py``, noise_tuning.jsonl lines
            3-4): pooled tool cm after 3 / 4 / 5 pokes 0.236 / 0.217 / 0.162 -> 0.255 / 0.186 / 0.177 (sum 0.614 ->
            0.618, at most 0.05 higher allowed), successes after 3-5 together 85 -> 84 (83 allowed), update median
            2.91 -> 2.65 s at 5 % and 3.37 -> 2.91 s at 8 % (a lower one required). Noiseless (fresh sim seeds
            1760-1829, active, 4 pokes, 70 trials, policy_tuning.jsonl line 42): tool cm mean (median) after 3 / 4
            pokes 0.266 (0.128) / 0.062 -> 0.273 (0.124) / 0.074 (each at most 0.02 higher allowed), successes 55 /
            69 -> 55 / 69 (each at most 2 fewer allowed); update median 1.72 -> 1.77 s (there the starts run at few
            updates: no saving is to be had).
        contact_keep: > 0 polishes in full only this many of those starts, the ones one short pass
            (``contact_screen_evaluations``, the loose prior term about each) takes lowest; 0: all of them. Why: in the
            latency benchmark's live runs the slowest update (4.0 s against the 1.5 s budget, seed 1's 2nd poke)
            spent 1.5 s of its 2.7 s offline in these starts' polish. Tried with the 8 starts of then, not adopted
            (the run under ``contact_starts``): as accurate as polishing all 8, but no faster than the draw's first 3
            unscreened, since the screen of 8 costs about what 2 full polishes do. With the 3 starts, 1 adopted: on
            the load benchmark's recorded bag (24 pokes) the starts ran at most updates and the screened best was
            always the one that won, so the estimates stayed bit-identical at 0.69x the polish time. By a rule
            written before a run on fresh sim seeds 1650-1719 (wrench, random truth, active, 4 pokes, 1 filter seed;
            both arms at 27823d5, policy_tuning.jsonl line 40): successes after 3 and after 4 pokes each no fewer
            than the default's less 2, tool means after 3 and 4 each at most 0.02 cm higher. Tool cm mean (median)
            after 3 / 4 pokes, successes of 70: all 3 polished 0.35 (0.14) / 0.06, 55 / 69; 1 kept 0.28 (0.13) /
            0.06, 57 / 69; update median 1.88 -> 1.77 s, max 33.9 -> 23.8 s (interleaved, beside a CI run).
            Their bound has no noise allowance (``noise_allowance`` raises only the wider searches'), so they run at
            every noisy update. Raising it by ``noise_cost`` too was tried at 898c587 (``contact_noise_allowance``),
            not adopted by a rule written before the run (that commit's message: successes after 3-5 pokes together
            at least the default's less 2, a sum of tool means after 3-5 pokes at most 0.05 cm higher, a lower update
            median): on fresh sim seeds 1035-1049 at 5 % and 8 % wrench noise (30 runs, ``scripts/tune_noise.py``,
            noise_tuning.jsonl lines 1-2) tool cm after 3 / 4 / 5 pokes 0.243 / 0.093 / 0.121 -> 0.227 / 0.135 /
            0.194 (sum 0.458 -> 0.556: fails), successes 81 -> 80, update median 2.14 -> 1.59 s at 5 %, 2.33 ->
            2.05 s at 8 %. Under noise these starts are what brings the tool in after 4-5 pokes.
        noise_allowance: the wider searches' bound (``retry_cost_per_poke`` per poke) is raised by the cost the
            pokes' wrench offset is expected to leave at the truth (``PolishProblem.noise_cost``, reported as
            ``Refined.noise_cost`` either way; 0 on noiseless pokes, where nothing changes). Why: noisy pokes cost
            about 0.7-1 per poke at the truth, above the bound, so every noisy update runs the retry, tool and
            prior-wide pair starts: on 5 % and 8 % wrench noise (sim seeds 1000-1009, random truth, wrench, filter
            seed 1000, 5 pokes) the update median was 12.0 s (p90 21.7 s), the prior-wide pairs most of it. By a
            rule written before the run (c1cbae8's parent), task successes after 3-5 pokes no fewer than the
            default's less 2 and a sum of tool means after 3-5 pokes at most 0.05 cm higher, it first failed on the
            sum: tool cm after 3 / 4 / 5 pokes 0.337 / 0.306 / 0.205 -> 0.349 / 0.343 / 0.208 (sum 0.848 -> 0.900),
            final successes 19 -> 20 of 20, update median 12.0 -> 2.6 s. Stage by stage on those 80 noisy updates
            the wide searches ran in 62, took 75 % of the polish's time, lowered the cost in 16 by a median of 0.04
            (the noise's own cost: a median of 3.84) and there moved the tool 0.05 cm further from the truth on
            average (better in 7, worse in 8): under noise the answers lie in flat valleys, and which basin a search
            finds is a coin flip. Run again by a rule written before it (efe7291: the same rule on fresh sim seeds
            1020-1034 at 5 % and 8 %, 30 runs, and the sum rule pooled with the first 20) and adopted: tool cm
            after 3 / 4 / 5 pokes 0.270 / 0.158 / 0.153 -> 0.250 / 0.147 / 0.126 (medians 0.148 / 0.031 / 0.029 ->
            0.114 / 0.071 / 0.033), successes 21 / 26 / 29 -> 22 / 27 / 29 of 30; pooled over 50 runs the sum 0.688
            -> 0.674 cm; update median 10.8 -> 2.6 s, p90 21.2 -> 8.8 s (arms run two or three at a time on the
            2 cores). The noisy hex-key fixture (``tests/test_bags.py``) ends 2.8 mm off against 2.1 before.
        accept_cost_per_poke: the polished pair replaces the filter's estimate only at a cost per poke up to this
            (about 8 times the retry bound: the pokes plainly unexplained, the fit not to be trusted over the
            filter's mean). Why: the noisy hex-key fixture (5 % wrench noise, ``tests/test_bags.py``) ends with the
            polish at 8-18 per poke and 5.6 mm off where the filter's mean is within half its 2.2 mm baseline.
            The cost of the bound: on the 5 % noise wrench trials of sim seeds 1000-1009 (truth at the centre,
            filter seed = sim seed) the noise alone costs 9-27 per poke, so the filter's mean is reported in all ten
            (tool 0.30 cm, task success 6 of 10); keeping the local polish (the filter's estimate and the wider starts
            about it) at any cost, and far answers only under the bound, gave 0.16 cm and 10 of 10 there, but the
            noisy hex-key fixture then ended 6.5 mm off (tried at 950f333, not adopted). Those costs were measured
            with the line tolerance of noiseless pokes; ``estimate_line_rel`` widens it by the error the pokes show,
            and the truth then explains them at about 1 per poke, under this bound.
        answer_starts / answer_keep / answer_min_pokes / answer_max_pokes / answer_merge: the competing answers
            (``ActionResult.answers``; 0 starts: off, the default): after an update with min..max pokes, this many
            pairs drawn from both priors are polished (``explaining_pairs``) and those that explain the pokes (cost
            per poke at most ``retry_cost_per_poke``, valid grasps) kept, one per cell of (m, rad) of the tool pose;
            ``answer_keep`` > 0 polishes in full only that many of the starts after a short screening pass.
            A diagnosis, not an estimate: what the pokes cannot yet rule out. It changes no estimate (its own child
            generator) and costs about 0.3-1 s per start (32 starts: 9-39 s per update on this VM), so it is for
            offline analysis (``scripts/competing_answers.py``), not the live budget.
        inject: the polished pair also replaces the filter's lowest-weight particle pair (else it is reported only).
            Tried, not adopted (same run, "refine_inject"): tool cm 0.19 / 0.38 / 0.38 / 0.37, task success 20 of
            20, converged 38 of 80: better on the gear and in task success by one trial, worse on the other three.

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
