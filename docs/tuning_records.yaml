# The tuning records of the estimator's settings: for each tuned default, how it was chosen (the rule, the
# sim seeds >= 1000, the runs, the decision), moved here from the settings' docstrings and comments.
# Rendered into docs/TUNING.md with the runs of benchmarks/results/*tuning.jsonl (python3 -m
# multiscope_evaluation.tuning_doc); each entry names the setting, the fields it covers and the decision.
- setting: RefineConfig.enabled
  fields:
  - enabled
  decision: adopted (on)
  record: 'polish the estimate after every update. Adopted on tuning seeds (sim seeds 1000-1009 x filter seeds 1000-1001,
    ``multiscope diagnose tune``, tuning.jsonl at 64b0473, "no_refine" the same code without it): tool cm wrench 0.29 -> 0.17,
    hex key 0.46 -> 0.35, pawl 0.54 -> 0.36, gear 0.50 -> 0.45 (medians 0.26 / 0.14 / 0.18 / 0.14 -> 0.09 / 0.03 / 0.03
    / 0.08); |rotation| deg 2.23 -> 1.20, 8.44 -> 5.96, 7.76 -> 5.65, 7.13 -> 6.91; wrench task success 16 -> 19 of 20;
    converged trials 23 -> 40 of 80; probe cm 0.32 -> 0.27 (mean of the four tools).'
- setting: RefineConfig.sigma_line_rel
  fields:
  - sigma_line_rel
  decision: 'kept at 0: 0.05 tried, not adopted'
  record: 'the contact wrench''s relative error (share of |F| and of |T|; 0: none), added to ``sigma_line_m`` in quadrature
    per candidate point (``line_sigma``: sqrt(2) times it times the lever arm |T| / |F| and the point''s distance from
    the EE together). The figures below were measured when only the lever arm counted (``sqrt(2) sigma_line_rel |T| /
    |F|``, before 1965cc3). Off: a candidate for the wrench noise of the paper''s Sec. V-C (a per-poke offset of n % of
    |F| and |T|) under which the polish''s cost at the truth is 9-27 per poke at 5 %. On the 5 % noise wrench trials of
    sim seeds 1000-1009 (truth at the centre, filter seed = sim seed): 0 (the default) tool 0.30 cm, task success 6 of
    10; 0.03 the same; 0.05 (the noise''s own level) 0.27 cm, 8 of 10. Not adopted: the estimator is not told the noise
    (the paper''s Sigma_m comes from the static window), and at 0.05 a 10 cm lever arm loosens the line tolerance from
    1 to 7 mm on noiseless pokes as well: on sim seeds 1010-1019 x filter seeds 1000-1001 without noise the wrench went
    0.125 -> 0.122 cm (20 of 20 either way), the pawl 0.12 -> 0.19 cm, |rotation| 2.0 -> 2.9 deg.'
- setting: RefineConfig.estimate_line_rel
  fields:
  - estimate_line_rel
  decision: adopted
  record: 'the line tolerance''s relative offset is read off the pokes themselves (``line_offset_share``: ``sensor.relative_offset``,
    the two arms'' world forces'' imbalance and each wrench''s pitch F . T beyond the sensor noise, pooled over the pokes
    used), at least ``sigma_line_rel``: the wrench error the estimator is not told. Noiseless pokes show none (0 on every
    poke of sim seeds 1010-1019, wrench and pawl, random truth: the floor explains both), so the tolerance and the estimates
    stay as they were there. Adopted on 5 % noise, truth at the centre, sim seeds 1000-1009, filter seed = sim seed (per-trial
    records, ``/tmp`` scripts, not kept): it read 0.031-0.059 (the truth 0.05) and the polish, accepted in every trial
    now, gave the wrench 0.11 cm mean (median 0.03), task success 10 of 10 (without: 0.30 cm, 6 of 10, the filter''s mean
    reported in all ten) and the hex key 0.09 cm (without: 0.25 cm; better in 10 of 10); the probe 0.29 cm on the hex
    key (0.31 the filter''s), worse on the wrench in 3 of the first 4. The noisy hex-key fixture (``tests/test_bags.py``)
    is the counter-example: it reads 0.05, and the polish ends 2.1 mm off (0.92 x its baseline) and the probe 3.1 mm (1.8
    x) in a flat valley where the truth explains the pokes no better (cost 4.86 against 4.77).'
- setting: RefineConfig.sigma_grasp_m
  fields:
  - sigma_grasp_m
  decision: adopted
  record: 'tolerance of a grasp-validity violation, m (a gripper point off the material beyond the gripper''s contact
    tolerance, or a palm point inside the object). Why: on tuning seeds 1000-1019 (wrench, the active policy) the polished
    pair was an invalid grasp, and so discarded for the filter''s mean, after 7 of 20 third pokes, most by 0.2-0.3 mm
    of the palm in the tool. Adopted with ``global_starts`` (sim seeds 1010-1019 x 2, tuning.jsonl at 5603d93, against
    "default" at be46ff3 on the same trials): tool cm wrench 0.12 -> 0.12, hex key 0.06 -> 0.05, pawl 0.57 -> 0.14, gear
    0.69 -> 0.55; probe cm 0.20 / 0.37 / 0.46 / 0.32 -> 0.22 / 0.34 / 0.64 / 0.36 (the pawl''s probe worse).'
- setting: RefineConfig.sample_cell_m
  fields:
  - sample_cell_m
  decision: 'kept at 0: 0.8 mm failed the rule written before its run'
  record: 'the probe''s surface samples thinned to one per cube of this edge for the polish (``ObjectModel.thinned_surface_points``;
    0: all of them, about 350 candidates per poke on the probe). Off: on the load benchmark''s bag 0.8 mm took the offline
    update median 1.50 -> 1.15 s, but by a rule written before the run (8b76e15''s message) it failed on fresh sim seeds
    1580-1649 (wrench, random truth, active, 4 pokes, 1 filter seed; policy_tuning.jsonl line 39): tool cm after 3 / 4
    pokes 0.23 / 0.07 -> 0.30 / 0.08 (allowed +0.02), successes of 70 58 / 68 -> 58 / 69, update median 1.06 -> 1.01 s
    (0.95x, 0.85x needed: in the policy runs the ranking and the early, few-poke updates weigh as much).'
- setting: RefineConfig.start_best_pair
  fields:
  - start_best_pair
  decision: 'off: the mean alone as accurate, in half the time'
  record: 'start from the filter''s best pair as well as from its weighted mean. Off: on tuning seeds 1000-1007 (wrench,
    final estimates of filter seed 1000) the mean alone gave tool errors 0.04 / 0.30 / 0.05 / 0.04 / 0.58 / 0.12 / 0.01
    / 2.00 cm at 0.29 s, both starts 0.02 / 0.30 / 0.11 / 0.04 / 0.58 / 0.12 / 0.02 / 2.00 at 0.52 s. A 3 mm ``contact_radius_m``
    found seed 1007 (0.14 cm) but stalled on analytic pokes 2.5 mm off (``test_refine.py``), where 4 mm converges.'
