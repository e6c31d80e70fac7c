"""Active next-poke selection: rank candidate pokes by how much their outcome differs across the particle set.

A candidate is a line in the tool arm's EE frame: the probe moves along ``approach_ee`` through ``point_ee`` (where
the current mean estimate puts the tool's surface) until it touches, as a real cell would execute it. For each tool
particle the line is sphere-traced against the tool's SDF in that particle's pose (``SdfGrid``, vectorised over all
candidates and particles); the first hit predicts the outcome the estimator would measure:

- the tool arm's wrench (core convention, environment on tool): a frictionless push of ``force`` N along the inward
  normal at the hit, and its torque about the EE origin;
- the depth along the line at which the probe stops (the probe arm's kinematics measure it).

The estimator reads a wrench through a friction cone, so of the tool a poke tells it where the surface crosses the
line, not the normal there: the design counts the depth alone (``design_outcome = "depth"``, the default);
``"wrench"`` counts the frictionless wrench too, as if the push measured the normal (see the field's comment for
the tuning that chose between them).

A contact more oblique than ``min_incidence_cos`` counts as a miss: the probe would slide off an edge, and such
outcomes jump between particles (a Gaussian measure of their spread would overrate them).

Candidates are ranked by the expected reduction of the tool pose's variance (linear-Gaussian, rotation weighted by
``lever_m``: what the task needs; ``objective = "pose"``) or by the expected information of the whole outcome.
Both read the particles' spread, which after a few pokes is far narrower than the error (the filter's particle
set ends 0.6-0.8 mm wide with errors 4-10 times that), so they stop seeing what is still unknown. ``objective =
"design"`` does not read the spread: it is sequential optimal design on the linearised outcome model. The Fisher
information of the prior box plus that of every earlier poke (its line rebuilt from the estimated contact,
``past_lines``) is what is known; a candidate scores the gain its own Fisher information would bring (D-optimal:
in log det of the information; A-optimal: in the lever-weighted pose variance), so the next poke goes where the
earlier ones saw least. The gain is the expectation over the particles (each linearised at its own pose, a line
that misses it gaining nothing there: Bayesian design), not its value at the mean, which after 0-1 pokes lies
1-3 cm from most particles; one linearised poke tells far more than the prior box, so the A-optimal gain of
nearly every first poke is the whole prior variance, where the D-optimal one still ranks.
The expected information of a candidate (reported either way, and what the stopping rule reads) is the Gaussian
mutual information between the particle (drawn with its
weight) and the noisy outcome, ``0.5 log det(I + R^-1 Sigma_y)``, with ``Sigma_y`` the weighted covariance of the
predicted outcomes and ``R`` the measurement noise (Sigma_m of the last poke plus the filter's floor, and
``depth_sigma_m``), times the weighted fraction of particles for which the line meets the tool at all (a poke that
may miss costs a poke). Candidates where the particles disagree most (the modes the diagnosis calls ambiguous)
score highest; a direction every particle predicts alike scores zero. Deterministic: no randomness at all.

Written by hand rather than taken from a library: the ray casts are sphere tracing on the estimator's own SDF grid
(the one home of the tool geometry here), and the information is one log-determinant per candidate.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.lookahead import ambiguity, explaining_curve
from multiscope_estimator.core.multiscope import ActionResult
from multiscope_estimator.core.objects import ObjectModel, tip_point
from multiscope_estimator.core.probe_touch import tilt_candidates
from multiscope_estimator.core.se3 import cross, moved_onto, se2_to_matrix, weighted_se2_mean, wrap_angle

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
    # > 0: with exactly this many earlier pokes the candidates are scored by the look-ahead over the tool poses those
    # pokes leave open (``core/lookahead.py``: a discrete Bayes over the curve of poses whose surface passes through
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
    # the competing answers apart (``core/answers.py``, 32 prior-wide starts; the expected posterior variance of the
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
        if self.design_particles < 0:
            raise ValueError("design_particles >= 0 required (0: the design at the mean)")
        if any(abs(t) > np.deg2rad(60.0) for t in self.probe_tilts):
            raise ValueError("probe_tilts within +-60 deg of the probe's axis (the rounded tip, not its flank)")
        if self.novelty_line_m < 0:
            raise ValueError("novelty_line_m >= 0 required (0: the push's direction alone)")
        if not 0 <= self.novelty_bin <= 2 or self.novelty_after < 1:
            raise ValueError("novelty_bin in [0, 2] (a cosine bin width; 0: off) and novelty_after >= 1 required")


@dataclass(frozen=True)
class Ranking:
    """Candidates (K) best first, and whether to stop.

    Points and approach directions in the tool arm's EE frame (m, unit), expected information (nats), the weighted
    fraction of particles the line meets, the stopping decision with its one-line reason, and the objective's score.
    """

    points_ee: Array
    approaches_ee: Array
    information: Array
    hit_fraction: Array
    stop: bool
    reason: str
    score: Array  # what the objective ranks by: ``information`` (nats) or a pose variance reduction (m^2)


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


def trace(tool: ObjectModel, origins: Array, directions: Array, max_dist: float, config: PolicyConfig) -> Array:
    """Distance along each ray (object frame, (R, 3)) to the tool's surface; ``inf`` where it misses."""
    t = np.zeros(len(origins))
    hit = np.zeros(len(origins), dtype=bool)
    live = np.ones(len(origins), dtype=bool)
    for _ in range(config.max_steps):
        if not live.any():
            break
        d = tool.sdf(origins[live] + t[live, None] * directions[live])
        now = d < config.hit_tolerance_m
        ids = np.flatnonzero(live)
        hit[ids[now]] = True
        t[ids[~now]] += np.maximum(d[~now], config.hit_tolerance_m / 2)
        live[ids[now]] = False
        live[ids[t[ids] > max_dist]] = False
    return np.where(hit, t, np.inf)


