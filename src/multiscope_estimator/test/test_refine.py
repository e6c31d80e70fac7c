"""The least-squares polish (``core/refine.py``) on analytic pokes whose true in-hand poses are known."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from multiscope_estimator.core import contact_starts
from multiscope_estimator.core.answers import competing_answers
from multiscope_estimator.core.config import MultiScopeConfig
from multiscope_estimator.core.contact_starts import ContactStarts
from multiscope_estimator.core.grasp import (
    GripperModel,
    PriorRange,
    grasp_violation,
    sample_valid_grasps,
    valid_grasps,
)
from multiscope_estimator.core.lines import line_sigma
from multiscope_estimator.core.multiscope import MultiScope, Poke
from multiscope_estimator.core.objects import ObjectModel
from multiscope_estimator.core.polish_problem import PolishProblem
from multiscope_estimator.core.refine import explaining_pairs, refine_pair
from multiscope_estimator.core.refine_config import RefineConfig
from multiscope_estimator.core.se3 import invert, se2_to_matrix, transform_points, wrap_angle
from multiscope_estimator.core.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.synthetic import make_poke, poke_points, probe_depth

TOOL_TRUTH = np.array([0.004, -0.003, np.deg2rad(4.0)])
PROBE_TRUTH = np.array([0.001, 0.002, np.deg2rad(-2.0)])


def _pokes(tool: ObjectModel, probe: ObjectModel, n: int, seed: int, tool_truth: np.ndarray = TOOL_TRUTH) -> list[Poke]:
    """``n`` analytic pokes at the true poses whose probe does not pass through the tool elsewhere.

    ``make_poke`` places the probe along the contact normal without a collision check, so a poke near a concave
    corner can put the probe's body inside the tool (3 mm deep for two of the first five of seed 0): no cell can
    make such a poke, and its data are inconsistent with any pose. Those are skipped.
    """
    rng = np.random.default_rng(seed)
    pts, nrm = poke_points(tool, 4 * n, rng)
    out = []
    for k in range(len(pts)):
        poke = make_poke(pts[k], nrm[k], tool_truth, PROBE_TRUTH, PROBE_TIP_OBJ, rng)
        w_T_tool = poke.w_T_ee[0] @ se2_to_matrix(tool_truth)
        w_T_probe = poke.w_T_ee[1] @ se2_to_matrix(PROBE_TRUTH)
        if probe_depth(tool, probe, invert(w_T_tool) @ w_T_probe) < 5e-4:
            out.append(poke)
        if len(out) == n:
            return out
    raise AssertionError("too few feasible analytic pokes")


def _tool_error(pose: np.ndarray) -> tuple[float, float]:
    """Translation (m) and |rotation| (rad) of a tool pose from the truth."""
    return float(np.linalg.norm(pose[:2] - TOOL_TRUTH[:2])), float(abs(wrap_angle(pose[2] - TOOL_TRUTH[2])))


@pytest.mark.parametrize("seed", [0, 1])
def test_polish_pulls_a_wrong_tool_pose_to_the_truth(wrench: ObjectModel, probe: ObjectModel, seed: int) -> None:
    """From a start 3.6 mm and 3 deg off (the probe at its truth), the polish ends within a third of that.

    A local polish: the start is within the 4 mm the contact candidates reach (``contact_radius_m``).
    """
    pokes = _pokes(wrench, probe, 5, seed)
    start = np.concatenate([TOOL_TRUTH + np.array([0.003, 0.002, np.deg2rad(3.0)]), PROBE_TRUTH])
    out = refine_pair(wrench, probe, pokes, start, [start], RefineConfig())
    trans0, rot0 = _tool_error(start[:3])
    trans, rot = _tool_error(out.tool)
    assert out.cost < out.cost_start
    assert trans < trans0 / 3 and rot < rot0 / 3, (trans, rot)


def test_polish_keeps_the_truth(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Started at the truth, the polish stays within 0.5 mm and 0.5 deg (the model has its optimum there)."""
    pokes = _pokes(wrench, probe, 5, 2)
    truth = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
    out = refine_pair(wrench, probe, pokes, truth, [truth], RefineConfig())
    trans, rot = _tool_error(out.tool)
    assert trans < 5e-4 and rot < np.deg2rad(0.5), (trans, rot)