- setting: RefineConfig.tolerance
  fields:
  - tolerance
  decision: '1e-4 chosen on tuning seeds: the same estimates in 0.6x the time'
  record: '``least_squares``'' ftol, xtol and gtol (tuning seeds 1000, 1001, 1003, 1006, wrench: 1e-4 gave the estimates
    of 1e-8 to 0.01 cm and 0.1 deg at 0.6x the time).'
- setting: RefineConfig.retry_cost_per_poke
  fields:
  - retry_cost_per_poke
  - retry_starts
  - retry_half_width_tool
  decision: adopted at 8 starts
  record: 'where the polished cost exceeds ``retry_cost_per_poke`` times the pokes used, ``retry_starts`` more tool starts
    (0: none) are drawn within the half-widths (m, m, rad) of the filter''s estimate, the probe at its estimate. On tuning
    seed 1007 (wrench) the polish took the filter''s 0.49 cm to 2.00 cm at cost 19; eight such starts found 0.03 cm (cost
    4.9); converged trials end at costs of about 0.2-1.5 over five pokes. Adopted at 8 (sim seeds 1000-1009 x 2, tuning.jsonl
    at b78e70d, "default" the same code with 0): tool cm wrench 0.21 -> 0.14, hex key 0.39 -> 0.39, pawl 0.38 -> 0.36,
    gear 0.44 -> 0.30; |rotation| deg 1.45 -> 1.12, 7.59 -> 7.54, 5.86 -> 5.55, 7.02 -> 4.23; wrench task success 18 ->
    20 of 20; probe 0.30 -> 0.29 cm (mean of four).'
- setting: RefineConfig.retry_screen_evaluations
  fields:
  - retry_screen_evaluations
  - retry_keep
  decision: adopted
  record: 'each wider start first gets one short pass of this many evaluations (0: none, every start polished in full),
    and only the ``retry_keep`` lowest-cost of them are polished in full. The cost at a start does not rank the starts
    (on tuning seed 1007 the start nearest in cost missed the 0.07 cm answer that the full polish of all eight found);
    a short pass does, at half the time. Adopted (sim seeds 1010-1019 x 2, tuning.jsonl at be46ff3, "refine_retry_unscreened"
    the same code with 0): tool cm within 0.01 of polishing every start on all four tools (wrench 0.12, hex key 0.06 /
    0.05, pawl 0.57, gear 0.69 / 0.68), wrench task success 20 of 20 either way. The same run confirmed the polish on
    a second block ("no_refine"): tool cm 0.35 -> 0.12, 0.18 -> 0.06, 0.68 -> 0.57, 0.82 -> 0.69.'
- setting: RefineConfig.global_starts
  fields:
  - global_starts
  decision: adopted
  record: 'where the cost still exceeds the bound after the wider starts, this many tool starts (0: none) drawn from the
    tool''s whole prior (valid grasps, the probe at its estimate), screened and polished like the wider ones. Why: on
    tuning seeds 1000-1019 (wrench, the active policy) three trials stayed 1-3.5 cm off after the third poke at costs
    of 2-1800 while the truth, polished, explained the pokes at 0.06-0.4: the filter had put no particle in the truth''s
    basin, and the wider starts (+-6 mm, +-6 deg) do not reach it. Adopted (same run, "refine_no_global" the same code
    with 0): tool cm 0.12 / 0.06 / 0.32 / 0.51 -> 0.12 / 0.05 / 0.14 / 0.55, converged trials 28 -> 34 of 80.'
- setting: RefineConfig.global_pair_starts
  fields:
  - global_pair_starts
  decision: adopted; widened to 32 pairs with retry_keep 3
  record: 'where the cost is still above the bound after the tool''s prior-wide starts, this many pairs (0: none) drawn
    from both objects'' priors (``draw_pairs``), screened and polished on the same contact model with the prior term ``LOOSE_PRIOR``
    times looser (the filter''s estimate is what is in doubt), the result polished again with the prior term about itself
    and kept at a lower cost. The last accepted pair (``previous``) is tried before any draw, so an answer found once
    is kept while it explains the pokes. Why: on tuning seed 1019 (pawl, both filter seeds) the filter held both objects
    near the edge of their priors, turned 66-79 deg and 71-111 deg the wrong way, from the first poke on, at a polished
    cost of 485-591 where the truth explains the five pokes at 0.30; the probe''s tight prior term (``prior_sigma_probe``)
    kept every earlier start at the filter''s probe. Adopted on sim seeds 1010-1019 x filter seeds 1000-1001 (per-trial
    records of ``multiscope_evaluation.trials.estimate``, the planner''s default sequences; "refine_no_pairs" in ``multiscope diagnose tune``
    is the same code without): pawl tool cm 0.55 -> 0.12 (median 0.06 -> 0.04), |rotation| 12.8 -> 2.0 deg, probe 0.46
    -> 0.34 cm (1019''s probe still 1.0-1.1 cm off: its turn about the tip is unobserved, the tool within 0.1 mm); wrench
    tool cm 0.127 -> 0.125, probe 0.20 -> 0.21, task success 20 of 20 either way. Widened to 32 pairs with ``retry_keep``
    3 (each screened start set polishes its 3 best in full): the competing-answer search (``answer_starts``, 32 starts,
    6 kept) found an explaining answer 0.1-0.25 cm off on tuning seed 1006 after 4 pokes, where the polish''s 8 pairs
    (1 kept) stayed 1.9 cm off at cost 17. On sim seeds 1000-1019 (wrench, random truth, the active policy, 1 filter seed;
    policy_tuning.jsonl at 7aec8a0) tool cm / task success after 3, 4, 5 pokes: 0.59 / 45 %, 0.19 / 85 %, 0.03 / 100 %
    before; 32 pairs alone 0.44 / 55 %, 0.28 / 90 %, 0.07 / 100 %; with ``retry_keep`` 3 (adopted) 0.28 / 55 %, 0.10 /
    90 %, 0.04 / 100 %. They run only where the pokes are not explained.'