def predicted_outcomes(
    tool: ObjectModel, poses: Array, points_ee: Array, approaches_ee: Array, config: PolicyConfig
) -> tuple[Array, Array]:
    """Outcomes (K, N, 7): tool wrench (6, EE frame) and stop depth along the line (m); and hits (K, N)."""
    k, n = len(points_ee), len(poses)
    ee_t_obj = np.stack([se2_to_matrix(p) for p in poses])  # (N, 4, 4)
    rot, trans = ee_t_obj[:, :3, :3], ee_t_obj[:, :3, 3]
    starts_ee = points_ee - config.standoff_m * approaches_ee  # (K, 3)
    # into each particle's object frame: x_obj = R^T (x_ee - t)
    o = np.einsum("nji,knj->kni", rot, starts_ee[:, None, :] - trans[None])
    d = np.einsum("nji,kj->kni", rot, approaches_ee)
    depth = trace(tool, o.reshape(-1, 3), d.reshape(-1, 3), 2 * config.standoff_m, config).reshape(k, n)
    hits = np.isfinite(depth)
    contact_obj = o + np.where(hits, depth, 0.0)[..., None] * d
    outward = tool.sdf.gradient(contact_obj.reshape(-1, 3)).reshape(k, n, 3)
    # an oblique contact (an edge, a grazing face) is no poke: the probe slides; counted with the misses
    hits &= -np.sum(outward * d, axis=-1) >= config.min_incidence_cos
    force_ee = -config.force_n * np.einsum("nij,knj->kni", rot, outward)  # pushed along the inward normal
    contact_ee = np.einsum("nij,knj->kni", rot, contact_obj) + trans[None]
    outcomes = np.concatenate([force_ee, cross(contact_ee, force_ee), np.where(hits, depth, 0.0)[..., None]], -1)
    return outcomes, hits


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


def contact_centres(contacts_ee: list[tuple[Array, Array]]) -> Array:
    """Each earlier poke's weighted mean estimated contact (P, 3; EE frame) from its points (n, 3) and weights (n,)."""
    return np.stack([np.asarray(w, dtype=np.float64) @ np.asarray(p) / np.sum(w) for p, w in contacts_ee])


def line_distances(points_ee: Array, contacts_ee: list[tuple[Array, Array]], pushes_ee: Array) -> Array:
    """Distance (K, P; m) of each candidate point from each earlier push's line of action, EE frame.

    The line of poke p passes through its weighted mean estimated contact (``contacts_ee[p]``: points, weights)
    along its push direction ``pushes_ee[p]`` (unit): the distance is the point's offset across it.
    """
    offsets = np.asarray(points_ee, dtype=np.float64)[:, None, :] - contact_centres(contacts_ee)[None]  # (K, P, 3)
    return np.asarray(np.linalg.norm(np.cross(offsets, np.asarray(pushes_ee)[None]), axis=-1), dtype=np.float64)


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


