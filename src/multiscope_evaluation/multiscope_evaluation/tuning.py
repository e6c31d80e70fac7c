"""Tuning runs: candidate filter settings on the random-truth protocol with tuning seeds only (sim seeds >= 1000).

The benchmark's action sets are sim seeds 0-9; tuning never sees them (``TUNING_SEED_BASE``). One table row per
candidate: tool and probe errors beside the no-data baseline, task success, diagnosis counts.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from multiscope_bringup.sim_pipeline import DemoSettings
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_evaluation.accuracy import summarise
from multiscope_evaluation.runner import run_two_stage
from multiscope_evaluation.seeds import TUNING_SEED_BASE
from multiscope_evaluation.trials import Trial, estimate, random_truth_run, simulate


def run_tuning(
    candidates: dict[str, MultiScopeConfig],
    tools: Sequence[str] = ("wrench", "hex_key", "pawl", "gear"),
    action_sets: int = 4,
    filter_seeds: int = 2,
    workers: int | None = None,
    turn_tool: bool = DemoSettings.turn_tool,
    flank_every: int = DemoSettings.flank_every,
    first_set: int = 0,
) -> dict[str, dict[str, Any]]:
    """Summaries per candidate and tool (``summarise``) over the same simulated runs.

    ``turn_tool`` and ``flank_every``: the planner's settings for those runs. ``first_set``: the action sets are sim
    seeds ``TUNING_SEED_BASE + first_set`` on (a later block of tuning seeds, for a second, independent look).
    """
    if min(action_sets, filter_seeds) < 1 or first_set < 0:
        raise ValueError("action_sets and filter_seeds must be >= 1 and first_set >= 0")
    seeds = [TUNING_SEED_BASE + first_set + s for s in range(action_sets)]
    runs = [random_truth_run(tool, seed, turn_tool, flank_every) for tool in tools for seed in seeds]
    trials = [
        (Trial(run, seed, group=name, config=cfg), i)
        for name, cfg in candidates.items()
        for i, run in enumerate(runs)
        for seed in range(TUNING_SEED_BASE, TUNING_SEED_BASE + filter_seeds)
    ]
    _, records = run_two_stage(simulate, runs, estimate, trials, workers=workers, desc="tuning")
    out: dict[str, dict[str, Any]] = {}
    for name in candidates:
        out[name] = {t: summarise([r for r in records if r["group"] == name and r["tool"] == t]) for t in tools}
    return out


def tuning_table(result: dict[str, dict[str, Any]]) -> list[str]:
    """One line per candidate and tool: tool cm (no data), |rot| deg, probe cm (no data), success, diagnosis."""
    lines = [
        "candidate | tool | tool cm (no data) | tool abs rot (deg) | probe cm (no data) | task | conv/search/ambig "
        "(ambig. decided by memory) | ESS min / final | tool std cm (error / std) | memory drops / trial"
    ]
    for name, tools in result.items():
        for tool, st in tools.items():
            if not st.get("trials"):
                lines.append(f"{name} | {tool} | no planned trials")
                continue
            d = st["diagnosis"]
            rate = st.get("task_success_rate")
            lines.append(
                f"{name} | {tool} | {st['tool_trans_cm_mean']:.2f} ({st['null_tool_trans_cm_mean']:.2f}) | "
                f"{st['tool_abs_rot_deg_mean']:.2f} | {st['probe_trans_cm_mean']:.2f} "
                f"({st['null_probe_trans_cm_mean']:.2f}) | {'-' if rate is None else f'{rate:.2f}'} | "
                f"{d['converged']}/{d['search_failure']}/{d['ambiguity']} "
                f"({st.get('ambiguity_truth_better_without_memory', '-')}) | {_selection(st)} | "
                f"{_float(st.get('memory_drops_mean'))}"
            )
    return lines


def _float(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def _selection(st: dict[str, Any]) -> str:
    sel = st.get("selection")
    if not sel:
        return "-"
    return (
        f"{sel['ess_min']:.1f} / {sel['ess_final']:.1f} | {sel['tool_std_cm']:.3f} ({sel['tool_error_over_std']:.1f})"
    )