- setting: RefineConfig.contact_starts
  fields:
  - contact_starts
  - contact_cost_per_poke
  decision: adopted
  record: 'where the polished cost exceeds ``contact_cost_per_poke`` times the pokes used (below ``retry_cost_per_poke``:
    a wrong answer may explain a few pokes under that bound), up to this many start pairs (0: none) built from the pokes
    (``starts.ContactStarts``: the probe''s tip on every probe line of action, the tool''s outline through the contacts
    it places) are each polished with the prior term about themselves, before any wider start; a lower cost is kept. Why:
    on tuning seeds 1020, 1034, 1036 and 1039 (wrench, random truth, the active policy) the estimate stayed 1.3-5 cm off
    after 2-5 pokes at polished costs of 0.24-34, accepted or not, while the truth, polished, explained the pokes at 0.03-0.27
    (0.02-0.06 per poke); the prior-wide starts never reached its basin and took 20-30 s per update. From the pokes''
    own starts the polish ended 0.00-0.05 cm off after 5 pokes in 1034, 1036 and 1039 (0.4 cm in 1039 after 4) at 1-4
    s per update; 1020 stayed 0.8 cm off, in a flat valley of answers 0.1-0.8 cm off at one cost (the pokes do not tell
    them apart). Adopted on sim seeds 1000-1069 (wrench, random truth, the active policy''s depth design, 1 filter seed;
    policy_tuning.jsonl at 1a33234 against c5679d4 and 7d4d713, the same trials without): tool cm mean (median) / task
    success after 3, 4, 5 pokes 0.72 (0.32) / 54 %, 0.35 (0.04) / 83 %, 0.22 (0.02) / 93 % -> 0.38 (0.21) / 67 %, 0.10
    (0.03) / 93 %, 0.08 (0.02) / 96 %. Cut from 8 to the draw''s first 3 (it orders them best first): in the latency benchmark''s
    live runs the slowest update (seed 1''s 2nd poke, 4.0 s against the 1.5 s budget) spent 1.5 s of its 2.7 s offline
    polishing the 8. By a rule written before a run on fresh tuning seeds 1440-1509 (wrench, random truth, active, 5 pokes,
    1 filter seed; all arms at a6ab65d, policy_tuning.jsonl line 37): a candidate''s task successes after 3-5 pokes together
    no fewer than the default''s less 2, its sum of tool means after 3-5 pokes at most 0.02 cm higher, its probe mean
    after 5 pokes at most 0.03 cm higher; of two that pass, the lower mean update time. Tool cm after 3 / 4 / 5 pokes
    (medians), successes of 70, probe cm after 5, mean update s (beside the run''s other worker): 8 starts 0.24 / 0.07
    / 0.03 (0.15 / 0.04 / 0.02), 56 / 69 / 70, 0.27, 3.27 s; 3 starts 0.24 / 0.05 / 0.03 (0.15 / 0.04 / 0.02), 56 / 70
    / 70, 0.28, 2.87 s (adopted); 8 screened to 3 (``contact_keep``) 0.23 / 0.07 / 0.03, 56 / 69 / 70, 0.29, 2.88 s. ``contact_cost_per_poke``
    0 (the starts at every update; was 0.15): after 3 pokes a wrong answer explains the pokes well under 0.15 per poke.
    ``multiscope diagnose truth_basin`` on tuning seeds 1990-2009 (3 pokes, at 04207ae, truth_basin.jsonl line 1): the truth''s
    basin, polished, was cheaper than the reported estimate in 8 of 20 runs, estimates 0.03-1.37 cm off at 0.04-0.11 per
    poke. Adopted by a rule written before a run on fresh tuning seeds 2030-2069 (wrench, random truth, active, 4 pokes,
    1 filter seed; both arms at 943f70f, policy_tuning.jsonl line 49): at least 2 more task successes after 3 pokes, the
    tool mean after 3 not higher, after 4 at most 1 success fewer and 0.02 cm higher, the probe''s mean after 4 at most
    0.03 cm higher, the update median at most 1.5x. Tool cm mean (median) after 3 / 4 pokes, successes of 40, probe cm
    after 4, update median: 0.15 0.226 (0.182) / 0.048, 31 / 40, 0.288, 0.38 s; 0 0.210 (0.126) / 0.035, 34 / 40, 0.307,
    0.52 s. Under wrench noise they ran at every update already (no noise allowance, below), so the noisy speed is unchanged.'
- setting: RefineConfig.contact_loose
  fields:
  - contact_loose
  decision: adopted
  record: 'each of those starts is first polished with the prior term ``LOOSE_PRIOR`` times looser about itself (as the
    prior-wide pairs are): a start''s probe angle is the filter''s, nearest among the poses that put the tip there, and
    the tight probe term held all 8 starts of tuning seed 1039 after 4 pokes at costs of 0.48-0.59 where the truth, polished,
    costs 0.09. Adopted on sim seeds 1000-1069 (wrench, random truth, the active policy, 1 filter seed; policy_tuning.jsonl
    at de0b0aa against 1a33234-dirty, the same code with it off): tool cm mean (median) / task success after 3, 4, 5 pokes
    0.26 (0.18) / 44, 0.08 (0.03) / 67, 0.06 (0.02) / 67 of 70 -> 0.24 (0.16) / 47, 0.07 (0.02) / 66, 0.05 (0.02) / 67,
    at about 1.5 times the time of these starts.'
- setting: RefineConfig.contact_screen_evaluations
  fields:
  - contact_screen_evaluations
  decision: adopted by a rule written before the run
  record: 'the evaluations of the short pass that screens these starts (``contact_keep``; 0: the retry screen''s ``retry_screen_evaluations``).
    Why: under noise the starts run at every update, and their screen (8 evaluations) and two loose passes took 69 % of
    the polish''s residual evaluations (tuning seeds 1070-1071 at 8 %, 10 updates: 218 of 312 per update). 4 evaluations
    and 1 loose pass adopted by a rule written before the runs (7da339a''s message), both arms side by side. Under noise
    (fresh sim seeds 1075-1089 at 5 % and 8 %, 30 runs, ``multiscope diagnose tune_noise``, noise_tuning.jsonl lines 3-4): pooled
    tool cm after 3 / 4 / 5 pokes 0.236 / 0.217 / 0.162 -> 0.255 / 0.186 / 0.177 (sum 0.614 -> 0.618, at most 0.05 higher
    allowed), successes after 3-5 together 85 -> 84 (83 allowed), update median 2.91 -> 2.65 s at 5 % and 3.37 -> 2.91
    s at 8 % (a lower one required). Noiseless (fresh sim seeds 1760-1829, active, 4 pokes, 70 trials, policy_tuning.jsonl
    line 42): tool cm mean (median) after 3 / 4 pokes 0.266 (0.128) / 0.062 -> 0.273 (0.124) / 0.074 (each at most 0.02
    higher allowed), successes 55 / 69 -> 55 / 69 (each at most 2 fewer allowed); update median 1.72 -> 1.77 s (there
    the starts run at few updates: no saving is to be had).'
