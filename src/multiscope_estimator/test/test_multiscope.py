"""SCOPE and MultiSCOPE on analytic pokes (statics only; no physics engine)."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.grasp import PriorRange, sample_valid_grasps
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.sensor import weight_matrix
from multiscope_estimator.core.sensing.synthetic import make_poke, poke_points


def run(
    tool: ObjectModel, probe: ObjectModel, seed: int, n_actions: int
) -> tuple[MultiScope, list[ActionResult], np.ndarray]:
    rng = np.random.default_rng(seed)
    pts, nrm = poke_points(tool, n_actions, rng)
    est = MultiScope(tool, probe, MultiScopeConfig(), rng)
    prior = np.linalg.norm(est.poses[0][:, :2], axis=1).mean()
    results = [
        est.update(make_poke(pts[k], nrm[k], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng)) for k in range(n_actions)
    ]
    return est, results, np.asarray(prior)


def test_synthetic_wrench_is_exact(wrench: ObjectModel) -> None:
    rng = np.random.default_rng(0)
    pts, nrm = poke_points(wrench, 1, rng)
    poke = make_poke(pts[0], nrm[0], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng)
    # equal and opposite forces in the world, 3 N
    f_w = [poke.w_T_ee[i, :3, :3] @ poke.wrench_ee[i, :3] for i in range(2)]
    np.testing.assert_allclose(f_w[0], -f_w[1], atol=1e-12)
    assert np.linalg.norm(f_w[0]) == pytest.approx(3.0)


def test_one_scope_action_beats_the_prior(wrench: ObjectModel, probe: ObjectModel) -> None:
    # An informative poke: on the head's arc, 45 deg between +x and +z. (A poke on the long handle side leaves the
    # shift along the handle unobservable, so one such action cannot be expected to beat the prior.)
    point, inward = wrench.nearest_surface(
        np.array([0.015 * np.sin(np.pi / 4), 0.0, 0.075 + 0.015 * np.cos(np.pi / 4)])
    )
    errs, priors = [], []
    for seed in range(3):
        rng = np.random.default_rng(seed)
        est = MultiScope(wrench, probe, MultiScopeConfig(), rng)
        priors.append(np.linalg.norm(est.poses[0][:, :2], axis=1).mean())
        res = est.update(make_poke(point, -inward, np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
        errs.append(np.linalg.norm(res.tool.poses[:, :2], axis=1) @ res.tool.weights)
    assert np.mean(errs) < np.mean(priors)


def test_selection_diversity_is_reported_per_step(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Per SCOPE step the ESS of the selected pairs' weights and the parents kept by resampling; the last step's ESS
    is that of the result's own weights, computed here by hand (Kish: (sum w)^2 / sum w^2)."""
    cfg = MultiScopeConfig(n_scope_steps=6)
    rng = np.random.default_rng(0)
    pts, nrm = poke_points(wrench, 1, rng)
    res = MultiScope(wrench, probe, cfg, rng).update(
        make_poke(pts[0], nrm[0], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng)
    )
    ess, parents = res.selection["ess"], res.selection["parents"]
    assert ess.shape == (6,) and parents.shape == (5,)
    assert np.all((ess >= 1.0) & (ess <= cfg.n_opp + 1e-9)) and np.all((parents >= 1) & (parents <= cfg.n_opp))
    w = res.tool.weights
    assert ess[-1] == pytest.approx(w.sum() ** 2 / np.sum(w**2))