def _design_gain(
    tool: ObjectModel,
    poses: Array,
    lines: tuple[Array, Array],
    past: list[tuple[Array, Array]],
    noise_inv: Array,
    config: PolicyConfig,
) -> Array:
    """Sequential design (``objective = "design"``): each candidate's gain at each of ``poses``, (M, K).

    At each of ``poses`` (M, 3), with ``past[m]`` the earlier pokes' lines rebuilt at pose m, Lambda is what is
    known (``known_information``) and a candidate adds its own J^T R^-1 J (``_fisher``); the gain is the rise in
    log det Lambda (``design_criterion = "d"``) or the fall in tr(S Lambda^-1 S), S = diag(1, 1, lever) (``"a"``).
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
            gain[i] = np.linalg.slogdet(known[None] + added)[1] - np.linalg.slogdet(known)[1]
            continue
        before = np.trace(s @ np.linalg.inv(known) @ s)
        after = np.trace(s @ np.linalg.inv(known[None] + added) @ s, axis1=1, axis2=2)
        gain[i] = before - after
    return gain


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
        gain = np.where(hit_fraction >= config.min_hit_fraction, 1.0, 0.0) * (
            at_w @ _design_gain(tool, at_poses, (points, approaches), past, noise_inv, config)
        )
    score = info if objective == "information" and not look else gain
    if config.novelty_bin > 0 and past_pushes_ee is not None and len(past_pushes_ee) >= config.novelty_after:
        similar = push_similarity(points, approaches, past_pushes_ee, past_contacts_ee, config)
        bins = np.round(similar / config.novelty_bin)
        unproposed = hit_fraction < config.min_hit_fraction
        order = np.lexsort((-score, bins, unproposed))  # the most novel bin first, the best score first within it
    else:
        order = np.argsort(-score, kind="stable")
    stop, reason = _stop(np.sqrt(np.diag(pose_cov)), info, config)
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


def settled(results: Sequence[ActionResult], config: PolicyConfig) -> str:
    """Why the tool estimate is settled (``PolicyConfig.settle_pokes``), or ``""`` where it is not (or the rule is off).

    Reads the last two updates' tool means and the last polish's cost and pokes (``ActionResult.refinement``).
    """
    if len(results) < 2 or results[-1].refinement.get("applied") != 1.0 or "pokes" not in results[-1].refinement:
        return ""
    polish = results[-1].refinement
    cost = polish["cost"] - polish.get("noise_cost", 0.0)
    return settled_step(results[-2].tool.mean, results[-1].tool.mean, cost, polish["pokes"], len(results), config)


def settled_step(previous: Array, mean: Array, cost: float, pokes: float, updates: int, config: PolicyConfig) -> str:
    """``settled`` of one step: the tool mean before and after the last poke, the polish's cost over ``pokes``.

    ``cost``: the polish's cost less the part the pokes' wrench offset explains (``Refined.noise_cost``): noisy
    pokes leave about 0.7-1 per poke even at the truth, above ``settle_cost_per_poke``. Adopted by a rule written
    before the run (d4ae557's message): ``auto`` on sim seeds 1010-1019 at 5 % wrench noise (random truth, at
    most 8 pokes) stopped after 4.50 pokes on average against 7.10 with the cost alone (which stopped only 3 of
    10 runs before the 8th poke), task success at the stop 9 against 10 of 10.
    """
    if config.settle_pokes < 1 or updates < max(config.settle_pokes, 2):
        return ""
    per_poke = cost / max(pokes, 1.0)
    step = np.asarray(mean, dtype=np.float64) - np.asarray(previous, dtype=np.float64)
    moved, turn = float(np.hypot(step[0], step[1])), abs(float(wrap_angle(step[2])))
    if per_poke > config.settle_cost_per_poke or moved > config.settle_m or turn > config.settle_rad:
        return ""
    return (
        f"the estimate explains every poke (polished cost {per_poke:.2f} per poke beyond the wrench offset's) and"
        f" the last one moved it {moved * 1e3:.2f} mm and {np.rad2deg(turn):.2f} deg"
    )


def stop_decision(ranking: Ranking, results: Sequence[ActionResult], config: PolicyConfig) -> tuple[bool, str]:
    """Whether to stop after ``results`` and why: only where the estimate is ``settled``.

    The ranking's own rule (``_stop``: no candidate expected to help, or the particles tight) reads the particles,
    whose spread ends far narrower than the error, so it is reported in the reason but stops nothing. Why: in the
    random-truth policy benchmark at 950f333 two of the four ``auto`` runs that failed the task stopped on it after
    3 and 5 pokes at polished costs of 0.9 and 4.1 per poke, 1.6 and 1.4 cm off. On tuning seeds 1000-1019 (wrench,
    ``scripts/tune_policy.py`` at adf50ad, policy_tuning.jsonl) it still stopped four of twenty runs after 2-3 pokes
    with the pokes explained (0.04-0.5 per poke) and the tool 0.3-0.6 cm off: ``auto`` 4.05 pokes, 80 % task
    success, where ``settled`` alone (``scripts/tune_stop.py`` on the same run's ``active``) stops after 4.40 pokes
    at 90 %. ``settled`` was tuned by such replays, which assume no other stop.
    """
    done = settled(results, config)
    if done:
        return True, done
    if ranking.stop:
        return False, f"{ranking.reason}, but the estimate has not settled"
    return False, ranking.reason


def _stop(std: Array, info: Array, config: PolicyConfig) -> tuple[bool, str]:
    """The stopping rule: no candidate is expected to help, or the tool pose (standard deviations) is tight."""
    best = float(info.max()) if len(info) else 0.0
    if best < config.stop_information:
        return True, f"the best candidate's expected information {best:.2f} nats is below {config.stop_information}"
    if std[0] < config.stop_std_m and std[1] < config.stop_std_m and std[2] < config.stop_std_rad:
        return True, (
            f"the tool pose is within {std[0] * 1e3:.2f} / {std[1] * 1e3:.2f} mm and {np.rad2deg(std[2]):.2f} deg"
            " (one standard deviation)"
        )
    return False, f"the best candidate is expected to give {best:.2f} nats"