- setting: RefineConfig.contact_keep
  fields:
  - contact_keep
  decision: 1 adopted; screening the 8 starts of then not adopted
  record: '> 0 polishes in full only this many of those starts, the ones one short pass (``contact_screen_evaluations``,
    the loose prior term about each) takes lowest; 0: all of them. Why: in the latency benchmark''s live runs the slowest
    update (4.0 s against the 1.5 s budget, seed 1''s 2nd poke) spent 1.5 s of its 2.7 s offline in these starts'' polish.
    Tried with the 8 starts of then, not adopted (the run under ``contact_starts``): as accurate as polishing all 8, but
    no faster than the draw''s first 3 unscreened, since the screen of 8 costs about what 2 full polishes do. With the
    3 starts, 1 adopted: on the load benchmark''s recorded bag (24 pokes) the starts ran at most updates and the screened
    best was always the one that won, so the estimates stayed bit-identical at 0.69x the polish time. By a rule written
    before a run on fresh sim seeds 1650-1719 (wrench, random truth, active, 4 pokes, 1 filter seed; both arms at 27823d5,
    policy_tuning.jsonl line 40): successes after 3 and after 4 pokes each no fewer than the default''s less 2, tool means
    after 3 and 4 each at most 0.02 cm higher. Tool cm mean (median) after 3 / 4 pokes, successes of 70: all 3 polished
    0.35 (0.14) / 0.06, 55 / 69; 1 kept 0.28 (0.13) / 0.06, 57 / 69; update median 1.88 -> 1.77 s, max 33.9 -> 23.8 s
    (interleaved, beside a CI run). Their bound has no noise allowance (``noise_allowance`` raises only the wider searches''),
    so they run at every noisy update. Raising it by ``noise_cost`` too was tried at 898c587 (``contact_noise_allowance``),
    not adopted by a rule written before the run (that commit''s message: successes after 3-5 pokes together at least
    the default''s less 2, a sum of tool means after 3-5 pokes at most 0.05 cm higher, a lower update median): on fresh
    sim seeds 1035-1049 at 5 % and 8 % wrench noise (30 runs, ``multiscope diagnose tune_noise``, noise_tuning.jsonl lines 1-2)
    tool cm after 3 / 4 / 5 pokes 0.243 / 0.093 / 0.121 -> 0.227 / 0.135 / 0.194 (sum 0.458 -> 0.556: fails), successes
    81 -> 80, update median 2.14 -> 1.59 s at 5 %, 2.33 -> 2.05 s at 8 %. Under noise these starts are what brings the
    tool in after 4-5 pokes.'
- setting: RefineConfig.noise_allowance
  fields:
  - noise_allowance
  decision: adopted
  record: 'the wider searches'' bound (``retry_cost_per_poke`` per poke) is raised by the cost the pokes'' wrench offset
    is expected to leave at the truth (``PolishProblem.noise_cost``, reported as ``Refined.noise_cost`` either way; 0
    on noiseless pokes, where nothing changes). Why: noisy pokes cost about 0.7-1 per poke at the truth, above the bound,
    so every noisy update runs the retry, tool and prior-wide pair starts: on 5 % and 8 % wrench noise (sim seeds 1000-1009,
    random truth, wrench, filter seed 1000, 5 pokes) the update median was 12.0 s (p90 21.7 s), the prior-wide pairs most
    of it. By a rule written before the run (c1cbae8''s parent), task successes after 3-5 pokes no fewer than the default''s
    less 2 and a sum of tool means after 3-5 pokes at most 0.05 cm higher, it first failed on the sum: tool cm after 3
    / 4 / 5 pokes 0.337 / 0.306 / 0.205 -> 0.349 / 0.343 / 0.208 (sum 0.848 -> 0.900), final successes 19 -> 20 of 20,
    update median 12.0 -> 2.6 s. Stage by stage on those 80 noisy updates the wide searches ran in 62, took 75 % of the
    polish''s time, lowered the cost in 16 by a median of 0.04 (the noise''s own cost: a median of 3.84) and there moved
    the tool 0.05 cm further from the truth on average (better in 7, worse in 8): under noise the answers lie in flat
    valleys, and which basin a search finds is a coin flip. Run again by a rule written before it (efe7291: the same rule
    on fresh sim seeds 1020-1034 at 5 % and 8 %, 30 runs, and the sum rule pooled with the first 20) and adopted: tool
    cm after 3 / 4 / 5 pokes 0.270 / 0.158 / 0.153 -> 0.250 / 0.147 / 0.126 (medians 0.148 / 0.031 / 0.029 -> 0.114 /
    0.071 / 0.033), successes 21 / 26 / 29 -> 22 / 27 / 29 of 30; pooled over 50 runs the sum 0.688 -> 0.674 cm; update
    median 10.8 -> 2.6 s, p90 21.2 -> 8.8 s (arms run two or three at a time on the 2 cores). The noisy hex-key fixture
    (``tests/test_bags.py``) ends 2.8 mm off against 2.1 before.'
- setting: RefineConfig.accept_cost_per_poke
  fields:
  - accept_cost_per_poke
  decision: 5 per poke kept; the local polish at any cost tried at 950f333, not adopted
  record: 'the polished pair replaces the filter''s estimate only at a cost per poke up to this (about 8 times the retry
    bound: the pokes plainly unexplained, the fit not to be trusted over the filter''s mean). Why: the noisy hex-key fixture
    (5 % wrench noise, ``tests/test_bags.py``) ends with the polish at 8-18 per poke and 5.6 mm off where the filter''s
    mean is within half its 2.2 mm baseline. The cost of the bound: on the 5 % noise wrench trials of sim seeds 1000-1009
    (truth at the centre, filter seed = sim seed) the noise alone costs 9-27 per poke, so the filter''s mean is reported
    in all ten (tool 0.30 cm, task success 6 of 10); keeping the local polish (the filter''s estimate and the wider starts
    about it) at any cost, and far answers only under the bound, gave 0.16 cm and 10 of 10 there, but the noisy hex-key
    fixture then ended 6.5 mm off (tried at 950f333, not adopted). Those costs were measured with the line tolerance of
    noiseless pokes; ``estimate_line_rel`` widens it by the error the pokes show, and the truth then explains them at
    about 1 per poke, under this bound.'
