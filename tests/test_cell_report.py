"""The cell protocol's summaries, judged targets and merges, on hand-made trial records (no simulation)."""

from __future__ import annotations

from typing import Any

from multiscope_evaluation.accuracy import summarise
from multiscope_evaluation.cell import DEVIATIONS, EXECUTION, SWEEP_MM, execution_of, plan_jobs, summarise_cell
from multiscope_evaluation.cell_report import judge_cell, merge
from multiscope_evaluation.trials import METRICS


def _record(tool: str, group: str, sim_seed: int, seed: int, tool_cm: float, probe_cm: float = 0.05) -> dict[str, Any]:
    errors = {"tool_trans_cm": tool_cm, "tool_rot_deg": 0.2, "probe_trans_cm": probe_cm, "probe_rot_deg": 0.5}
    return {
        "group": group, "tool": tool, "seed": seed, "sim_seed": sim_seed, "truth": [0.0, 0.0, 0.0],
        "probe_truth": [0.0, 0.0, 0.0], "planned": True, "planner_fallbacks": 0,
        "per_action": [{"action": k, "update_s": 0.5, **errors} for k in range(5)],
        **errors, **{f"null_{k}": 2.0 for k in METRICS}, "diagnosis": "converged",
        "score_estimate": 0.1, "score_truth": 0.1, "score_estimate_no_memory": 0.0, "score_truth_no_memory": 0.0,
        **({"task_success": tool_cm < 0.19, "null_task_success": False} if tool == "wrench" else {}),
    }  # fmt: skip


def _wrench_run(cell_cm: float, execution_cm: float = 0.05) -> list[dict[str, Any]]:
    recs = [_record("wrench", g, s, f, cm) for g, cm in (("cell", cell_cm), ("ideal", 0.01))
            for s in range(10) for f in range(3)]  # fmt: skip
    recs += [_record("wrench", d, s, 0, 0.015) for d in DEVIATIONS for s in range(10)]
    recs += [_record("wrench", EXECUTION, s, 0, execution_cm) for s in range(10)]
    recs += [_record("wrench", f"sweep:{mm:g}", s, 0, 0.02 * (1 + mm)) for mm in SWEEP_MM for s in range(10)]
    return recs


def test_the_wrench_targets_are_judged_against_the_issue() -> None:
    good = summarise_cell(summarise, _wrench_run(0.1))
    targets = judge_cell(good)
    assert targets["wrench"]["met"] and targets["wrench_probe"]["met"] and targets["wrench_planning"]["met"]
    assert targets["deviation_friction"]["met"]  # 0.015 cm against 0.01 cm ideal: 1.5x
    assert not targets["deviation_execution"]["met"]  # 0.05 cm against 0.01 cm: 5x
    assert judge_cell(summarise_cell(summarise, _wrench_run(0.1, 0.015)))["deviation_execution"]["met"]
    assert [s["residual_mm"] for s in good["base_residual_sweep"]] == list(SWEEP_MM)
    bad = judge_cell(summarise_cell(summarise, _wrench_run(0.35)))
    assert not bad["wrench"]["met"]  # 0.35 cm > 0.30 cm (and the task fails)


def test_a_later_run_of_other_tools_keeps_the_wrench() -> None:
    first = summarise_cell(summarise, _wrench_run(0.1))
    first["runs"] = [{"tools": ["wrench"], "commit": "a"}]
    hex_key = [_record("hex_key", g, s, 0, 0.2) for g in ("cell", "ideal") for s in range(10)]
    second = summarise_cell(summarise, hex_key)
    second["runs"] = [{"tools": ["hex_key"], "commit": "b"}]
    merged = merge(first, second, summarise)
    assert list(merged["tools"]) == ["wrench", "hex_key"]
    assert merged["tools"]["wrench"]["tool_trans_cm_mean"] == first["tools"]["wrench"]["tool_trans_cm_mean"]
    assert merged["deviations"] == first["deviations"] and [r["commit"] for r in merged["runs"]] == ["a", "b"]
    assert judge_cell(merged)["hex_key"]["met"]  # 0.2 cm against the paper's simulated 0.31 cm


def test_the_executor_makes_the_pokes_where_the_cell_is_measured() -> None:
    """cell, the sweep and the execution deviation run the executor; ideal and each other deviation the oracle."""
    jobs = plan_jobs(["wrench"], 2, 1, 1)
    by_group = {(name, mm >= 0): execution_of(name) for _, name, _, _, mm in jobs}
    assert by_group[("cell", False)] == by_group[("cell", True)] == by_group[(EXECUTION, False)] == "executor"
    assert by_group[("ideal", False)] == "oracle"
    assert {by_group[(d, False)] for d in DEVIATIONS} == {"oracle"}
