"""Evaluation: the FCL task check against the jaw's geometry, and the quick accuracy suite end to end."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from multiscope_evaluation.task import JAW_HALF_WIDTH, SCREW_SIDE, task_success


def test_task_tolerance_is_the_jaw_clearance() -> None:
    clearance = JAW_HALF_WIDTH - SCREW_SIDE / 2  # 12.7 / 2 - 8.9 / 2 = 1.9 mm a side (paper Sec. V-D)
    assert clearance == pytest.approx(1.9e-3)
    assert task_success(np.zeros(3), np.zeros(3))
    for sign in (-1.0, 1.0):
        assert task_success(np.array([sign * (clearance - 2e-4), 0.0, 0.0]), np.zeros(3))
        assert not task_success(np.array([sign * (clearance + 2e-4), 0.0, 0.0]), np.zeros(3))


def test_task_errors_along_the_approach_and_gross_misses() -> None:
    # an error along the jaw axis only changes how deep the head sits: 3 mm either way is fine
    assert task_success(np.array([0.0, 0.003, 0.0]), np.zeros(3))
    assert task_success(np.array([0.0, -0.003, 0.0]), np.zeros(3))
    # far off sideways: no collision at all, but the head is not in the jaw
    assert not task_success(np.array([0.05, 0.0, 0.0]), np.zeros(3))
    # a rotation about the grasp point swings the jaw, 83 mm away, sideways: 2 deg is 2.9 mm at the jaw
    assert not task_success(np.array([0.0, 0.0, np.deg2rad(2.0)]), np.zeros(3))
    # the check is relative: the same error on a displaced truth gives the same answer
    truth = np.array([0.01, -0.005, 0.2])
    assert task_success(truth + np.array([0.001, 0.0, 0.0]), truth) == task_success(
        np.array([0.001, 0.0, 0.0]), np.zeros(3)
    )


def test_diagnosis_classes() -> None:
    from multiscope_evaluation.trials import diagnose  # noqa: PLC0415

    good = {"tool_trans_cm": 0.2, "tool_rot_deg": -1.0, "probe_trans_cm": 0.1, "probe_rot_deg": 1.4}
    assert diagnose(good, truth_score=5.0, estimate_score=1.0) == "converged"
    bad = {**good, "probe_rot_deg": 1.6}  # one object outside the bound is enough
    assert diagnose(bad, truth_score=1.0, estimate_score=5.0) == "search_failure"
    assert diagnose(bad, truth_score=5.0, estimate_score=1.0) == "ambiguity"
    assert diagnose(bad, truth_score=2.0, estimate_score=2.0) == "ambiguity"


@pytest.mark.slow
def test_trials_on_a_dask_cluster_equal_trials_in_process() -> None:
    """Two filter seeds of one random-truth run (two pokes each), on a 2-worker LocalCluster and in this process."""
    from multiscope_evaluation.runner import run_two_stage  # noqa: PLC0415
    from multiscope_evaluation.trials import Trial, estimate, random_truth_run, simulate  # noqa: PLC0415

    run = random_truth_run("wrench", 1000)
    trials = [(Trial(run, seed, actions=(0, 1), group="random_truth"), 0) for seed in (0, 1)]
    results = [run_two_stage(simulate, [run], estimate, trials, workers=w, in_process=w is None) for w in (2, None)]
    (dask_pokes, dask_records), (local_pokes, local_records) = results

    def strip(rec: dict) -> dict:  # update times are wall clock
        return {**rec, "per_action": [{k: v for k, v in a.items() if k != "update_s"} for a in rec["per_action"]]}

    assert len(dask_pokes[0].pokes) == len(local_pokes[0].pokes) == 5
    assert [strip(r) for r in dask_records] == [strip(r) for r in local_records]
    # the seeds differ, the ways do not: after the first poke (not polished, ``refine.min_pokes`` 2) the filter's own
    # mean; the final estimates may agree, as the polish's starts built from the pokes are the same for both seeds
    first = [r["per_action"][0]["tool_trans_cm"] for r in dask_records]
    assert first[0] != first[1]


@pytest.mark.slow
def test_quick_accuracy_benchmark_runs(tmp_path: Path) -> None:
    from multiscope_bringup import cli  # noqa: PLC0415

    assert cli.main(["benchmark", "accuracy", "--quick", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "accuracy_quick.json").read_text())
    honest = doc["protocols"]["random_truth"]["tools"]["wrench"]
    for key in ("tool_trans_cm_mean", "tool_trans_cm_median", "tool_abs_rot_deg_mean", "probe_trans_cm_mean"):
        assert np.isfinite(honest[key])
    assert honest["planning_success_rate"] == 1.0
    assert sum(honest["diagnosis"].values()) == honest["trials"] == 2
    # relative to the no-data baseline of the same trials (truths away from the prior centre): a do-nothing
    # estimator scores exactly the baseline and fails this. Measured at 03ccbd8: tool 0.030 cm against 1.42 (0.021 x),
    # probe 0.17 against 0.75 cm (0.23 x), both tasks done; bounds about 60 % over those
    assert honest["tool_trans_cm_mean"] <= min(0.05, 0.035 * honest["null_tool_trans_cm_mean"]), honest
    assert honest["probe_trans_cm_mean"] <= 0.35 * honest["null_probe_trans_cm_mean"], honest
    assert honest["task_success_rate"] == 1.0, honest
    assert {"tools", "loss_ablation", "action_ablation", "clp_init"} <= set(doc)
    assert all((tmp_path / f).exists() for f in doc["figures"])
    # per-trial records carry every action's errors and the baseline
    planned = [r for r in doc["records"] if r["planned"]]
    assert all(len(r["per_action"]) == len(r["actions_used"]) and "null_tool_trans_cm" in r for r in planned)


@pytest.mark.slow
@pytest.mark.parametrize("sim_seed", [1000, 1001])  # tuning seeds, random truth
def test_auto_stops_when_the_estimate_is_good_and_before_the_cap(sim_seed: int) -> None:
    """``auto`` ends a run at the stopping rule, and the rule says stop only once the estimate does the task.

    Measured at 03ccbd8 (seeds 1000-1002): every run stopped at its 4th poke (``settle_pokes``), the tool 0.023,
    0.055, 0.063 cm off with the task a success, where after 1-2 pokes it was 0.27-2.2 cm off. Bounds: the stop
    before the cap of ``MAX_POKES``, the task a success at it and the tool within 0.1 cm (the worst measured with
    about 60 % margin); a rule that stopped at once, or never, fails.
    """
    from multiscope_evaluation.policies import MAX_POKES, policy_run  # noqa: PLC0415

    rows = policy_run(("wrench", "auto", sim_seed, 0))
    assert rows[-1]["stop"] and len(rows) < MAX_POKES, [(r["tool_trans_cm"], r["stop"]) for r in rows]
    assert not any(r["stop"] for r in rows[:-1])  # it stopped at the first stop
    assert rows[-1]["task_success"] and rows[-1]["tool_trans_cm"] <= 0.1, rows[-1]


def test_a_tuning_candidates_loss_switches_survive_the_trials_loss_row() -> None:
    """A candidate that turns a loss off keeps it off under the default "full" row, and an ablation row still
    turns losses off on top of it (the row once overrode the candidate: such candidates ran with every loss)."""
    import dataclasses  # noqa: PLC0415

    from multiscope_estimator.core.filter.config import MultiScopeConfig  # noqa: PLC0415
    from multiscope_evaluation.trials import _config  # noqa: PLC0415

    base = MultiScopeConfig()
    no_m = dataclasses.replace(base, losses=dataclasses.replace(base.losses, use_m=False))
    assert not _config("full", no_m).losses.use_m
    assert _config("full", no_m).losses.use_gamma
    assert _config("full", base).losses.use_m
    only_c = _config("L_C", no_m).losses
    switches = (only_c.use_c, only_c.use_p, only_c.use_f, only_c.use_gamma, only_c.use_m)
    assert switches == (True, False, False, False, False)


def test_competing_answers_are_counted_against_the_truth() -> None:
    """``answers.summarise`` on hand-made rows: distances from the truth by hand (cm), the estimate first."""
    from multiscope_evaluation.answers import summarise, table_rows  # noqa: PLC0415
    from multiscope_evaluation.trials import random_truth_run  # noqa: PLC0415

    truth = np.asarray(random_truth_run("wrench", 1000).truth)
    at = [
        truth + np.array([0.005, 0.0, 0.0]),
        truth + np.array([0.0, 0.0005, 0.1]),
    ]  # 0.5 cm off (the estimate), 0.05 cm off
    two = {"seed": 1000, "rows": [{}, {"tool_answers": [list(p) for p in at], "answer_costs": [0.5, 1.0]}]}
    one = {
        "seed": 1000,
        "rows": [{}, {"tool_answers": [list(truth + np.array([0.003, 0.004, 0.0]))], "answer_costs": [0.2]}],
    }
    searched_no = {"seed": 1000, "rows": [{}, {}]}
    (row,) = summarise([two, one, searched_no], 2)
    assert row["runs"] == 2 and row["with_competing_answer"] == 1
    assert row["farthest_cm_median"] == pytest.approx(np.hypot(0.5, 0.05))
    assert row["an_answer_nearer_truth"] == 1 and row["cheapest_answer_nearer_truth"] == 0  # the estimate is cheaper
    assert row["estimate_cm_mean"] == pytest.approx((0.5 + 0.5) / 2)
    assert len(table_rows([row])) == 3


def test_a_stamped_record_is_appended_as_one_json_line(tmp_path: Path) -> None:
    """``append_stamped``: each call adds one line with the commit, machine and date beside the fields."""
    from multiscope_estimator.bench.provenance import append_stamped  # noqa: PLC0415

    path = tmp_path / "runs.jsonl"
    first = append_stamped(path, {"sets": 2})
    append_stamped(path, {"sets": 3, "date": "kept"})
    lines = [json.loads(raw) for raw in path.read_text(encoding="utf-8").splitlines()]
    assert [r["sets"] for r in lines] == [2, 3] and lines[0] == first
    assert {"commit", "machine", "date"} <= set(lines[0]) and lines[1]["date"] == "kept"


def test_a_second_policy_protocol_is_reported_beside_the_headline() -> None:
    """``policies_section``: the headline (``policies``) first, then ``policies_<sets>x<seeds>`` under its own title,
    each with its own targets; keys of another shape are not read."""
    from multiscope_evaluation.policies import MAX_POKES, policies_section  # noqa: PLC0415

    def entry(success: float, probe: bool = False) -> dict[str, object]:
        kept = {"probe_trans_cm_mean_by_pokes": [0.3] * MAX_POKES, "probe_trans_cm_median_by_pokes": [0.2] * MAX_POKES}
        return {"wrench": {"tool_trans_cm_mean_by_pokes": [0.1] * MAX_POKES,
                           "tool_trans_cm_median_by_pokes": [0.1] * MAX_POKES,
                           "task_success_rate_by_pokes": [success] * MAX_POKES, **(kept if probe else {})}}  # fmt: skip

    def meta(sets: int, seeds: int, met: bool) -> dict[str, object]:
        return {"commit": "abc", "tool": "wrench", "trials": sets, "filter_seeds": seeds,
                "targets": {"active_9_of_10_within_5": {"best_success_within_5": 0.9, "met": met}}}  # fmt: skip

    doc = {
        "policies": {"active": entry(0.9)},
        "policies_meta": meta(10, 3, True),
        "policies_30x1": {"active": entry(0.8, probe=True)},
        "policies_30x1_meta": meta(30, 1, False),
        "policies_notes": {"active": entry(0.0)},
    }
    text = "\n".join(policies_section(doc))
    head, side = text.split("### Next-poke policies beside the headline: 30 action sets x 1 filter seed\n")
    assert (
        "### Next-poke policies (random truth" in head
        and "sim seeds 0-9, the accuracy headline's truths) x 3 filter seeds" in head
    )
    assert "- active_9_of_10_within_5: met" in head and "0.10 (0.10), 90%" in head
    assert "sim seeds 0-29, 0-9 the accuracy headline's truths" in side and "policies_wrench_30x1.png" in side
    # the probe's table where the run kept the probe's errors (not in an older run's)
    assert "| active | 0.30 (0.20) |" in side and "policy (probe)" not in head
    assert "- active_9_of_10_within_5: **missed**" in side and "0.10 (0.10), 80%" in side
    assert text.count("### Next-poke policies") == 2


def test_an_accuracy_rerun_keeps_every_policy_comparison() -> None:
    """``policy_entries``: the headline's and every other protocol's comparison and meta, nothing else (the 30 x 1
    run was once dropped from BENCHMARKS.md by an accuracy rerun that kept only ``policies`` and its meta)."""
    from multiscope_evaluation.policies import policy_entries  # noqa: PLC0415

    doc = {k: {"k": k} for k in ("policies", "policies_meta", "policies_30x1", "policies_30x1_meta", "records")}
    doc["policies_notes"] = {}
    assert set(policy_entries(doc)) == {"policies", "policies_meta", "policies_30x1", "policies_30x1_meta"}
    assert policy_entries(doc)["policies_30x1"] == {"k": "policies_30x1"}


@pytest.mark.slow
def test_the_oracle_pick_executes_the_named_candidate_first(monkeypatch: pytest.MonkeyPatch) -> None:
    """``pick_poke`` / ``pick_rank`` (``diagnose poke_oracle``): at that poke the cell is handed the ranking with
    the named candidate first and the others after it in their order; at other pokes, the ranking as it is."""
    import dataclasses  # noqa: PLC0415

    import multiscope_bringup.sim_pipeline as sp  # noqa: PLC0415
    from multiscope_bringup import chooser  # noqa: PLC0415

    handed: list[np.ndarray] = []
    real = chooser.with_shifted_lines

    def spy(points: np.ndarray, *rest: Any) -> Any:
        handed.append(np.array(points))
        return real(points, *rest)

    monkeypatch.setattr(chooser, "with_shifted_lines", spy)
    base = sp.DemoSettings(policy="active", actions=2, seed=1000, execution="executor")
    sp.run_sim_demo(base, None, lambda r: None)
    sp.run_sim_demo(dataclasses.replace(base, pick_poke=1, pick_rank=3), None, lambda r: None)
    first, second, first_picked, second_picked = handed
    np.testing.assert_array_equal(first_picked, first)  # the first poke is not the picked one: as it was
    order = [3, *(i for i in range(len(second)) if i != 3)]
    np.testing.assert_array_equal(second_picked, second[order])


def test_the_poke_oracle_counts_a_trial_where_any_rank_succeeds() -> None:
    """``oracle.oracle_table`` on a hand-made comparison of 3 ranks at poke 2 over 2 trials: per rank its successes
    and mean error after the 2nd poke (a trial that ended after 1 poke keeps its last row), the oracle's by hand."""
    from multiscope_evaluation.oracle import oracle_section, oracle_table, rank_names  # noqa: PLC0415

    names = rank_names(2, 3)
    assert names[1] == "active:,actions=2,pick_poke=1,pick_rank=1"
    rows = {  # per rank: per trial the errors (cm) and task successes after pokes 1, 2
        names[0]: ([[1.0, 0.5], [1.0, 0.4]], [[False, False], [False, True]]),
        names[1]: ([[1.0, 0.1], [1.0, 0.6]], [[False, True], [False, False]]),
        names[2]: ([[1.0, 0.3], [0.9]], [[False, False], [False]]),
    }
    result = {
        n: {"wrench": {"tool_trans_cm_by_trial_by_pokes": cm, "task_success_by_trial_by_pokes": ok}}
        for n, (cm, ok) in rows.items()
    }
    table = oracle_table(result, [1500, 1501], 2, 3)
    assert table["success_by_rank"] == [1, 1, 0]
    np.testing.assert_allclose(table["tool_cm_mean_by_rank"], [0.45, 0.35, 0.6])
    assert table["per_trial"] == {"1500": ".+.", "1501": "+.."}
    assert table["oracle_success"] == 2  # each trial has a rank that succeeds, though no one rank does in both
    assert table["oracle_tool_cm_mean"] == pytest.approx((0.1 + 0.4) / 2)
    run = {"commit": "abc", "machine": "m", "date": "d", "seeds": [1500, 1501], "poke": 2, "ranks": 3, "table": table}
    text = "\n".join(oracle_section([run]))
    assert "| oracle (the best per trial) | 2/2 | 0.25 |" in text and "1501: +.." in text