- setting: RefineConfig.answer_starts
  fields:
  - answer_starts
  - answer_keep
  - answer_min_pokes
  - answer_max_pokes
  - answer_merge
  decision: 'off by default: a diagnosis, not an estimate (seconds per update)'
  record: 'the competing answers (``ActionResult.answers``; 0 starts: off, the default): after an update with min..max
    pokes, this many pairs drawn from both priors are polished (``explaining_pairs``) and those that explain the pokes
    (cost per poke at most ``retry_cost_per_poke``, valid grasps) kept, one per cell of (m, rad) of the tool pose; ``answer_keep``
    > 0 polishes in full only that many of the starts after a short screening pass. A diagnosis, not an estimate: what
    the pokes cannot yet rule out. It changes no estimate (its own child generator) and costs about 0.3-1 s per start
    (32 starts: 9-39 s per update on this VM), so it is for offline analysis (``multiscope diagnose competing_answers``), not the
    live budget.'
- setting: RefineConfig.inject
  fields:
  - inject
  decision: 'off: tried, not adopted'
  record: 'the polished pair also replaces the filter''s lowest-weight particle pair (else it is reported only). Tried,
    not adopted (same run, "refine_inject"): tool cm 0.19 / 0.38 / 0.38 / 0.37, task success 20 of 20, converged 38 of
    80: better on the gear and in task success by one trial, worse on the other three.'
- setting: PolicyConfig.min_hit_fraction
  fields:
  - min_hit_fraction
  decision: 0.3, adopted with the Bayesian design (PolicyConfig.design_particles)
  record: 'candidates that miss the tool for more of the particles are not proposed. 0.3 (with the D-optimal design averaged
    over the particles, below): lines onto the tool''s far end, which a wide belief often misses, are proposed; the design''s
    expectation counts a miss as no gain, and the cell tries the next line where one misses'
- setting: PolicyConfig.objective
  fields:
  - objective
  decision: '"design", on tuning seeds 1000-1009'
  record: '"design" (default): sequential A-optimal design on the linearised outcome model (the earlier pokes'' Fisher
    information, not the particles'' spread); "pose": the expected reduction of the lever-weighted pose variance read
    from the particles'' spread; "information": the information of the whole outcome. On tuning seeds 1000-1009 (wrench,
    random truth, 5 pokes, 38c1e19) "design" gave 0.55 cm and 6/10 task successes, "pose" 0.65 cm and 5/10 (policy_tuning.jsonl);
    before that (6c87b19) "pose" 3/10 and 0.75 cm, "information" 1/10.'
- setting: PolicyConfig.first_objective
  fields:
  - first_objective
  decision: '"": the other objectives tried, not adopted'
  record: 'the objective of the first poke (no earlier poke yet; "": ``objective``). The design linearises the outcome
    at the mean of the prior''s particles, which spread +-3 cm and +-45 deg, and its first poke is the worst of the three
    policies'' (tuning: 1.30-1.64 cm after it against the planner''s 1.01-1.08). Tried, not adopted (sim seeds 1000-1009,
    1 filter seed, policy_tuning.jsonl at c96bf9d): "pose" and "information" chose alike, 1.71 cm after the first poke
    against the design''s 1.66, 0.85 / 0.69 cm after 3 / 5 against 0.80 / 0.40'
- setting: PolicyConfig.design_particles
  fields:
  - design_particles
  decision: 40 adopted
  record: '"design": > 0 scores a candidate by its gain averaged over this many of the highest-weighted particles (each
    with the earlier pokes'' lines rebuilt at its pose, a line that misses it gaining nothing there): the Bayesian design,
    the expectation over the belief instead of the value at its mean; 0: at the mean Adopted with ``design_criterion =
    "d"`` and ``min_hit_fraction = 0.3`` (the cell sweeping a missed line from the third poke, panda_sim_bridge LINE_SWEEP_M):
    on sim seeds 1000-1019 (wrench, random truth, 1 filter seed, policy_tuning.jsonl at 5f664ec) tool cm after 1..5 pokes
    1.34 1.05 0.69 0.45 0.24, task success 5 20 45 80 95 %, against 1.16 1.44 0.90 0.62 0.26 and 0 5 20 60 70 % with the
    A-optimal design at the mean (0.8 hit fraction; policy_tuning.jsonl at 7a64c7e and 47422ef); without the sweep 1.35
    1.05 0.67 0.43 0.41 (two of the 20 trials locked 3-4 cm off, their later pokes all on the handle''s flanks), 5 20
    50 85 90 %'
- setting: PolicyConfig.design_laplace
  fields:
  - design_laplace
  decision: 'off: tried, failed the rule written before its run'
  record: '"design", once an earlier poke exists: > 0 averages the gain over ``laplace_points`` (the mean and +- this
    many standard deviations along each axis of the linearised posterior of the prior box and the earlier pokes) instead
    of the particles; 0: the particles (``design_particles``). Tried, not adopted: the third poke''s choice is what fails
    3-poke trials (``multiscope diagnose poke_oracle``: the best of the ranking''s first 12 candidates gave task success in all
    16 tuning trials tried), and the particles end far narrower than the error. By a rule written before a run on fresh
    tuning seeds 1370-1439 (all three arms at eca47cc, policy_tuning.jsonl line 36): at least 3 more task successes after
    3-5 pokes together than the default, a sum of tool means after 3-5 pokes at most 0.02 cm higher, the probe''s mean
    after 5 pokes at most 0.03 cm higher. Tool cm after 3 / 4 / 5 pokes, successes of 70: the particles 0.21 / 0.06 /
    0.03, 64 / 70 / 70; 1.0 0.20 / 0.05 / 0.03, 59 / 70 / 70; 0.5 0.18 / 0.06 / 0.04, 58 / 70 / 70. Why was not measured;
    a guess: the points 1-2 cm out are met by fewer lines, and averaging over them favours the lines every point meets,
    not those that tell the truth''s answer apart.'
- setting: PolicyConfig.design_horizon
  fields:
  - design_horizon
  - design_followers
  decision: 'off: 3 passed its first run''s rule but failed the confirmation on fresh seeds'
  record: '"design" with ``design_criterion = "d"``: > 0 plans for this many pokes in all (non-myopic): a candidate scores
    the rise in log det it reaches together with the best of the pokes still to come before the horizon, those chosen
    among the ``design_followers`` candidates of highest own gain at each pose (``design.followed_logdet``); with one
    linearised equation per poke, three pokes'' information is the volume their rows span, and the greedy choice of the
    single best poke is not the first of the best three. 0: each poke''s own gain (greedy). Tried, not adopted: 3, by
    a rule written before a run on fresh tuning seeds 2070-2109 (40 sets, wrench, random truth, active, 4 pokes, both
    arms at 728ef41, policy_tuning.jsonl line 50): >= 2 more task successes after 3 pokes and a mean not higher, after
    4 at most 1 success fewer and a mean at most 0.02 cm higher, the probe after 4 at most 0.03 cm higher, the update
    median at most 1.5x. Tool cm mean (median) after 3 / 4 pokes, successes of 40, probe cm after 4: greedy 0.24 (0.09)
    / 0.09, 33 / 39, 0.33; horizon 3 0.13 (0.09) / 0.04, 37 / 40, 0.36 (the probe 0.034 cm over). Confirmed on fresh seeds
    2110-2149 by the same rule (1a1a7ec, line 51): greedy 0.28 (0.14) / 0.07, 35 / 40, 0.28; horizon 3 0.20 (0.09) / 0.05,
    31 / 39, 0.37: fails. Over both runs the tool''s means fall (0.26 -> 0.16 cm after 3) but the successes after 3 do
    not (68 and 68 of 80), and the probe is worse in both (the design plans the tool''s information alone; the pokes it
    picks see the probe less).'
