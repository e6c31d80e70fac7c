"""The next-poke policy's settings (``PolicyConfig``, SI units) and the wrench noise it assumes before any poke.

Read by the ranking (``ranking``), the outcome model (``outcomes``), the design (``design``) and the stopping
rule (``stopping``). Each tuned default's comment says how it was chosen and by which run: the tuning runs (sim
seeds >= 1000 only, never the benchmark's) are in ``benchmarks/results/policy_tuning.jsonl``.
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
    """Candidate generation, tracing and scoring settings (SI units)."""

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
    # candidates that miss the tool for more of the particles are not proposed. 0.3 (with the D-optimal design
    # averaged over the particles, below): lines onto the tool's far end, which a wide belief often misses, are
    # proposed; the design's expectation counts a miss as no gain, and the cell tries the next line where one misses
    min_hit_fraction: float = 0.3
    hit_tolerance_m: float = 2e-4
    min_incidence_cos: float = 0.7  # a contact more oblique than 45 deg is a slide along an edge, not a poke
    max_steps: int = 96
    # "design" (default): sequential A-optimal design on the linearised outcome model (the earlier pokes' Fisher
    # information, not the particles' spread); "pose": the expected reduction of the lever-weighted pose variance
    # read from the particles' spread; "information": the information of the whole outcome. On tuning seeds
    # 1000-1009 (wrench, random truth, 5 pokes, 38c1e19) "design" gave 0.55 cm and 6/10 task successes, "pose"
    # 0.65 cm and 5/10 (policy_tuning.jsonl); before that (6c87b19) "pose" 3/10 and 0.75 cm, "information" 1/10.
    objective: str = "design"
    # the objective of the first poke (no earlier poke yet; "": ``objective``). The design linearises the outcome at
    # the mean of the prior's particles, which spread +-3 cm and +-45 deg, and its first poke is the worst of the
    # three policies' (tuning: 1.30-1.64 cm after it against the planner's 1.01-1.08). Tried, not adopted (sim seeds
    # 1000-1009, 1 filter seed, policy_tuning.jsonl at c96bf9d): "pose" and "information" chose alike, 1.71 cm after
    # the first poke against the design's 1.66, 0.85 / 0.69 cm after 3 / 5 against 0.80 / 0.40
    first_objective: str = ""
    # "design": the outcome's Jacobian by central differences of these steps (m, m, rad), and the prior box's
    # standard deviations (uniform 3 cm, 3 cm, 45 deg half-widths: MultiScopeConfig.prior_tool)
    design_step: tuple[float, float, float] = (5e-4, 5e-4, float(np.deg2rad(0.5)))
    design_prior_std: tuple[float, float, float] = (0.0173, 0.0173, 0.453)
    # "design": > 0 scores a candidate by its gain averaged over this many of the highest-weighted particles (each
    # with the earlier pokes' lines rebuilt at its pose, a line that misses it gaining nothing there): the Bayesian
    # design, the expectation over the belief instead of the value at its mean; 0: at the mean
    # Adopted with ``design_criterion = "d"`` and ``min_hit_fraction = 0.3`` (the cell sweeping a missed line from
    # the third poke, panda_sim_bridge LINE_SWEEP_M): on sim seeds 1000-1019 (wrench, random truth, 1 filter seed,
    # policy_tuning.jsonl at 5f664ec) tool cm after 1..5 pokes 1.34 1.05 0.69 0.45 0.24, task success 5 20 45 80
    # 95 %, against 1.16 1.44 0.90 0.62 0.26 and 0 5 20 60 70 % with the A-optimal design at the mean (0.8 hit
    # fraction; policy_tuning.jsonl at 7a64c7e and 47422ef); without the sweep 1.35 1.05 0.67 0.43 0.41 (two of
    # the 20 trials locked 3-4 cm off, their later pokes all on the handle's flanks), 5 20 50 85 90 %
    design_particles: int = 40
    # "design", once an earlier poke exists: > 0 averages the gain over ``laplace_points`` (the mean and +- this
    # many standard deviations along each axis of the linearised posterior of the prior box and the earlier pokes)
    # instead of the particles; 0: the particles (``design_particles``). Tried, not adopted: the third poke's choice
    # is what fails 3-poke trials (``scripts/poke_oracle.py``: the best of the ranking's first 12 candidates gave
    # task success in all 16 tuning trials tried), and the particles end far narrower than the error. By a rule
    # written before a run on fresh tuning seeds 1370-1439 (all three arms at eca47cc, policy_tuning.jsonl line 36):
    # at least 3 more task successes after 3-5 pokes together than the default, a sum of tool means after 3-5 pokes
    # at most 0.02 cm higher, the probe's mean after 5 pokes at most 0.03 cm higher. Tool cm after 3 / 4 / 5 pokes,
    # successes of 70: the particles 0.21 / 0.06 / 0.03, 64 / 70 / 70; 1.0 0.20 / 0.05 / 0.03, 59 / 70 / 70; 0.5
    # 0.18 / 0.06 / 0.04, 58 / 70 / 70. Why was not measured; a guess: the points 1-2 cm out are met by fewer lines,
    # and averaging over them favours the lines every point meets, not those that tell the truth's answer apart.
    design_laplace: float = 0.0
    # "design" with ``design_criterion = "d"``: > 0 plans for this many pokes in all (non-myopic): a candidate scores
    # the rise in log det it reaches together with the best of the pokes still to come before the horizon, those
    # chosen among the ``design_followers`` candidates of highest own gain at each pose (``design.followed_logdet``);
    # with one linearised equation per poke, three pokes' information is the volume their rows span, and the greedy
    # choice of the single best poke is not the first of the best three. 0: each poke's own gain (greedy).
    # Tried, not adopted: 3, by a rule written before a run on fresh tuning seeds 2070-2109 (40 sets, wrench, random
    # truth, active, 4 pokes, both arms at 728ef41, policy_tuning.jsonl line 50): >= 2 more task successes after 3
    # pokes and a mean not higher, after 4 at most 1 success fewer and a mean at most 0.02 cm higher, the probe after
    # 4 at most 0.03 cm higher, the update median at most 1.5x. Tool cm mean (median) after 3 / 4 pokes, successes
    # of 40, probe cm after 4: greedy 0.24 (0.09) / 0.09, 33 / 39, 0.33; horizon 3 0.13 (0.09) / 0.04, 37 / 40, 0.36
    # (the probe 0.034 cm over). Confirmed on fresh seeds 2110-2149 by the same rule (1a1a7ec, line 51): greedy 0.28
    # (0.14) / 0.07, 35 / 40, 0.28; horizon 3 0.20 (0.09) / 0.05, 31 / 39, 0.37: fails. Over both runs the tool's
    # means fall (0.26 -> 0.16 cm after 3) but the successes after 3 do not (68 and 68 of 80), and the probe is worse
    # in both (the design plans the tool's information alone; the pokes it picks see the probe less).
    design_horizon: int = 0
    design_followers: int = 12
    # > 0: with exactly this many earlier pokes the candidates are scored by the look-ahead over the tool poses those
    # pokes leave open (``lookahead.py``: a discrete Bayes over the curve of poses whose surface passes through
    # every earlier contact, each line scored by the expected RMS lever-weighted distance it leaves), not by the
    # objective; 0: off. Searched over a box of the prior's half-widths (``design_prior_std`` x sqrt 3) about the
    # estimate, on a grid of ``lookahead_grid`` (m, m, rad), keeping contacts within ``lookahead_cone`` (rad) of the
    # measured push and at most ``lookahead_points`` poses; the depth's noise as the design's. Tried for the third
    # poke, not adopted: by a rule written before a run on fresh tuning seeds 1510-1579 (wrench, random truth,
    # active, 4 pokes, 1 filter seed; all arms at 6423b2d, policy_tuning.jsonl line 38): at least 3 more task
    # successes after 3 pokes than the default, no more than 2 fewer after 4, a sum of tool means after 3 and 4 pokes
    # at most 0.02 cm higher. Tool cm mean (median) after 3 / 4 pokes, successes of 70: the default 0.33 (0.16) /
    # 0.06, 53 / 70; ``lookahead_at`` 2 0.43 (0.13) / 0.05, 51 / 70; with ``novelty_after`` 3 (the look-ahead
    # alone at the third poke) 0.54 (0.17) / 0.06, 47 / 68. The look-ahead changed the outcome after 3 pokes of 24
    # trials, 11 to a success and 13 to a failure: it picks other lines than the design, not better ones, as the
    # poke oracle found of the ranking's first dozen (``scripts/poke_oracle.py``). Why was not measured; guesses: the
    # curve is built on the estimated contacts, which after two pokes carry the probe's 0.4 cm error, and its
    # squared-distance loss favours telling far branches apart over settling the one the truth is on.
    lookahead_at: int = 0
    lookahead_grid: tuple[float, float, float] = (0.002, 0.002, float(np.deg2rad(3.0)))
    lookahead_cone: float = float(np.deg2rad(35.0))
    lookahead_points: int = 60
    # "design": "a" (A-optimal) scores the reduction of the lever-weighted pose variance; one poke's linearised
    # information is far above the prior box's, so every reasonable first poke scores nearly the whole prior
    # variance and the ranking is flat. "d" (D-optimal) scores the gain in log det of the information, which keeps
    # growing with the information: a contact far from the grasp (rotation seen with a long lever) or on a slanted
    # face (x and z seen at once) scores higher
    design_criterion: str = "d"
    # "design": what a poke's outcome tells. "wrench": the frictionless outcome model above, the push's wrench (its
    # direction the inward normal) and the stop depth; "depth": the stop depth along the line alone. The estimator
    # reads the wrench through a friction cone (MultiScopeConfig.mu 0.5: the normal anywhere within about 27 deg of
    # the push), so the push's direction, which "wrench" counts as a precise measure of the normal and so of the
    # rotation, tells it next to nothing; what it uses of the tool is where the surface crosses the line (one
    # equation per poke, the line of action placing the contact and the depth where along it). "depth" was adopted
    # on tuning seeds 1000-1069 (wrench, random truth, 1 filter seed, policy_tuning.jsonl at c5679d4-dirty and
    # 7d4d713), tool cm mean (median) / task success after 3, 4, 5 pokes: "wrench" 0.60 (0.26) / 34, 0.26 (0.04) / 59,
    # 0.15 (0.03) / 65 of 70; "depth" 0.72 (0.32) / 38, 0.35 (0.04) / 58, 0.22 (0.02) / 65 of 70, by a rule that
    # counted successes only. With the polish's starts built from the pokes (``RefineConfig.contact_starts``, which
    # mends the trials locked 1-4 cm off) both were run again on the same 70 trials (policy_tuning.jsonl at 1a33234),
    # under a rule fixed before the "wrench" run that weighs both: the lower sum of the means after 3-5 pokes, if its
    # successes after 3-5 pokes together are no fewer than the other's less 2. "wrench" 0.26 (0.18) / 44, 0.08
    # (0.03) / 67, 0.06 (0.02) / 67 (sum 0.40, 178 successes); "depth" 0.38 (0.21) / 47, 0.10 (0.03) / 65, 0.08
    # (0.02) / 67 (sum 0.56, 179): "wrench" adopted. Without the novelty ordering ("depth", seeds 1000-1019, before
    # the pokes' starts) 0.38 cm / 55 % and 0.17 / 85 % after 3 and 5 pokes, against 0.29 / 75 % and 0.05 / 100 %
    # with it. "depth" adopted since, with ``novelty_line_m`` 0.01: "wrench" counts each poke's normal as a second
    # equation the estimator does not get, so the design thinks the rotation known after two pokes and seeks no
    # lever (tuning seed 1003, the paper's protocol: every later poke on the wrench head's rim, the rotation about
    # the jaw bottom left free). By a rule written before a run on fresh tuning seeds 1300-1369 (all three arms at
    # 7c8f838, policy_tuning.jsonl line 35): at least 3 more task successes after 3-5 pokes together than the
    # default, a sum of tool means after 3-5 pokes at most 0.02 cm higher, the probe's mean after 5 pokes at most
    # 0.03 cm higher; of two that pass, the more successes. Tool cm after 3 / 4 / 5 pokes (medians), successes of 70:
    # "wrench" 0.27 / 0.04 / 0.04 (0.16 / 0.03 / 0.02), 56 / 70 / 70, probe 0.31 cm; "depth" 0.21 / 0.03 / 0.03
    # (0.09 / 0.02 / 0.02), 62 / 70 / 70, probe 0.30; "depth" with ``novelty_line_m`` 0.01 0.18 / 0.06 / 0.03 (0.09 /
    # 0.04 / 0.02), 64 / 69 / 70, probe 0.28 (adopted: one success more than "depth" alone)
    design_outcome: str = "depth"
    lever_m: float = 0.1  # "pose": a rotation error counts as the displacement it causes this far from the grasp
    # > 0: candidates are ordered first by novelty, the largest cosine between their approach and an earlier poke's
    # measured push direction (``past_pushes``; scaled down away from its line, ``novelty_line_m``), in bins of this
    # width, and by the objective's score within a bin:
    # the simulator planner's ordering (panda_sim_bridge plan_action), on measured directions, so a wrong estimate
    # cannot make the policy poke along one direction again. 0: the score alone. Tuned on sim seeds 1000-1019
    # (wrench, random truth, 1 filter seed; policy_tuning.jsonl), tool cm / task success after 3, 5, 8 pokes:
    # design alone 0.92 / 35 %, 0.72 / 60 %, 0.56 / 60 %; bin 0.1 1.01 / 30 %, 0.57 / 55 %, 0.51 / 80 %; bin 0.5
    # 0.95 / 25 %, 0.50 / 55 %, 0.46 / 80 %; bin 1.0 0.95 / 35 %, 0.60 / 65 %, 0.54 / 75 %; bin 0.5 from the third
    # poke on (novelty_after 2, adopted) 0.67 / 25 %, 0.42 / 65 %, 0.37 / 85 %: the design's own second poke is the
    # better one (0.88 cm after two pokes against 1.20 with the novelty ordering).
    novelty_bin: float = 0.5
    novelty_after: int = 2  # ... once at least this many earlier pokes were made (before: the score alone)
    # Tried, not adopted (tuning seeds 1000-1019, wrench, 1 filter seed, on top of 7fbfa24; the code was removed):
    # ordering candidates first by how well their outcome (stop depth, 2 mm, and normal, 0.3 rad or ignored) tells
    # the competing answers apart (``polish/answers.py``, 32 prior-wide starts; the expected posterior variance of the
    # tool pose over the answers), then by the design. For the third poke (answers after two): 0.58 cm / 45 % after
    # 3 pokes against 0.59 / 45 % (16 starts: 0.66 / 35 %); for the fourth (answers after three): 0.23 cm / 80 %
    # after 4 against 0.19 / 85 %. After two pokes the answers lie on a continuum the starts sample sparsely; after
    # three the found ones often miss the truth's basin (``scripts/competing_answers.py``). And the search costs
    # 9-39 s per update, far over the live budget.
    # True: a push against an earlier one counts as alike (|cosine|: the same axis), so after pushes from both sides
    # along one axis the next goes across it; False: the cosine (the opposite direction is the most novel)
    novelty_axis: bool = False
    # > 0: an earlier push counts as alike only near its line: its cosine is scaled by exp(-(d / novelty_line_m)^2),
    # d the distance of the candidate's point from the earlier push's line of action (its estimated contact and
    # measured direction, ``past_contacts_ee``); a push along the same direction a lever away is novel, since it
    # tells the rotation about the earlier contacts. 0: the direction alone. Why: on tuning seed 1003 (the paper's
    # protocol, truth at the prior's centre) every poke from the 3rd on went to the wrench head's rim, whose
    # contacts leave the rotation about the jaw bottom free; the estimate settled 3.5 mm and 2.7 deg off, while the
    # design ("depth") scored the pokes on the handle (60 mm from the head) highest, but in the direction class of
    # an earlier push on the head. 0.01 adopted with ``design_outcome = "depth"`` (the rule and run there)
    novelty_line_m: float = 0.01
    stop_information: float = 0.25  # nats: below it, another poke is not expected to help
    # ``settled``: stop once, after at least ``settle_pokes`` pokes (0: off), the polished estimate explains every
    # poke (its cost per poke at most ``settle_cost_per_poke``) and the last poke moved it less than
    # ``settle_m`` / ``settle_rad``: the particles' spread is no guide (it ends far narrower than the error).
    # Tuned by replaying the 20 ``active`` trials of sim seeds 1000-1019 (``scripts/tune_stop.py``, policy_tuning.jsonl
    # at 1def581): 3 pokes, 0.6 per poke (the polish's own retry bound), 2 mm, 1 deg stop after 5.30 pokes on
    # average, 95 % task success, tool 0.19 cm (running all 8: 95 %, 0.18 cm); 1 mm / 0.5 deg 5.60 pokes, the same
    # success; the cost bound 0.3-1.0 changes nothing. The 4th poke still moves most estimates 2-8 mm, so no rule
    # of this kind stops before the 5th in most trials; the cost per poke is 0.04-0.4 after 2 pokes even 1.1-1.3 cm off.
    # Replayed again after the polish kept to valid grasps with prior-wide starts (the same 20 trials,
    # policy_tuning.jsonl at f908ae9): 2 mm / 1 deg 5.30 pokes, 95 %; 3 mm / 2 deg 4.80 pokes, 90 %, tool 0.18 cm;
    # 2 mm / 2 deg 4.95, 90 %; 3 mm / 1 deg 5.10, 95 %; 5 mm / 2 deg 4.35, 75 %. Replayed a third time at 57844a7
    # (the same 20 trials, the polish's accept bound and child generator): 2 mm / 1 deg 5.30 pokes, 95 %; 3 mm / 2 deg
    # 4.75, 90 %, tool 0.21 cm; 3 mm / 3 deg 4.55, 90 %; 4 mm / 2 deg 4.40, 80 %. 3 mm / 2 deg adopted: the fewest
    # pokes that kept 9 of 10 in both replays that included the prior-wide starts, against the target of fewer than
    # 5 pokes at 9 of 10 (the benchmark judges it on its own seeds). Replayed on the 70 ``active`` trials of seeds
    # 1000-1069 at de0b0aa (the pokes' own polish starts; policy_tuning.jsonl line 27): from the 3rd poke, 3.89 pokes,
    # 90 %, 0.11 cm; from the 4th, 4.36 pokes, 94 %, 0.06 cm (2 of 70 not settled by the 5th). 1-3 mm, 1-2 deg and
    # 0.15-0.6 per poke gave 90-91 % from the 3rd, 94 % from the 4th. ``settle_pokes`` 4 adopted by a rule written
    # before the replay: the fewest pokes among rules at >= 93 % and <= 4.5 pokes (the benchmark's 30 trials are noisy
    # around the 90 % target; the 3rd poke's estimate still misses in 1 trial of 10, see ``contact_starts``).
    # The same rule on the ``active`` trials of seeds 1070-1139 with the probe's lead (``probe_tilts``, at 76811f1):
    # from the 3rd poke 2 mm / 2 deg 3.77 pokes, 94 %, 0.12 cm, and 3 mm / 1 deg the same but 0.13 cm; 3 mm / 2 deg
    # 3.61, 91 %; from the 4th 3 mm / 2 deg 4.19, 99 %, 0.07 cm; the cost bound changed nothing. 3, 2 mm, 2 deg adopted;
    # the policy benchmark then gave ``auto`` 3.77 pokes at 80 %. Chosen again by a rule written before a run on fresh
    # seeds 1140-1209 (a332c3c): the fewest pokes at >= 95 % pooled over the three runs with the lead (210 trials:
    # cf06870, 76811f1 and a332c3c; ``scripts/tune_stop.py --run 28 29 30``), the margin for a 90 % target judged on
    # 30 trials. From the 3rd poke 2 mm / 2 deg: 3.85 pokes, 91.9 % (90.0 % on the fresh run); from the 4th every
    # threshold of 2-4 mm and 2-3 deg kept 98.1 % (97.1 % on the fresh run), 4 mm / 3 deg the fewest, 4.15 pokes.
    settle_pokes: int = 4
    settle_cost_per_poke: float = 0.6
    settle_m: float = 4e-3
    settle_rad: float = float(np.deg2rad(3.0))
    # which point of the probe's rounded tip leads the next poke (``probe_touch.next_lead``): the first touch turned
    # by the one of these (rad, about the probe EE's y) farthest from the earlier touches, the first on a tie; ():
    # no preference, the tip's end. Parallel probe lines leave where the tip lies along them free (``probe_touch``).
    # On tuning seeds 1000-1069 (policy_tuning.jsonl at cf06870, ``active``, 5 pokes) 0, +30, -30 deg gave tool cm
    # 0.28 / 0.07 / 0.05 after 3 / 4 / 5 pokes and 50 / 69 / 69 task successes of 70, against 0.24 / 0.07 / 0.05 and
    # 47 / 66 / 67 without (de0b0aa): the rule written before that run asked for a lower sum of means too, and one
    # trial (1034, 2.9 cm after 3) lifted it. A second rule, written before a run on fresh tuning seeds 1070-1139
    # (both arms at 76811f1), asked for 3 more successes after 3-5 pokes and a sum of means at most 0.02 cm higher:
    # 0.22 / 0.08 / 0.06 cm and 60 / 69 / 69 against 0.24 / 0.07 / 0.06 and 49 / 68 / 69 (medians 0.13 / 0.04 / 0.03
    # against 0.18 / 0.03 / 0.01: the turned touches' fit is a little coarser once the tool is found). Adopted.
    # Wider turns tried, not adopted, by a rule written before a run on fresh seeds 1950-1989 (40 sets, 4 pokes,
    # policy_tuning.jsonl line 47): 2 more successes after 3 pokes, the means after 3 and 4 not higher (0.02 cm),
    # the probe's after 4 at most 0.03 cm higher. Tool cm / successes of 40 after 3 and 4 pokes: 30 deg 0.19 / 36,
    # 0.06 / 40 (probe 0.39 cm); 45 deg 0.37 / 32, 0.10 / 39; 60 deg 0.20 / 34, 0.06 / 40 (probe 0.49 cm).
    probe_tilts: tuple[float, ...] = tilt_candidates(float(np.deg2rad(30.0)))
    # True: the ranking reads the filter's particles moved rigidly onto the reported estimate where the polish was
    # applied (``ranking_belief``); False: the particles as the filter left them. The filter's particles are not
    # moved by the polish, and their mean may lie in another answer: on tuning seed 1204 (``active``, 5 pokes) the
    # polish found the rotation to 0.01 deg after the 2nd poke while the particles' mean stayed 47-73 deg off
    # through the 5th, so every line ranked after the 2nd poke was built on the wrong pose; the cell's sweeps missed
    # and it poked the handle's flank by the grasp three times, leaving the estimate 2.8 mm off. On tuning seeds
    # 1000-1011 the particles' mean lay 0.1-18 mm and up to 7 deg from the polished estimate after 2-5 pokes.
    # Adopted by a rule written before a run on fresh tuning seeds 1210-1279 (both arms at e02f8a7,
    # policy_tuning.jsonl line 33, ``tune_stop.py --run 32``): at least 3 more task successes after 3-5 pokes
    # together, and a sum of tool means after 3-5 pokes at most 0.02 cm higher. Tool cm after 3 / 4 / 5 pokes
    # 0.28 / 0.08 / 0.03 (medians 0.12 / 0.03 / 0.02) and 57 / 68 / 70 successes of 70, against 0.38 / 0.08 / 0.03
    # (0.15 / 0.03 / 0.02) and 51 / 68 / 70.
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
