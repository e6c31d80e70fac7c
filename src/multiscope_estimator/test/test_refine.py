"""The least-squares polish (``core/polish/refine.py``) on analytic pokes whose true in-hand poses are known."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.geometry.grasp import (
    GripperModel,
    PriorRange,
    grasp_violation,
    sample_valid_grasps,
)
from multiscope_estimator.core.geometry.lines import line_sigma
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import wrap_angle
from multiscope_estimator.core.polish.config import RefineConfig
from multiscope_estimator.core.polish.problem import PolishProblem
from multiscope_estimator.core.polish.refine import refine_pair
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.synthetic import (
    feasible_pokes,
    offset_wrenches,
)

TOOL_TRUTH = np.array([0.004, -0.003, np.deg2rad(4.0)])
PROBE_TRUTH = np.array([0.001, 0.002, np.deg2rad(-2.0)])


def _pokes(tool: ObjectModel, probe: ObjectModel, n: int, seed: int, tool_truth: np.ndarray = TOOL_TRUTH) -> list[Poke]:
    """``n`` feasible analytic pokes at the true poses (``synthetic.feasible_pokes``), seeded."""
    return feasible_pokes(tool, probe, n, np.random.default_rng(seed), tool_truth, PROBE_TRUTH)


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
    noisy = offset_wrenches(clean, 0.05, np.random.default_rng(7))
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
        problem = PolishProblem(wrench, probe, offset_wrenches(clean, 0.05, rng), TRUTH, fixed)
        problem.select(TRUTH)
        costs.append(problem.cost(TRUTH))
        expected.append(problem.noise_cost(TRUTH))
    assert 1.0 < np.mean(expected) / np.mean(costs) < 1.5
    assert PolishProblem(wrench, probe, clean, TRUTH, RefineConfig()).noise_cost(TRUTH) == 0.0
    searched = []

    def draw_pairs(n: int) -> np.ndarray:
        searched.append(n)
        return np.tile(TRUTH, (n, 1))

    noisy = offset_wrenches(clean, 0.05, np.random.default_rng(3))
    cfg = RefineConfig()  # noise_allowance on
    result = refine_pair(wrench, probe, noisy, TRUTH, [TRUTH], cfg, draw_pairs=draw_pairs)
    assert result.cost > cfg.retry_cost_per_poke * len(noisy)  # the bound alone would search
    assert searched == [] and result.noise_cost == PolishProblem(wrench, probe, noisy, TRUTH, cfg).noise_cost(
        np.concatenate([result.tool, result.probe])
    )
    refine_pair(wrench, probe, noisy, TRUTH, [TRUTH], RefineConfig(noise_allowance=False), draw_pairs=draw_pairs)
    assert searched == [cfg.global_pair_starts]  # off: the bound alone


# competing answers (core/polish/answers.py): the pose pairs the pokes leave possible
TRUTH = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