- setting: PolicyConfig.lookahead_at
  fields:
  - lookahead_at
  - lookahead_grid
  - lookahead_cone
  - lookahead_points
  decision: 'off: tried, failed the rule written before its run'
  record: '> 0: with exactly this many earlier pokes the candidates are scored by the look-ahead over the tool poses those
    pokes leave open (``lookahead.py``: a discrete Bayes over the curve of poses whose surface passes through every earlier
    contact, each line scored by the expected RMS lever-weighted distance it leaves), not by the objective; 0: off. Searched
    over a box of the prior''s half-widths (``design_prior_std`` x sqrt 3) about the estimate, on a grid of ``lookahead_grid``
    (m, m, rad), keeping contacts within ``lookahead_cone`` (rad) of the measured push and at most ``lookahead_points``
    poses; the depth''s noise as the design''s. Tried for the third poke, not adopted: by a rule written before a run
    on fresh tuning seeds 1510-1579 (wrench, random truth, active, 4 pokes, 1 filter seed; all arms at 6423b2d, policy_tuning.jsonl
    line 38): at least 3 more task successes after 3 pokes than the default, no more than 2 fewer after 4, a sum of tool
    means after 3 and 4 pokes at most 0.02 cm higher. Tool cm mean (median) after 3 / 4 pokes, successes of 70: the default
    0.33 (0.16) / 0.06, 53 / 70; ``lookahead_at`` 2 0.43 (0.13) / 0.05, 51 / 70; with ``novelty_after`` 3 (the look-ahead
    alone at the third poke) 0.54 (0.17) / 0.06, 47 / 68. The look-ahead changed the outcome after 3 pokes of 24 trials,
    11 to a success and 13 to a failure: it picks other lines than the design, not better ones, as the poke oracle found
    of the ranking''s first dozen (``multiscope diagnose poke_oracle``). Why was not measured; guesses: the curve is built on the
    estimated contacts, which after two pokes carry the probe''s 0.4 cm error, and its squared-distance loss favours telling
    far branches apart over settling the one the truth is on.'
- setting: PolicyConfig.design_criterion
  fields:
  - design_criterion
  decision: '"d" (reasoned: the A-optimal ranking is flat)'
  record: '"design": "a" (A-optimal) scores the reduction of the lever-weighted pose variance; one poke''s linearised
    information is far above the prior box''s, so every reasonable first poke scores nearly the whole prior variance and
    the ranking is flat. "d" (D-optimal) scores the gain in log det of the information, which keeps growing with the information:
    a contact far from the grasp (rotation seen with a long lever) or on a slanted face (x and z seen at once) scores
    higher'
- setting: PolicyConfig.design_outcome
  fields:
  - design_outcome
  decision: '"depth" with novelty_line_m 0.01, by a rule written before the run'
  record: '"design": what a poke''s outcome tells. "wrench": the frictionless outcome model above, the push''s wrench
    (its direction the inward normal) and the stop depth; "depth": the stop depth along the line alone. The estimator
    reads the wrench through a friction cone (MultiScopeConfig.mu 0.5: the normal anywhere within about 27 deg of the
    push), so the push''s direction, which "wrench" counts as a precise measure of the normal and so of the rotation,
    tells it next to nothing; what it uses of the tool is where the surface crosses the line (one equation per poke, the
    line of action placing the contact and the depth where along it). "depth" was adopted on tuning seeds 1000-1069 (wrench,
    random truth, 1 filter seed, policy_tuning.jsonl at c5679d4-dirty and 7d4d713), tool cm mean (median) / task success
    after 3, 4, 5 pokes: "wrench" 0.60 (0.26) / 34, 0.26 (0.04) / 59, 0.15 (0.03) / 65 of 70; "depth" 0.72 (0.32) / 38,
    0.35 (0.04) / 58, 0.22 (0.02) / 65 of 70, by a rule that counted successes only. With the polish''s starts built from
    the pokes (``RefineConfig.contact_starts``, which mends the trials locked 1-4 cm off) both were run again on the same
    70 trials (policy_tuning.jsonl at 1a33234), under a rule fixed before the "wrench" run that weighs both: the lower
    sum of the means after 3-5 pokes, if its successes after 3-5 pokes together are no fewer than the other''s less 2.
    "wrench" 0.26 (0.18) / 44, 0.08 (0.03) / 67, 0.06 (0.02) / 67 (sum 0.40, 178 successes); "depth" 0.38 (0.21) / 47,
    0.10 (0.03) / 65, 0.08 (0.02) / 67 (sum 0.56, 179): "wrench" adopted. Without the novelty ordering ("depth", seeds
    1000-1019, before the pokes'' starts) 0.38 cm / 55 % and 0.17 / 85 % after 3 and 5 pokes, against 0.29 / 75 % and
    0.05 / 100 % with it. "depth" adopted since, with ``novelty_line_m`` 0.01: "wrench" counts each poke''s normal as
    a second equation the estimator does not get, so the design thinks the rotation known after two pokes and seeks no
    lever (tuning seed 1003, the paper''s protocol: every later poke on the wrench head''s rim, the rotation about the
    jaw bottom left free). By a rule written before a run on fresh tuning seeds 1300-1369 (all three arms at 7c8f838,
    policy_tuning.jsonl line 35): at least 3 more task successes after 3-5 pokes together than the default, a sum of tool
    means after 3-5 pokes at most 0.02 cm higher, the probe''s mean after 5 pokes at most 0.03 cm higher; of two that
    pass, the more successes. Tool cm after 3 / 4 / 5 pokes (medians), successes of 70: "wrench" 0.27 / 0.04 / 0.04 (0.16
    / 0.03 / 0.02), 56 / 70 / 70, probe 0.31 cm; "depth" 0.21 / 0.03 / 0.03 (0.09 / 0.02 / 0.02), 62 / 70 / 70, probe
    0.30; "depth" with ``novelty_line_m`` 0.01 0.18 / 0.06 / 0.03 (0.09 / 0.04 / 0.02), 64 / 69 / 70, probe 0.28 (adopted:
    one success more than "depth" alone)'
