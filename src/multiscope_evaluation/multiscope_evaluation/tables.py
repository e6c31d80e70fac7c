"""Markdown table pieces of the accuracy summaries, shared by BENCHMARKS.md's sections (``report``, ``cell_report``)."""

from __future__ import annotations

from typing import Any

RANDOM_HEAD = (
    "| tool | action sets | planned | tool trans (cm) | median | no data | tool rot (deg) | mean abs | no data "
    "| probe trans (cm) | median | no data | task success | no data | converged | search failure | ambiguity "
    "| tool observability (mm) |"
)


def mean_std(m: float, s: float) -> str:
    """``mean ± std`` to two decimals."""
    return f"{m:.2f} ± {s:.2f}"


def _rate(stats: dict[str, Any], key: str) -> str:
    rate = stats.get(key)
    return "-" if rate is None else f"{round(rate * stats['trials'])}/{stats['trials']}"


def stat_cells(stats: dict[str, Any]) -> list[str]:
    """Estimate beside the no-data baseline for both objects, then task success (ours, no data)."""
    return [
        mean_std(stats["tool_trans_cm_mean"], stats["tool_trans_cm_std"]),
        f"{stats['tool_trans_cm_median']:.2f}",
        f"{stats['null_tool_trans_cm_mean']:.2f}",
        mean_std(stats["tool_rot_deg_mean"], stats["tool_rot_deg_std"]),
        f"{stats['tool_abs_rot_deg_mean']:.2f}",
        f"{stats['null_tool_abs_rot_deg_mean']:.2f}",
        mean_std(stats["probe_trans_cm_mean"], stats["probe_trans_cm_std"]),
        f"{stats['probe_trans_cm_median']:.2f}",
        f"{stats['null_probe_trans_cm_mean']:.2f}",
        _rate(stats, "task_success_rate"),
        _rate(stats, "null_task_success_rate"),
    ]


def random_truth_rows(proto: dict[str, Any]) -> list[str]:
    """One row per tool of a random-truth protocol's summaries (``RANDOM_HEAD``'s columns)."""
    lines = []
    for tool, st in proto.items():
        planned = f"{st['planning_success_rate']:.0%}"
        if st["trials"] == 0:
            lines.append(f"| {tool} | {st['action_sets']} | {planned} |" + " - |" * 15)
            continue
        d = st["diagnosis"]
        cells = [str(st["action_sets"]), planned, *stat_cells(st), str(d["converged"]), str(d["search_failure"])]
        lines.append(f"| {tool} | {' | '.join([*cells, str(d['ambiguity']), _observability(st)])} |")
    return lines


def _observability(stats: dict[str, Any]) -> str:
    """Median linearised tool std of the runs' pokes (mm), with the count of runs where the tool is unobservable."""
    obs = stats.get("observability")
    if not obs:
        return "-"
    median = obs["tool_worst_std_mm_median"]
    text = "-" if median is None else f"{median:.2f}"
    return text + (f" ({obs['unobservable']} unobservable)" if obs["unobservable"] else "")