def test_filter_reports_the_polished_means(wrench: ObjectModel, probe: ObjectModel) -> None:
    """With the polish on, the point estimates after the second poke are the polished pair (a valid grasp), the
    particles are the filter's own, and the refinement is reported; one poke (``min_pokes`` 2) is not polished."""
    cfg = dataclasses.replace(MultiScopeConfig(), n_scope_steps=8)
    pokes = _pokes(wrench, probe, 2, 3)
    est = MultiScope(wrench, probe, cfg, np.random.default_rng(0))
    first = est.update(pokes[0])
    assert first.refinement == {}
    second = est.update(pokes[1])
    assert second.refinement["applied"] == 1.0
    assert second.refinement["cost"] <= second.refinement["cost_start"]
    weighted = second.tool.weights @ second.tool.poses
    assert not np.allclose(second.tool.mean, weighted)
    off = dataclasses.replace(cfg, refine=dataclasses.replace(cfg.refine, enabled=False))
    plain = MultiScope(wrench, probe, off, np.random.default_rng(0))
    plain.update(pokes[0])
    assert plain.update(pokes[1]).refinement == {}


def test_refine_config_refuses_bad_values() -> None:
    with pytest.raises(ValueError, match="tolerances"):
        RefineConfig(sigma_line_m=0.0)
    with pytest.raises(ValueError, match="passes"):
        RefineConfig(max_evaluations=0)
    with pytest.raises(ValueError, match="retry_keep"):
        RefineConfig(retry_keep=0)
    with pytest.raises(ValueError, match="answer_min_pokes"):
        RefineConfig(answer_min_pokes=3, answer_max_pokes=2)


def test_wider_starts_where_the_polish_leaves_the_data_unexplained(wrench: ObjectModel, probe: ObjectModel) -> None:
    """From 7 mm and 8 deg off the local polish stalls (a high cost); the wider starts find the truth."""
    pokes = _pokes(wrench, probe, 5, 1)
    start = np.concatenate([TOOL_TRUTH + np.array([0.006, -0.004, np.deg2rad(8.0)]), PROBE_TRUTH])
    cfg = RefineConfig(retry_starts=8, retry_half_width_tool=(8e-3, 8e-3, 0.15))
    local = refine_pair(wrench, probe, pokes, start, [start], cfg)  # no generator: no wider starts
    wide = refine_pair(wrench, probe, pokes, start, [start], cfg, np.random.default_rng(0))
    assert not local.retried and wide.retried
    assert _tool_error(local.tool)[0] > 2e-3
    assert _tool_error(wide.tool)[0] < 5e-4 and wide.cost < local.cost