- setting: PolicyConfig.novelty_bin
  fields:
  - novelty_bin
  - novelty_after
  decision: 0.5 from the third poke (novelty_after 2) adopted
  record: '> 0: candidates are ordered first by novelty, the largest cosine between their approach and an earlier poke''s
    measured push direction (``past_pushes``; scaled down away from its line, ``novelty_line_m``), in bins of this width,
    and by the objective''s score within a bin: the simulator planner''s ordering (panda_sim_bridge plan_action), on measured
    directions, so a wrong estimate cannot make the policy poke along one direction again. 0: the score alone. Tuned on
    sim seeds 1000-1019 (wrench, random truth, 1 filter seed; policy_tuning.jsonl), tool cm / task success after 3, 5,
    8 pokes: design alone 0.92 / 35 %, 0.72 / 60 %, 0.56 / 60 %; bin 0.1 1.01 / 30 %, 0.57 / 55 %, 0.51 / 80 %; bin 0.5
    0.95 / 25 %, 0.50 / 55 %, 0.46 / 80 %; bin 1.0 0.95 / 35 %, 0.60 / 65 %, 0.54 / 75 %; bin 0.5 from the third poke
    on (novelty_after 2, adopted) 0.67 / 25 %, 0.42 / 65 %, 0.37 / 85 %: the design''s own second poke is the better one
    (0.88 cm after two pokes against 1.20 with the novelty ordering).'
- setting: 'PolicyConfig (removed): ordering by the competing answers'
  fields: []
  decision: 'removed: tried, not adopted'
  record: 'Tried, not adopted (tuning seeds 1000-1019, wrench, 1 filter seed, on top of 7fbfa24; the code was removed):
    ordering candidates first by how well their outcome (stop depth, 2 mm, and normal, 0.3 rad or ignored) tells the competing
    answers apart (``polish/answers.py``, 32 prior-wide starts; the expected posterior variance of the tool pose over
    the answers), then by the design. For the third poke (answers after two): 0.58 cm / 45 % after 3 pokes against 0.59
    / 45 % (16 starts: 0.66 / 35 %); for the fourth (answers after three): 0.23 cm / 80 % after 4 against 0.19 / 85 %.
    After two pokes the answers lie on a continuum the starts sample sparsely; after three the found ones often miss the
    truth''s basin (``multiscope diagnose competing_answers``). And the search costs 9-39 s per update, far over the live budget.'
- setting: PolicyConfig.novelty_line_m
  fields:
  - novelty_line_m
  decision: 0.01 adopted with design_outcome "depth"
  record: '> 0: an earlier push counts as alike only near its line: its cosine is scaled by exp(-(d / novelty_line_m)^2),
    d the distance of the candidate''s point from the earlier push''s line of action (its estimated contact and measured
    direction, ``past_contacts_ee``); a push along the same direction a lever away is novel, since it tells the rotation
    about the earlier contacts. 0: the direction alone. Why: on tuning seed 1003 (the paper''s protocol, truth at the
    prior''s centre) every poke from the 3rd on went to the wrench head''s rim, whose contacts leave the rotation about
    the jaw bottom free; the estimate settled 3.5 mm and 2.7 deg off, while the design ("depth") scored the pokes on the
    handle (60 mm from the head) highest, but in the direction class of an earlier push on the head. 0.01 adopted with
    ``design_outcome = "depth"`` (the rule and run there)'
- setting: PolicyConfig.settle_pokes
  fields:
  - settle_pokes
  - settle_cost_per_poke
  - settle_m
  - settle_rad
  decision: 4 pokes, 4 mm, 3 deg by a rule written before the run
  record: '``settled``: stop once, after at least ``settle_pokes`` pokes (0: off), the polished estimate explains every
    poke (its cost per poke at most ``settle_cost_per_poke``) and the last poke moved it less than ``settle_m`` / ``settle_rad``:
    the particles'' spread is no guide (it ends far narrower than the error). Tuned by replaying the 20 ``active`` trials
    of sim seeds 1000-1019 (``multiscope diagnose tune_stop``, policy_tuning.jsonl at 1def581): 3 pokes, 0.6 per poke (the polish''s
    own retry bound), 2 mm, 1 deg stop after 5.30 pokes on average, 95 % task success, tool 0.19 cm (running all 8: 95
    %, 0.18 cm); 1 mm / 0.5 deg 5.60 pokes, the same success; the cost bound 0.3-1.0 changes nothing. The 4th poke still
    moves most estimates 2-8 mm, so no rule of this kind stops before the 5th in most trials; the cost per poke is 0.04-0.4
    after 2 pokes even 1.1-1.3 cm off. Replayed again after the polish kept to valid grasps with prior-wide starts (the
    same 20 trials, policy_tuning.jsonl at f908ae9): 2 mm / 1 deg 5.30 pokes, 95 %; 3 mm / 2 deg 4.80 pokes, 90 %, tool
    0.18 cm; 2 mm / 2 deg 4.95, 90 %; 3 mm / 1 deg 5.10, 95 %; 5 mm / 2 deg 4.35, 75 %. Replayed a third time at 57844a7
    (the same 20 trials, the polish''s accept bound and child generator): 2 mm / 1 deg 5.30 pokes, 95 %; 3 mm / 2 deg
    4.75, 90 %, tool 0.21 cm; 3 mm / 3 deg 4.55, 90 %; 4 mm / 2 deg 4.40, 80 %. 3 mm / 2 deg adopted: the fewest pokes
    that kept 9 of 10 in both replays that included the prior-wide starts, against the target of fewer than 5 pokes at
    9 of 10 (the benchmark judges it on its own seeds). Replayed on the 70 ``active`` trials of seeds 1000-1069 at de0b0aa
    (the pokes'' own polish starts; policy_tuning.jsonl line 27): from the 3rd poke, 3.89 pokes, 90 %, 0.11 cm; from the
    4th, 4.36 pokes, 94 %, 0.06 cm (2 of 70 not settled by the 5th). 1-3 mm, 1-2 deg and 0.15-0.6 per poke gave 90-91
    % from the 3rd, 94 % from the 4th. ``settle_pokes`` 4 adopted by a rule written before the replay: the fewest pokes
    among rules at >= 93 % and <= 4.5 pokes (the benchmark''s 30 trials are noisy around the 90 % target; the 3rd poke''s
    estimate still misses in 1 trial of 10, see ``contact_starts``). The same rule on the ``active`` trials of seeds 1070-1139
    with the probe''s lead (``probe_tilts``, at 76811f1): from the 3rd poke 2 mm / 2 deg 3.77 pokes, 94 %, 0.12 cm, and
    3 mm / 1 deg the same but 0.13 cm; 3 mm / 2 deg 3.61, 91 %; from the 4th 3 mm / 2 deg 4.19, 99 %, 0.07 cm; the cost
    bound changed nothing. 3, 2 mm, 2 deg adopted; the policy benchmark then gave ``auto`` 3.77 pokes at 80 %. Chosen
    again by a rule written before a run on fresh seeds 1140-1209 (a332c3c): the fewest pokes at >= 95 % pooled over the
    three runs with the lead (210 trials: cf06870, 76811f1 and a332c3c; ``multiscope diagnose tune_stop --run 28 29 30``), the
    margin for a 90 % target judged on 30 trials. From the 3rd poke 2 mm / 2 deg: 3.85 pokes, 91.9 % (90.0 % on the fresh
    run); from the 4th every threshold of 2-4 mm and 2-3 deg kept 98.1 % (97.1 % on the fresh run), 4 mm / 3 deg the fewest,
    4.15 pokes.'