@pytest.mark.slow
def test_five_actions_beat_the_prior_at_random_truths(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Analytic pokes at truths drawn in the prior for both objects, against the no-data baseline of each seed.

    The baseline is the filter's own initial particle mean: a do-nothing estimator scores exactly 1.0 x. Measured at
    03ccbd8 (seeds 0-5): tool 0.73 mm mean, 0.051 x its baseline; probe 4.4 mm, 0.82 x (its rotation about the tip
    is unobservable from tip touches, so its translation is only partly told). Bounds: the measured figures with
    about 50 % margin for the tool; the probe strictly better than no data (measured 0.82 x).
    """
    cfg = MultiScopeConfig()
    errors, baseline = [], []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        priors = ((wrench, cfg.prior_tool), (probe, cfg.prior_probe))
        truth = [sample_valid_grasps(m, 1, prior, cfg.gripper, rng)[0] for m, prior in priors]
        pts, nrm = poke_points(wrench, 5, rng)
        est = MultiScope(wrench, probe, cfg, rng)
        baseline.append([np.linalg.norm(est.prior_means[i][:2] - truth[i][:2]) for i in range(2)])
        for k in range(5):
            res = est.update(make_poke(pts[k], nrm[k], truth[0], truth[1], PROBE_TIP_OBJ, rng))
        errors.append([np.linalg.norm(e.mean[:2] - truth[i][:2]) for i, e in enumerate((res.tool, res.probe))])
    ratio = np.mean(errors, axis=0) / np.mean(baseline, axis=0)
    assert ratio[0] <= 0.08 and np.mean(errors, axis=0)[0] <= 1.1e-3, (ratio, errors)
    assert ratio[1] < 1.0, (ratio, errors)  # strictly: the prior's own mean scores exactly 1.0


def test_same_seed_is_bit_identical(wrench: ObjectModel, probe: ObjectModel) -> None:
    cfg = MultiScopeConfig(n_scope_steps=4)
    outs = []
    for _ in range(2):
        rng = np.random.default_rng(42)
        pts, nrm = poke_points(wrench, 2, rng)
        est = MultiScope(wrench, probe, cfg, rng)
        r = [est.update(make_poke(pts[k], nrm[k], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng)) for k in range(2)]
        outs.append(np.concatenate([r[-1].tool.poses.ravel(), r[-1].probe.poses.ravel(), r[-1].tool.weights]))
    assert np.array_equal(outs[0], outs[1])


def test_poke_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="NaN"):
        Poke(np.tile(np.eye(4), (2, 1, 1)), np.full((2, 6), np.nan), np.zeros((2, 6, 6)))
    with pytest.raises(ValueError, match="needs"):
        Poke(np.eye(4), np.zeros(6), np.zeros((6, 6)))


def test_config_validation() -> None:
    with pytest.raises(ValueError):
        MultiScopeConfig(n_opp=0)
    with pytest.raises(ValueError):
        MultiScopeConfig(clp_init="everywhere")
    with pytest.raises(ValueError, match="max_pairs_per_opp"):
        MultiScopeConfig(max_pairs_per_opp=-1)


def test_score_pose_pairs_prefers_the_truth_and_leaves_the_filter_alone(
    wrench: ObjectModel, probe: ObjectModel
) -> None:
    """On analytic pokes made at the truth [0, 0, 0], the true pair scores better than pairs moved 8 mm or 10 deg."""
    est, results, _ = run(wrench, probe, 0, 2)
    before = [p.copy() for p in est.poses]
    state = est.rng.bit_generator.state
    truth = np.zeros(3)
    wrong = [np.array([0.008, 0.0, 0.0]), np.array([0.0, 0.0, np.deg2rad(10.0)])]
    scores, no_memory = est.score_pose_pairs(
        np.stack([truth, *wrong, truth]), np.stack([truth, truth, truth, wrong[0]]), np.random.default_rng(5)
    )
    assert scores.shape == no_memory.shape == (4,)
    assert scores[0] < scores[1:].min()
    assert np.all(no_memory <= scores + 1e-12)  # L_M >= 0
    assert est.rng.bit_generator.state == state  # the filter's own stream is untouched
    assert all(np.array_equal(a, b) for a, b in zip(before, est.poses, strict=True))
    assert results[-1].tool.poses.shape[0] == est.config.n_opp


@pytest.mark.slow
def test_memory_kept_when_consistent_and_dropped_after_a_slip(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Delta_C dropout (paper Sec. IV-D): a second poke of the same grasp keeps the first poke's contact memory; a
    second poke after the tool slipped in the hand (1.5 cm, 1 cm, 14 deg) drops it. Four seeds each; measured at
    introduction: kept 3 of 4 and dropped 3 of 4 (a do-nothing dropout fails one side or the other)."""
    slip = np.array([0.015, 0.01, 0.25])
    dropped = {"consistent": 0, "slipped": 0}
    for case, second_truth in (("consistent", np.zeros(3)), ("slipped", slip)):
        for seed in range(4):
            rng = np.random.default_rng(seed)
            pts, nrm = poke_points(wrench, 2, rng)
            est = MultiScope(wrench, probe, MultiScopeConfig(), rng)
            first = est.update(make_poke(pts[0], nrm[0], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
            second = est.update(make_poke(pts[1], nrm[1], second_truth, np.zeros(3), PROBE_TIP_OBJ, rng))
            assert not first.memory_dropped  # nothing to drop yet
            assert len(est.memory.clouds) == 1  # the first poke's contacts, weighed at the second
            dropped[case] += int(second.memory_dropped)
    assert dropped["consistent"] <= 1 and dropped["slipped"] >= 3, dropped


def test_past_pokes_memory_sees_what_only_the_earlier_poke_can_see(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``past_pokes``: a poke on the handle's +x side, then one on the jaw's top. A 4 mm shift of the tool along x
    slides the top contact along its face (the second poke cannot see it) but moves the first contact by 4 mm: the
    memory part of the score (S_OPP - S_C, ``score_pose_pairs``) grows for the shifted tool (by eta_C x 4 mm if the
    CPF found both contacts exactly; at least a quarter of that over 6 scoring seeds here)."""
    side, side_in = wrench.nearest_surface(np.array([0.03, 0.0, 0.02]))
    top, top_in = wrench.nearest_surface(np.array([0.0, 0.0, 0.2]))
    assert side_in[0] < -0.9 and top_in[2] < -0.9  # faces along x and z
    rng = np.random.default_rng(0)
    cfg = MultiScopeConfig(n_opp=10, n_scope_steps=8, past_pokes=True, delta_c=1e6)  # no memory dropout
    est = MultiScope(wrench, probe, cfg, rng)
    for point, inward in ((side, side_in), (top, top_in)):
        est.update(make_poke(point, -inward, np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
    tools = np.array([[0.0, 0.0, 0.0], [0.004, 0.0, 0.0]])
    s, s_c = est.score_pose_pairs(tools, np.zeros((2, 3)), np.random.default_rng(0), repeats=8)
    memory = s - s_c
    assert memory[1] - memory[0] > 0.25 * cfg.losses.eta_c * 0.004


def test_past_pokes_rescores_only_the_most_recent_earlier_pokes(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``past_pokes_max`` bounds the re-scored pokes: with a window of three, after k updates the filter holds the
    min(k - 1, 3) pokes before the last and the last itself, each with one CLP set per object (a window larger than
    the pokes so far keeps all of them)."""
    rng = np.random.default_rng(0)
    cfg = MultiScopeConfig(n_opp=5, n_scope_steps=3, cpf_steps_first=3, past_pokes=True, past_pokes_max=3)
    est = MultiScope(wrench, probe, cfg, rng)
    pts, nrm = poke_points(wrench, 6, rng)
    held = []
    for k in range(6):
        est.update(make_poke(pts[k], nrm[k], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
        held.append([a for a, _, _ in est._past])
        assert len(est._past_clps) == len(est._past)
        assert all(c.points_obj.shape[0] == 5 for pair in est._past_clps for c in pair)
    assert held == [[0], [0, 1], [0, 1, 2], [0, 1, 2, 3], [1, 2, 3, 4], [2, 3, 4, 5]]


def test_past_cpf_steps_moves_the_earlier_pokes_clps_only_when_asked(wrench: ObjectModel, probe: ObjectModel) -> None:
    """With ``past_cpf_steps`` 1 the first poke's CLPs carried through the second update are the points its own
    action ended with (re-weighted, following their OPPs); with 3 they are also resampled and moved over the
    surface, so points that no CLP held after the first action appear."""
    pts, nrm = poke_points(wrench, 2, np.random.default_rng(1))
    new_points = {}
    for steps in (1, 3):
        rng = np.random.default_rng(0)
        cfg = MultiScopeConfig(n_opp=5, n_scope_steps=3, cpf_steps_first=3, past_pokes=True, past_cpf_steps=steps)
        est = MultiScope(wrench, probe, cfg, rng)
        est.update(make_poke(pts[0], nrm[0], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
        after_first = [{tuple(p) for p in c.points_obj.reshape(-1, 3)} for c in est._past_clps[-1]]
        est.update(make_poke(pts[1], nrm[1], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
        carried = est._past_clps[0]
        new_points[steps] = sum(
            sum(tuple(p) not in after_first[o] for p in carried[o].points_obj.reshape(-1, 3)) for o in range(2)
        )
    assert new_points[1] == 0
    assert new_points[3] > 0


def test_confine_to_prior_keeps_every_opp_inside_the_prior_box(wrench: ObjectModel, probe: ObjectModel) -> None:
    """A narrow prior and perturbations far wider than it: confined, every OPP of both objects ends inside its box
    (checked against the half-widths by hand); not confined, some walk out."""
    half = np.array([0.004, 0.004, np.deg2rad(5.0)])
    box = PriorRange(half_x=half[0], half_z=half[1], half_theta=half[2])
    pts, nrm = poke_points(wrench, 1, np.random.default_rng(1))
    outside = {}
    for confine in (True, False):
        rng = np.random.default_rng(0)
        cfg = MultiScopeConfig(
            n_opp=8,
            n_scope_steps=4,
            cpf_steps_first=3,
            noise_trans=0.01,
            noise_rot=np.deg2rad(10.0),
            prior_tool=box,
            prior_probe=box,
            confine_to_prior=confine,
        )
        est = MultiScope(wrench, probe, cfg, rng)
        est.update(make_poke(pts[0], nrm[0], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
        outside[confine] = sum(int((np.abs(p) > half).any(axis=1).sum()) for p in est.poses)
    assert outside[True] == 0
    assert outside[False] > 0


def test_capped_selection_is_the_greedy_pass_over_every_pair(wrench: ObjectModel, probe: ObjectModel) -> None:
    """With ``max_pairs_per_opp`` 2 the pruned selection equals a greedy pass over all n x n pairs with every loss
    computed (best score first, ties by pair index; a pair is skipped once its tool or its probe OPP is in 2 taken
    pairs). Uncapped, the same pairs' best n use some OPP more than twice, so the cap acts here."""
    n, cap = 12, 2
    rng = np.random.default_rng(0)
    cfg = MultiScopeConfig(n_opp=n, n_scope_steps=2, cpf_steps_first=3, max_pairs_per_opp=cap)
    est = MultiScope(wrench, probe, cfg, rng)
    pts, nrm = poke_points(wrench, 1, rng)
    poke = make_poke(pts[0], nrm[0], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng)
    clps = [est._init_clps(o, n) for o in range(2)]
    cand = est._measure_pairs(
        est.poses, clps, [], poke, weight_matrix(poke.wrench_cov, cfg.wrench_sigma_floor), (3, 1), rng
    )
    eps_min = [float(cand.objects[o].eps.min()) for o in range(2)]
    every, plain = copy.deepcopy(cand), copy.deepcopy(cand)
    top, scores = est.scores.top(cand, eps_min, False, n)
    s = est.scores.score(every, eps_min, False)  # every pair's exact score
    taken: list[int] = []
    count = np.zeros((2, n), dtype=int)
    for k in np.lexsort((np.arange(n * n), s)):
        t, p = divmod(int(k), n)  # pair k = (tool k // n, probe k % n) of the n x n grid
        if count[0, t] < cap and count[1, p] < cap:
            taken.append(int(k))
            count[0, t] += 1
            count[1, p] += 1
        if len(taken) == n:
            break
    assert top.tolist() == taken
    np.testing.assert_array_equal(scores, s[taken])
    est.config = est.scores.config = dataclasses.replace(cfg, max_pairs_per_opp=0)
    uncapped, _ = est.scores.top(plain, eps_min, False, n)
    assert max(np.bincount(uncapped // n).max(), np.bincount(uncapped % n).max()) > cap


def _record_selections(est: MultiScope) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Wrap ``est.scores.top``: per selection, the candidate pairs' count, the selected indices and their scores."""
    seen: list[tuple[int, np.ndarray, np.ndarray]] = []
    top = est.scores.top

    def spy(cand, eps_min, with_memory, m):  # type: ignore[no-untyped-def]
        idx, s = top(cand, eps_min, with_memory, m)
        seen.append((len(cand.l_c), idx, s))
        return idx, s

    est.scores.top = spy  # type: ignore[method-assign]
    return seen


def test_init_oversample_ranks_more_prior_draws_at_the_first_step_only(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``init_oversample`` k: the filter starts from k n prior draws per object (the no-data baseline is their plain
    mean), the first poke's first step ranks all (k n)^2 cross pairs and keeps n, every later step sees n x n (and
    the n carried pairs). The best pair of many more draws scores better than the best of n^2 (over three seeds)."""
    n, k = 8, 4
    pts, nrm = poke_points(wrench, 2, np.random.default_rng(3))
    best = {}
    for factor in (1, k):
        firsts = []
        for seed in range(3):
            rng = np.random.default_rng(seed)
            cfg = MultiScopeConfig(n_opp=n, n_scope_steps=3, cpf_steps_first=5, cpf_steps=2, init_oversample=factor)
            est = MultiScope(wrench, probe, cfg, rng)
            assert [len(p) for p in est.poses] == [factor * n] * 2
            for o in range(2):
                np.testing.assert_allclose(est.prior_means[o][:2], est.poses[o][:, :2].mean(axis=0), atol=1e-12)
            seen = _record_selections(est)
            for a in range(2):
                res = est.update(make_poke(pts[a], nrm[a], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
                assert res.tool.poses.shape == (n, 3) and res.probe.poses.shape == (n, 3)
            # first update: step 0 (factor n)^2, steps 1-2 n^2 + n; second update: n^2, then n^2 + n twice,
            # plus one scoring of the final pairs at the end of each update (not a _top call)
            assert [s[0] for s in seen] == [(factor * n) ** 2, n * n + n, n * n + n, n * n, n * n + n, n * n + n]
            firsts.append(float(seen[0][2].min()))
        best[factor] = float(np.mean(firsts))
    assert best[k] < best[1]


def test_keep_previous_off_selects_among_the_new_pairs_only(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``keep_previous``: on, steps after the first rank their n^2 new pairs and the n pairs selected before; off,
    only the n^2 new ones, so no selected pair is a kept one."""
    n = 6
    pts, nrm = poke_points(wrench, 1, np.random.default_rng(3))
    for keep in (True, False):
        rng = np.random.default_rng(0)
        cfg = MultiScopeConfig(n_opp=n, n_scope_steps=4, cpf_steps_first=3, cpf_steps=2, keep_previous=keep)
        est = MultiScope(wrench, probe, cfg, rng)
        seen = _record_selections(est)
        est.update(make_poke(pts[0], nrm[0], np.zeros(3), np.zeros(3), PROBE_TIP_OBJ, rng))
        sizes = [s[0] for s in seen]
        assert sizes == ([n * n] + [n * n + n] * 3 if keep else [n * n] * 4)
        if not keep:
            assert all(not (s[1] >= n * n).any() for s in seen)