def test_screened_wider_starts_cost_less_and_find_the_same(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Screening the wider starts by one short pass keeps the answer of polishing all of them, in fewer evaluations.

    The starts span 1.5 cm and 17 deg, so that about half of them stall when polished (generator 1): the screen must
    keep one that does not.
    """
    pokes = _pokes(wrench, probe, 5, 1)
    start = np.concatenate([TOOL_TRUTH + np.array([0.006, -0.004, np.deg2rad(8.0)]), PROBE_TRUTH])
    full = RefineConfig(retry_starts=8, retry_half_width_tool=(1.5e-2, 1.5e-2, 0.3), retry_screen_evaluations=0)
    every = refine_pair(wrench, probe, pokes, start, [start], full, np.random.default_rng(1))
    assert _tool_error(every.tool)[0] < 5e-4
    screened = dataclasses.replace(full, retry_screen_evaluations=8, retry_keep=1)
    best = refine_pair(wrench, probe, pokes, start, [start], screened, np.random.default_rng(1))
    assert best.retried and _tool_error(best.tool)[0] < 5e-4
    assert best.evaluations < 0.7 * every.evaluations


def test_prior_wide_starts_where_the_wider_ones_leave_the_data_unexplained(
    wrench: ObjectModel, probe: ObjectModel
) -> None:
    """From 2.5 cm and 25 deg off (outside the wider starts' reach) only starts drawn from the whole prior find the
    truth; they are drawn only when needed (the draw is not called where the wider starts explain the pokes)."""
    pokes = _pokes(wrench, probe, 5, 1)
    start = np.concatenate([TOOL_TRUTH + np.array([0.02, -0.015, np.deg2rad(25.0)]), PROBE_TRUTH])
    gripper, calls = GripperModel(), []

    def draw(n: int) -> np.ndarray:
        calls.append(n)
        return sample_valid_grasps(wrench, n, PriorRange(), gripper, np.random.default_rng(2))

    cfg = RefineConfig(global_starts=16, retry_keep=1)  # one start kept per screen: the wider ones stay off here
    wider = refine_pair(wrench, probe, pokes, start, [start], cfg, np.random.default_rng(0), gripper)
    wide = refine_pair(wrench, probe, pokes, start, [start], cfg, np.random.default_rng(0), gripper, draw)
    assert _tool_error(wider.tool)[0] > 5e-3
    assert calls == [16] and _tool_error(wide.tool)[0] < 5e-4 and wide.cost < wider.cost
    near = np.concatenate([TOOL_TRUTH + np.array([0.001, 0.0, 0.0]), PROBE_TRUTH])
    refine_pair(wrench, probe, pokes, near, [near], cfg, np.random.default_rng(0), gripper, draw)
    assert calls == [16]


def test_polish_keeps_to_valid_grasps(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Pokes made with the tool 1 cm lower, 3 mm through the palm (no valid grasp explains them): the polish without
    the gripper model finds that pose, with it the answer is a valid grasp within 0.2 mm."""
    gripper = GripperModel()
    lowered = TOOL_TRUTH - np.array([0.0, 0.01, 0.0])
    assert grasp_violation(wrench, lowered[None], gripper).max() > 2e-3
    pokes = _pokes(wrench, probe, 4, 2, lowered)
    start = np.concatenate([lowered, PROBE_TRUTH])
    cfg = RefineConfig(global_starts=0)
    free = refine_pair(wrench, probe, pokes, start, [start], cfg, None)
    kept = refine_pair(wrench, probe, pokes, start, [start], cfg, None, gripper)
    assert grasp_violation(wrench, free.tool[None], gripper).max() > 2e-3
    assert grasp_violation(wrench, kept.tool[None], gripper).max() < 2e-4


def test_prior_wide_pairs_where_the_probe_is_wrong_too(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Both objects off (the probe 34 deg, far beyond its tight prior term): tool starts alone leave the pokes
    unexplained, pairs drawn from both priors find the tool; a previous answer is polished before any draw."""
    pokes = _pokes(wrench, probe, 5, 1)
    start = np.concatenate(
        [TOOL_TRUTH + np.array([0.02, -0.015, np.deg2rad(25.0)]), PROBE_TRUTH + np.array([0.0, 0.0, -0.6])]
    )
    gripper, calls = GripperModel(), []

    def tools(n: int) -> np.ndarray:
        return sample_valid_grasps(wrench, n, PriorRange(), gripper, np.random.default_rng(2))

    def pairs(n: int) -> np.ndarray:
        calls.append(n)
        rng = np.random.default_rng(3)
        probes = sample_valid_grasps(probe, n, PriorRange(half_x=0.01, half_z=0.01), gripper, rng)
        return np.hstack([tools(n), probes])

    cfg = RefineConfig(global_starts=16, global_pair_starts=16, retry_keep=1)  # one kept per screen: the tool
    # starts alone stay off here (with the default 3 they find this tool; the pairs are for what they do not)
    alone = refine_pair(wrench, probe, pokes, start, [start], cfg, np.random.default_rng(0), gripper, tools)
    both = refine_pair(wrench, probe, pokes, start, [start], cfg, np.random.default_rng(0), gripper, tools, pairs)
    assert _tool_error(alone.tool)[0] > 5e-3 and alone.cost > 0.6 * len(pokes)
    assert calls == [16] and _tool_error(both.tool)[0] < 5e-4 and both.cost < alone.cost
    found = np.concatenate([both.tool, both.probe])
    again = refine_pair(
        wrench, probe, pokes, start, [start], cfg, np.random.default_rng(0), gripper, tools, pairs, found
    )
    assert calls == [16] and _tool_error(again.tool)[0] < 5e-4 and not again.retried


def _offset(pokes: list[Poke], share: float, rng: np.random.Generator) -> list[Poke]:
    """``pokes`` with the paper's Sec. V-C per-poke offset: each axis of F off by N(0, (share |F|)^2), of T by |T|."""
    out = []
    for poke in pokes:
        norms = [np.linalg.norm(poke.wrench_ee[:, part], axis=1) for part in (slice(0, 3), slice(3, 6))]
        size = np.repeat(np.stack(norms, axis=1), 3, axis=1)  # (2, 6): |F| thrice, |T| thrice per arm
        out.append(dataclasses.replace(poke, wrench_ee=poke.wrench_ee + share * size * rng.normal(size=(2, 6))))
    return out


def test_line_tolerance_follows_the_wrench_error() -> None:
    """``line_sigma`` adds the line's shift under a relative wrench offset in quadrature: sqrt(2) times the share
    times the lever arm |T| / |F| and the point's distance from the EE together; 0 leaves ``sigma_line_m``; a
    negative ``sigma_line_rel`` is refused."""
    tool = np.array([0.0, 0.0, -3.0, 0.3, 0.0, 0.0])  # lever 0.1 m
    push = np.array([2.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # along the line through the EE: no lever
    points = np.array([[0.0, 0.1, 0.0], [0.12, 0.0, 0.0]])  # 0.1 m and 0.12 m from the EE
    assert np.allclose(line_sigma(tool, points, 1e-3, 0.0), [1e-3, 1e-3])
    wide = line_sigma(tool, points[:1], 1e-3, 0.05)
    assert np.isclose(wide[0], np.sqrt(1e-3**2 + 2 * 0.05**2 * (0.1**2 + 0.1**2)))
    assert np.isclose(line_sigma(push, points[1:], 1e-3, 0.05)[0], np.sqrt(1e-3**2 + 2 * (0.05 * 0.12) ** 2))
    with pytest.raises(ValueError, match="sigma_line_rel"):
        RefineConfig(sigma_line_rel=-0.1)


def test_the_polish_reads_the_wrench_offset_off_the_pokes(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Pokes with a 5 % per-poke wrench offset (paper Sec. V-C): the polish reads a share near it off them and
    widens the line tolerance, so the truth explains the pokes at a lower cost; on the clean pokes it reads none."""
    clean = _pokes(wrench, probe, 6, 0)
    noisy = _offset(clean, 0.05, np.random.default_rng(7))
    truth = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
    reads = RefineConfig(estimate_line_rel=True)
    estimated = refine_pair(wrench, probe, noisy, truth, [truth], reads)
    fixed = refine_pair(wrench, probe, noisy, truth, [truth], RefineConfig(estimate_line_rel=False))
    assert 0.025 < estimated.line_rel < 0.1 and fixed.line_rel == 0.0
    assert estimated.cost_start < 0.25 * fixed.cost_start
    assert refine_pair(wrench, probe, clean, truth, [truth], reads).line_rel < 0.01


def test_the_offset_explains_its_own_cost_and_starts_no_wider_search(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``PolishProblem.noise_cost`` is the cost a wrench offset leaves at the truth: against the mean cost at the truth
    over 40 offset draws it is 1-1.5 times as high (the residual's pick among the samples near the contact keeps a
    drawn cost a little lower); 0 on clean pokes. So with ``noise_allowance`` (the default) at the truth of noisy
    pokes the polish starts no prior-wide search, where the per-poke bound alone (``retry_cost_per_poke``) does."""
    clean = _pokes(wrench, probe, 6, 0)
    rng = np.random.default_rng(7)
    fixed = RefineConfig(estimate_line_rel=False, sigma_line_rel=0.05)
    costs, expected = [], []
    for _ in range(40):
        problem = PolishProblem(wrench, probe, _offset(clean, 0.05, rng), TRUTH, fixed)
        problem.select(TRUTH)
        costs.append(problem.cost(TRUTH))
        expected.append(problem.noise_cost(TRUTH))
    assert 1.0 < np.mean(expected) / np.mean(costs) < 1.5
    assert PolishProblem(wrench, probe, clean, TRUTH, RefineConfig()).noise_cost(TRUTH) == 0.0
    searched = []

    def draw_pairs(n: int) -> np.ndarray:
        searched.append(n)
        return np.tile(TRUTH, (n, 1))

    noisy = _offset(clean, 0.05, np.random.default_rng(3))
    cfg = RefineConfig()  # noise_allowance on
    result = refine_pair(wrench, probe, noisy, TRUTH, [TRUTH], cfg, draw_pairs=draw_pairs)
    assert result.cost > cfg.retry_cost_per_poke * len(noisy)  # the bound alone would search
    assert searched == [] and result.noise_cost == PolishProblem(wrench, probe, noisy, TRUTH, cfg).noise_cost(
        np.concatenate([result.tool, result.probe])
    )
    refine_pair(wrench, probe, noisy, TRUTH, [TRUTH], RefineConfig(noise_allowance=False), draw_pairs=draw_pairs)
    assert searched == [cfg.global_pair_starts]  # off: the bound alone


# competing answers (core/answers.py): the pose pairs the pokes leave possible
TRUTH = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])


def test_a_start_near_the_truth_polishes_to_it_and_a_far_one_is_not_an_answer(
    wrench: ObjectModel, probe: ObjectModel
) -> None:
    """Five pokes: a start 3 mm off ends at the truth and explains them; one 2 cm and 30 deg off does not."""
    pokes = _pokes(wrench, probe, 5, 0)
    cfg = MultiScopeConfig()
    near = TRUTH + np.array([0.002, -0.002, np.deg2rad(2.0), 0.0, 0.0, 0.0])
    far = TRUTH + np.array([0.02, 0.0, np.deg2rad(30.0), 0.0, 0.0, 0.0])
    pairs, costs = explaining_pairs(wrench, probe, pokes, near, np.stack([near, far]), cfg.refine, cfg.gripper)
    assert np.linalg.norm(pairs[0, :2] - TOOL_TRUTH[:2]) < 5e-4
    assert abs(wrap_angle(pairs[0, 2] - TOOL_TRUTH[2])) < np.deg2rad(0.5)
    bound = cfg.refine.retry_cost_per_poke * len(pokes)
    assert costs[0] <= bound < costs[1]
    answers, answer_costs = competing_answers(
        (wrench, probe), pokes, pairs[0], costs[0], np.stack([near, far]), cfg.refine, cfg.gripper
    )
    # the near start merges with the estimate, the far one explains nothing: one answer, the estimate
    assert len(answers) == 1 and len(answer_costs) == 1
    np.testing.assert_array_equal(answers[0], pairs[0])
    # screened (``answer_keep`` 1): only the start the short pass takes lower is polished in full, the near one
    kept, kept_costs = explaining_pairs(
        wrench, probe, pokes, near, np.stack([far, near]), dataclasses.replace(cfg.refine, answer_keep=1), cfg.gripper
    )
    assert len(kept) == 1 and kept_costs[0] <= bound
    assert np.linalg.norm(kept[0, :2] - TOOL_TRUTH[:2]) < 5e-4


def test_kept_answers_explain_the_pokes_and_are_distinct(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Two pokes and prior-wide starts: each kept answer is a valid grasp under the bound, apart from the others."""
    pokes = _pokes(wrench, probe, 2, 1)
    cfg = MultiScopeConfig()
    rc = cfg.refine
    estimate = refine_pair(wrench, probe, pokes, TRUTH, [TRUTH], rc)
    rng = np.random.default_rng(5)
    starts = TRUTH + rng.uniform(-1, 1, (12, 6)) * np.array([0.02, 0.02, 0.5, 0.005, 0.005, 0.3])
    first = np.concatenate([estimate.tool, estimate.probe])
    answers, costs = competing_answers((wrench, probe), pokes, first, estimate.cost, starts, rc, cfg.gripper)
    np.testing.assert_array_equal(answers[0], first)
    assert np.all(costs[1:] <= rc.retry_cost_per_poke * len(pokes))
    for i in range(len(answers)):
        for j in range(i):
            apart = np.hypot(*(answers[i, :2] - answers[j, :2])) >= rc.answer_merge[0]
            turned = abs(wrap_angle(answers[i, 2] - answers[j, 2])) >= rc.answer_merge[1]
            assert apart or turned


def test_the_search_is_off_by_default_and_changes_no_estimate(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``refine.answer_starts`` 0: no answers. On (after the second poke): the reported pair first, and the filter's
    means and particles after the third poke the same as without (the starts come from their own generator)."""
    base = dataclasses.replace(MultiScopeConfig(), n_scope_steps=8)
    on = dataclasses.replace(base, refine=RefineConfig(answer_starts=4, answer_min_pokes=2, answer_max_pokes=2))
    pokes = _pokes(wrench, probe, 3, 3)
    plain, searched = (MultiScope(wrench, probe, c, np.random.default_rng(0)) for c in (base, on))
    a, b = [plain.update(p) for p in pokes], [searched.update(p) for p in pokes]
    assert all(len(r.answers) == 0 and len(r.answer_costs) == 0 for r in a)
    assert len(b[1].answers) >= 1 and b[1].refinement["applied"] == 1.0 and len(b[2].answers) == 0
    np.testing.assert_array_equal(b[1].answers[0], np.concatenate([b[1].tool.mean, b[1].probe.mean]))
    np.testing.assert_array_equal(a[2].tool.mean, b[2].tool.mean)
    np.testing.assert_array_equal(a[2].probe.mean, b[2].probe.mean)
    np.testing.assert_array_equal(plain.poses[0], searched.poses[0])


def test_a_pair_is_within_valid_grasps_only_where_both_objects_are(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``grasp.pair_within``: the truth pair passes; the tool 1 cm lower (3 mm through the palm) fails alone."""
    from multiscope_estimator.core.grasp import pair_within  # noqa: PLC0415

    gripper = GripperModel()
    assert pair_within((wrench, probe), TRUTH, gripper, 1e-3)
    lowered = TRUTH - np.array([0.0, 0.01, 0.0, 0.0, 0.0, 0.0])
    assert grasp_violation(wrench, lowered[None, :3], gripper).max() > 2e-3
    assert not pair_within((wrench, probe), lowered, gripper, 1e-3)
    assert pair_within((wrench, probe), lowered, gripper, 1.0)  # any violation passes a loose enough tolerance


CORNER_TRUTH = np.array([0.025, -0.02, np.deg2rad(-40.0)])  # near the tool prior's corner, as tuning seed 1036


def _corner_starts(wrench: ObjectModel, probe: ObjectModel) -> ContactStarts:
    cfg = MultiScopeConfig()
    return ContactStarts(wrench, probe, cfg.gripper, cfg.prior_tool, cfg.prior_probe)


def test_starts_built_from_the_pokes_hold_a_truth_at_the_prior_corner(wrench: ObjectModel, probe: ObjectModel) -> None:
    """From three analytic pokes the pokes' own starts include one within 1 mm and 1 deg of a truth 3.2 cm and 40 deg
    from the prior's centre (the tool's valid grasp), with the probe's tip where the truth has it; one poke gives none.
    """
    assert valid_grasps(wrench, CORNER_TRUTH[None], GripperModel())[0]
    pokes = _pokes(wrench, probe, 3, 1, CORNER_TRUTH)
    starts = _corner_starts(wrench, probe)
    pairs = starts(pokes, np.zeros(3), 0.0, 1e-3, 0.5)
    assert starts(pokes[:1], np.zeros(3), 0.0, 1e-3, 0.5).shape == (0, 6)
    trans = np.linalg.norm(pairs[:, :2] - CORNER_TRUTH[:2], axis=1)
    rot = np.abs(wrap_angle(pairs[:, 2] - CORNER_TRUTH[2]))
    near = np.flatnonzero((trans < 1e-3) & (rot < np.deg2rad(1.0)))
    assert len(near) > 0, (trans.min(), np.rad2deg(rot.min()))
    tip = np.array([0.0, 0.0, PROBE_TIP_OBJ[2]])
    true_tip = transform_points(se2_to_matrix(PROBE_TRUTH), tip[None])[0]
    start_tip = transform_points(se2_to_matrix(pairs[near[0], 3:]), tip[None])[0]
    assert np.linalg.norm(start_tip - true_tip) < 2e-3
    assert valid_grasps(wrench, pairs[:, :3], GripperModel()).all()


def test_starts_are_the_same_worked_tip_by_tip(
    wrench: ObjectModel, probe: ObjectModel, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With the probe lines widened as an 8 % wrench offset widens them (line_rel 0.1) more tips are kept than one
    chunk of ``TIP_CHUNK`` holds; the starts built in chunks are those built one tip at a time, the truth among them.
    """
    pokes = _pokes(wrench, probe, 3, 1, CORNER_TRUTH)
    starts = _corner_starts(wrench, probe)
    assert len(starts.tips(pokes, np.zeros(3), 0.1, 1e-3)) > 2 * contact_starts.TIP_CHUNK
    chunked = starts(pokes, np.zeros(3), 0.1, 1e-3, 0.5)
    monkeypatch.setattr(contact_starts, "TIP_CHUNK", 1)
    assert np.array_equal(starts(pokes, np.zeros(3), 0.1, 1e-3, 0.5), chunked)
    trans = np.linalg.norm(chunked[:, :2] - CORNER_TRUTH[:2], axis=1)
    rot = np.abs(wrap_angle(chunked[:, 2] - CORNER_TRUTH[2]))
    assert ((trans < 1e-3) & (rot < np.deg2rad(1.0))).any(), (trans.min(), np.rad2deg(rot.min()))


def test_the_pokes_own_starts_find_what_the_filter_missed(wrench: ObjectModel, probe: ObjectModel) -> None:
    """From the prior's centre (3.2 cm and 40 deg off) the local polish stays centimetres off; with the starts the
    pokes build it ends within 1 mm of the truth, at a lower cost. Started at the truth the pokes are explained: with
    a bound on the cost per poke (``contact_cost_per_poke`` 0.15) the starts are not built; the default (0) builds
    them at every update."""
    pokes = _pokes(wrench, probe, 4, 1, CORNER_TRUTH)
    starts, calls = _corner_starts(wrench, probe), []

    def draw(p: list[Poke], probe_ref: np.ndarray, line_rel: float) -> np.ndarray:
        calls.append(len(p))
        return starts(p, probe_ref, line_rel, 1e-3, 0.5)

    centre = np.concatenate([np.zeros(3), PROBE_TRUTH])
    cfg, gripper = RefineConfig(), GripperModel()
    local = refine_pair(wrench, probe, pokes, centre, [centre], cfg, None, gripper)
    found = refine_pair(wrench, probe, pokes, centre, [centre], cfg, None, gripper, draw_contact=draw)
    assert np.linalg.norm(local.tool[:2] - CORNER_TRUTH[:2]) > 1e-2
    assert calls == [4] and found.retried and found.cost < local.cost
    # within 1 mm and 1.5 deg: polished from the truth itself the model's optimum is 0.4 mm and 0.7 deg away here
    assert np.linalg.norm(found.tool[:2] - CORNER_TRUTH[:2]) < 1e-3, found.tool
    assert abs(wrap_angle(found.tool[2] - CORNER_TRUTH[2])) < np.deg2rad(1.5), found.tool
    truth = np.concatenate([CORNER_TRUTH, PROBE_TRUTH])
    gated = RefineConfig(contact_cost_per_poke=0.15)
    refine_pair(wrench, probe, pokes, truth, [truth], gated, None, gripper, draw_contact=draw)
    assert calls == [4]
    refine_pair(wrench, probe, pokes, truth, [truth], cfg, None, gripper, draw_contact=draw)
    assert calls == [4, 4]


def test_screened_contact_starts_find_the_same_in_fewer_evaluations(wrench: ObjectModel, probe: ObjectModel) -> None:
    """Polishing in full only the 2 of 8 pokes' starts that a short pass takes lowest ends where polishing all 8
    does (the truth 3.2 cm and 40 deg from the prior's centre), in fewer evaluations (762 of 1021); a keep of at
    least the starts' number is the same run as no screen."""
    pokes = _pokes(wrench, probe, 4, 1, CORNER_TRUTH)
    starts = _corner_starts(wrench, probe)

    def draw(p: list[Poke], probe_ref: np.ndarray, line_rel: float) -> np.ndarray:
        return starts(p, probe_ref, line_rel, 1e-3, 0.5)

    centre = np.concatenate([np.zeros(3), PROBE_TRUTH])
    gripper = GripperModel()

    def run(keep: int) -> tuple[np.ndarray, int]:
        cfg = RefineConfig(contact_starts=8, contact_keep=keep)
        got = refine_pair(wrench, probe, pokes, centre, [centre], cfg, None, gripper, draw_contact=draw)
        return np.concatenate([got.tool, got.probe]), got.evaluations

    every, every_evaluations = run(0)
    screened, screened_evaluations = run(2)
    assert np.linalg.norm(screened[:2] - CORNER_TRUTH[:2]) < 1e-3, screened
    assert np.allclose(screened, every, atol=1e-6)
    assert screened_evaluations < 0.85 * every_evaluations, (screened_evaluations, every_evaluations)
    assert np.array_equal(run(8)[0], every)
    with pytest.raises(ValueError, match="start counts"):
        RefineConfig(contact_keep=-1)


def test_stacked_residuals_equal_each_poke_alone(wrench: ObjectModel, probe: ObjectModel) -> None:
    """The polish evaluates all pokes at once, their samples padded to the longest row: each poke's two residuals
    must equal those of a problem that holds that poke alone (no padding), at pairs around the truth. Fails when
    the stack's rows are mixed up (one poke's samples against another's wrench)."""
    from multiscope_estimator.core.polish_problem import PolishProblem  # noqa: PLC0415  (the residual model itself)

    pokes = _pokes(wrench, probe, 4, 3)
    cfg = RefineConfig(estimate_line_rel=False, sigma_line_rel=0.05)  # one line tolerance for every problem
    truth = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
    rng = np.random.default_rng(5)
    x = truth + rng.normal(0.0, [1e-3, 1e-3, 0.01, 5e-4, 5e-4, 0.005], size=(5, 6))
    stacked = PolishProblem(wrench, probe, pokes, truth, cfg)
    stacked.select(truth)
    distinct = [len(np.unique(row, axis=0)) for row in stacked.samples]
    assert min(distinct) < stacked.samples.shape[1]  # rows of different lengths: the padding is exercised
    together = stacked.batch(x)
    for p, poke in enumerate(pokes):
        alone = PolishProblem(wrench, probe, [poke], truth, cfg)
        alone.select(truth)
        np.testing.assert_allclose(together[:, 2 * p : 2 * p + 2], alone.batch(x)[:, :2], rtol=1e-12, atol=1e-12)


def test_the_jacobian_reuses_the_residuals_only_at_their_pair_and_samples(
    wrench: ObjectModel, probe: ObjectModel
) -> None:
    """``PolishProblem.jacobian`` takes the point's own row from the last ``residuals`` where the pair is the same.

    It must equal the Jacobian of a fresh problem (which evaluates the point in its batch) bit for bit, after a
    ``residuals`` at that pair, at another pair, and after ``select`` moved the samples. Fails when a stale row is
    reused (seen: the equality after the ``select`` fails when ``select`` keeps the last residuals)."""
    pokes = _pokes(wrench, probe, 3, 4)
    truth = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
    x = truth + np.array([1e-3, -1e-3, 0.02, 5e-4, 0.0, -0.01])
    y = truth - np.array([6e-3, 3e-3, 0.15, 0.0, 5e-4, 0.0])

    def fresh(at: np.ndarray, selected_at: np.ndarray) -> np.ndarray:
        problem = PolishProblem(wrench, probe, pokes, truth, RefineConfig())
        problem.select(selected_at)
        return problem.jacobian(at)

    problem = PolishProblem(wrench, probe, pokes, truth, RefineConfig())
    problem.select(truth)
    problem.residuals(x)
    before = problem.evaluations
    assert np.array_equal(problem.jacobian(x), fresh(x, truth))
    assert problem.evaluations - before == 6  # the point itself was not evaluated again
    problem.residuals(y)
    assert np.array_equal(problem.jacobian(x), fresh(x, truth))
    problem.residuals(x)
    kept = problem.samples
    problem.select(y)  # other samples: the kept residuals are stale
    assert kept.shape != problem.samples.shape or not np.array_equal(kept, problem.samples)
    assert np.array_equal(problem.jacobian(x), fresh(x, y))


def _numpy_errors(problem: PolishProblem, x: np.ndarray) -> tuple[np.ndarray, ...]:
    """The polish's per-sample SDF, e and line tolerances as plain numpy broadcasts (the compiled kernel's answer)."""
    cfg, sdf = problem.cfg, problem.tool.sdf
    t_T_p, ee_T_tool, ee_T_probe = problem._placed(x)
    q = transform_points(t_T_p, problem.samples[None])  # (m, P, S, 3) tool frame
    q_ee = transform_points(ee_T_tool[:, None], q)
    p_ee = transform_points(ee_T_probe[:, None], problem.samples[None])
    tool_w, probe_w = problem.wrench[:, None, 0], problem.wrench[:, None, 1]  # (P, 1, 6)

    def distance(points: np.ndarray, w: np.ndarray) -> np.ndarray:
        return np.linalg.norm(w[..., 3:] - np.cross(points, w[..., :3]), axis=-1) / np.linalg.norm(w[..., :3], axis=-1)

    def sigma(points: np.ndarray, w: np.ndarray) -> np.ndarray:
        lever = np.linalg.norm(w[..., 3:], axis=-1) / np.linalg.norm(w[..., :3], axis=-1)
        spread = np.sqrt(2.0) * problem.line_rel * np.hypot(lever, np.linalg.norm(points, axis=-1))
        return np.hypot(cfg.sigma_line_m, spread)

    d = sdf(q)
    st, sp = sigma(q_ee, tool_w), sigma(p_ee, probe_w)
    e = (d / cfg.sigma_gap_m) ** 2 + (distance(q_ee, tool_w) / st) ** 2 + (distance(p_ee, probe_w) / sp) ** 2
    normal = np.einsum("mij,mpsj->mpsi", ee_T_tool[:, :3, :3], sdf.gradient(q))
    f = tool_w[..., :3]
    f_in = -np.sum(normal * f, axis=-1)
    f_perp = np.linalg.norm(f + f_in[..., None] * normal, axis=-1)
    e += (np.maximum(0.0, f_perp - cfg.mu * f_in) / np.linalg.norm(f, axis=-1) / cfg.sigma_friction) ** 2
    return d, e, st, sp


def test_compiled_contact_errors_equal_the_numpy_broadcasts(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``contact_errors`` (one compiled loop over pairs, pokes and samples) equals the same model as numpy broadcasts
    (the SDF grid's own lookups, ``np.cross``, norms) at pairs about the truth, with and without a wrench offset in
    the line tolerance, including samples far outside the tool's grid. Fails when a term or a frame is wrong (seen:
    the probe's line measured from the tool's EE)."""
    from multiscope_estimator.core.contact_errors import contact_errors  # noqa: PLC0415

    pokes = _offset(_pokes(wrench, probe, 4, 6), 0.05, np.random.default_rng(2))
    truth = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
    x = truth + np.random.default_rng(3).normal(0.0, [3e-3, 3e-3, 0.05, 1e-3, 1e-3, 0.02], size=(6, 6))
    x[-1, :2] += 0.5  # the tool half a metre off: every sample beyond the grid
    for rel in (0.0, 0.05):
        problem = PolishProblem(wrench, probe, pokes, truth, RefineConfig(estimate_line_rel=False, sigma_line_rel=rel))
        problem.select(truth)
        cfg = problem.cfg
        tolerances = (cfg.sigma_gap_m, cfg.sigma_line_m, problem.line_rel, cfg.mu, cfg.sigma_friction)
        got = contact_errors(problem.tool.sdf, *problem._placed(x), problem.samples, problem.wrench, tolerances)
        want = _numpy_errors(problem, x)
        assert got.shape == (4, *want[0].shape)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_allclose(g, np.broadcast_to(w, g.shape), rtol=1e-10, atol=1e-12)
    assert np.all(got[0][-1] > 0.4)  # the far pair's samples really were beyond the grid


def test_line_distance_is_the_distance_to_the_wrenchs_line_of_action() -> None:
    """A force f through r0 (torque r0 x f): ``line_distance`` of points equals |(q - r0) x f| / |f|, the
    point-to-line distance of geometry, for a stack of wrenches against a stack of points (one line per row)."""
    from multiscope_estimator.core.lines import line_distance  # noqa: PLC0415

    rng = np.random.default_rng(8)
    r0, f = rng.normal(size=(5, 1, 3)), rng.normal(size=(5, 1, 3))
    q = rng.normal(size=(5, 7, 3))
    want = np.linalg.norm(np.cross(q - r0, f), axis=-1) / np.linalg.norm(f, axis=-1)
    got = line_distance(q, np.concatenate([f, np.cross(r0, f)], axis=-1))
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-14)
    assert line_distance(q[0, 0], np.zeros(6)) == pytest.approx(0.0)  # no force: no line, and no division by 0