- setting: PolicyConfig.probe_tilts
  fields:
  - probe_tilts
  decision: +-30 deg adopted; wider turns failed the rule written before their run
  record: 'which point of the probe''s rounded tip leads the next poke (``probe_touch.next_lead``): the first touch turned
    by the one of these (rad, about the probe EE''s y) farthest from the earlier touches, the first on a tie; (): no preference,
    the tip''s end. Parallel probe lines leave where the tip lies along them free (``probe_touch``). On tuning seeds 1000-1069
    (policy_tuning.jsonl at cf06870, ``active``, 5 pokes) 0, +30, -30 deg gave tool cm 0.28 / 0.07 / 0.05 after 3 / 4
    / 5 pokes and 50 / 69 / 69 task successes of 70, against 0.24 / 0.07 / 0.05 and 47 / 66 / 67 without (de0b0aa): the
    rule written before that run asked for a lower sum of means too, and one trial (1034, 2.9 cm after 3) lifted it. A
    second rule, written before a run on fresh tuning seeds 1070-1139 (both arms at 76811f1), asked for 3 more successes
    after 3-5 pokes and a sum of means at most 0.02 cm higher: 0.22 / 0.08 / 0.06 cm and 60 / 69 / 69 against 0.24 / 0.07
    / 0.06 and 49 / 68 / 69 (medians 0.13 / 0.04 / 0.03 against 0.18 / 0.03 / 0.01: the turned touches'' fit is a little
    coarser once the tool is found). Adopted. Wider turns tried, not adopted, by a rule written before a run on fresh
    seeds 1950-1989 (40 sets, 4 pokes, policy_tuning.jsonl line 47): 2 more successes after 3 pokes, the means after 3
    and 4 not higher (0.02 cm), the probe''s after 4 at most 0.03 cm higher. Tool cm / successes of 40 after 3 and 4 pokes:
    30 deg 0.19 / 36, 0.06 / 40 (probe 0.39 cm); 45 deg 0.37 / 32, 0.10 / 39; 60 deg 0.20 / 34, 0.06 / 40 (probe 0.49
    cm).'
- setting: PolicyConfig.at_estimate
  fields:
  - at_estimate
  decision: adopted by a rule written before the run
  record: 'True: the ranking reads the filter''s particles moved rigidly onto the reported estimate where the polish was
    applied (``ranking_belief``); False: the particles as the filter left them. The filter''s particles are not moved
    by the polish, and their mean may lie in another answer: on tuning seed 1204 (``active``, 5 pokes) the polish found
    the rotation to 0.01 deg after the 2nd poke while the particles'' mean stayed 47-73 deg off through the 5th, so every
    line ranked after the 2nd poke was built on the wrong pose; the cell''s sweeps missed and it poked the handle''s flank
    by the grasp three times, leaving the estimate 2.8 mm off. On tuning seeds 1000-1011 the particles'' mean lay 0.1-18
    mm and up to 7 deg from the polished estimate after 2-5 pokes. Adopted by a rule written before a run on fresh tuning
    seeds 1210-1279 (both arms at e02f8a7, policy_tuning.jsonl line 33, ``tune_stop.py --run 32``): at least 3 more task
    successes after 3-5 pokes together, and a sum of tool means after 3-5 pokes at most 0.02 cm higher. Tool cm after
    3 / 4 / 5 pokes 0.28 / 0.08 / 0.03 (medians 0.12 / 0.03 / 0.02) and 57 / 68 / 70 successes of 70, against 0.38 / 0.08
    / 0.03 (0.15 / 0.03 / 0.02) and 51 / 68 / 70.'
- setting: PokeDetector (a retract ends a contact)
  fields: []
  decision: 'adopted: a contact still for min_contact_s that then moves ends guard_s before the motion'
  record: 'not a tuned number but a rule, changed on a measured failure at the cell fidelity (issue 49). With the
    Franka wrench model alone (``--fidelity wrench_sensing``), random-truth wrench run of sim seed 1001 (spread
    policy): 4 of 5 pokes detected; the first was rejected as ``moved_during_contact`` after 511 samples, since the
    estimate shifts as soon as the probe arm retracts (the moving-friction offset) and the zeroed force stayed above
    release_force. With the rule: 5 of 5, the first ending at 2.492 s (contact 2.0-2.5 s). Ideal runs are bit-identical
    (sim seed 0, 5 pokes; random truth 1003, 4 pokes).'
- setting: WrenchSensing.gain_error (simulated cell)
  fields: []
  decision: 'off (0) in cell; per joint torque sensor, through the Jacobian, kept as a parameter'
  record: 'a modelling choice of the simulated cell, measured on sim seeds 1001 and 1002 (random truth, wrench, active
    policy, 5 pokes, ``--fidelity wrench_sensing``). A 6x6 gain error of 4 % per entry (forces leaking into torques
    with a one-metre lever): tool 1.48 cm, -13 deg (1001). The same offsets without a gain error: 0.003 and 0.004 cm.
    Per joint torque sensor, mapped to the wrist through the Jacobian (``pinv(J^T) D J^T``), at 4 %: 0.61 cm (1001),
    2.0 cm and -42 deg (1002); at 2 %: 3.09 cm (1002). The estimator''s offset model (``sensor.relative_offset``, the
    paper''s Sec. V-C) scales a torque''s error with the torque, while a torque-based estimate''s error is a force
    times the arm''s levers: until the estimator models that, the cell leaves the gain error at 0 (the issue''s wrench
    model: noise, a configuration- and motion-dependent bias, the low-pass).'
