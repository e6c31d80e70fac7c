"""The polish's start pairs from the pokes (polish/starts.py) and the competing answers (polish/answers.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.geometry.grasp import (
    GripperModel,
    grasp_violation,
    valid_grasps,
)
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import se2_to_matrix, transform_points, wrap_angle
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.polish import starts as contact_starts
from multiscope_estimator.core.polish.answers import competing_answers
from multiscope_estimator.core.polish.config import RefineConfig
from multiscope_estimator.core.polish.refine import explaining_pairs, refine_pair
from multiscope_estimator.core.polish.starts import ContactStarts
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.synthetic import (
    feasible_pokes,
)

TOOL_TRUTH = np.array([0.004, -0.003, np.deg2rad(4.0)])
PROBE_TRUTH = np.array([0.001, 0.002, np.deg2rad(-2.0)])


def _pokes(tool: ObjectModel, probe: ObjectModel, n: int, seed: int, tool_truth: np.ndarray = TOOL_TRUTH) -> list[Poke]:
    """``n`` feasible analytic pokes at the true poses (``synthetic.feasible_pokes``), seeded."""
    return feasible_pokes(tool, probe, n, np.random.default_rng(seed), tool_truth, PROBE_TRUTH)


TRUTH = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
CORNER_TRUTH = np.array([0.025, -0.02, np.deg2rad(-40.0)])  # near the tool prior's corner, as tuning seed 1036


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
    from multiscope_estimator.core.geometry.grasp import pair_within  # noqa: PLC0415

    gripper = GripperModel()
    assert pair_within((wrench, probe), TRUTH, gripper, 1e-3)
    lowered = TRUTH - np.array([0.0, 0.01, 0.0, 0.0, 0.0, 0.0])
    assert grasp_violation(wrench, lowered[None, :3], gripper).max() > 2e-3
    assert not pair_within((wrench, probe), lowered, gripper, 1e-3)
    assert pair_within((wrench, probe), lowered, gripper, 1.0)  # any violation passes a loose enough tolerance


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
