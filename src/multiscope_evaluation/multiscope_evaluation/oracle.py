"""What another choice of one active poke would give (``diagnose poke_oracle``): its candidates one at a time.

The ranking's candidates are tried one at a time at poke K, the pokes before K as the policy chose them.

A trial is a sim seed (random truth, wrench, filter seed 1000) run once per rank j: at poke K the cell tries the
ranking's candidate j first (``DemoSettings.pick_poke`` / ``pick_rank``; j = 0 is the policy itself). The "oracle"
is the best rank per trial, which needs the truth: what a perfect choice of that one poke among the first ranks
would give, and so how much of the error after K pokes is the choice of the K-th rather than what K pokes can tell.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any


def rank_names(poke: int, ranks: int) -> list[str]:
    """The policy comparison's names (``policies.policy_run``) of ranks 0..``ranks``-1 tried first at ``poke``.

    ``poke`` is 1-based: the K-th poke.
    """
    return [f"active:,actions={poke},pick_poke={poke - 1},pick_rank={j}" for j in range(ranks)]


def oracle_table(result: dict[str, Any], seeds: Sequence[int], poke: int, ranks: int) -> dict[str, Any]:
    """From ``run_policy_comparison``'s result over ``rank_names``: task success and tool error after ``poke`` pokes.

    Per rank: successes and mean tool error (cm) over the trials; per trial a string of ranks, "+" where that rank
    succeeds; the oracle's successes (some rank succeeds) and its mean of the best rank's error.
    """
    k = poke - 1

    def at_k(name: str, key: str) -> list[Any]:
        return [rows[min(k, len(rows) - 1)] for rows in result[name]["wrench"][key]]

    names = rank_names(poke, ranks)
    success = [[bool(s) for s in at_k(n, "task_success_by_trial_by_pokes")] for n in names]
    cm = [[float(c) for c in at_k(n, "tool_trans_cm_by_trial_by_pokes")] for n in names]
    trials = range(len(seeds))
    return {
        "success_by_rank": [sum(s) for s in success],
        "tool_cm_mean_by_rank": [statistics.fmean(c) for c in cm],
        "oracle_success": sum(any(s[i] for s in success) for i in trials),
        "oracle_tool_cm_mean": statistics.fmean(min(c[i] for c in cm) for i in trials),
        "per_trial": {str(seed): "".join("+" if s[i] else "." for s in success) for i, seed in enumerate(seeds)},
        "tool_cm_by_rank_by_trial": cm,
    }


def table_rows(table: dict[str, Any], trials: int) -> list[str]:
    """The table as Markdown rows: per rank, then the mean of a rank drawn at random and the oracle."""
    succ, cm = table["success_by_rank"], table["tool_cm_mean_by_rank"]
    lines = ["| rank tried first | task success | tool cm (mean) |", "|---|---|---|"]
    for j, (s, c) in enumerate(zip(succ, cm, strict=True)):
        lines.append(f"| {j}{' (the policy)' if j == 0 else ''} | {s}/{trials} | {c:.2f} |")
    lines.append(
        f"| one of 0-{len(succ) - 1} at random | {statistics.fmean(succ):.1f}/{trials} | {statistics.fmean(cm):.2f} |"
    )
    lines.append(
        f"| oracle (the best per trial) | {table['oracle_success']}/{trials} | {table['oracle_tool_cm_mean']:.2f} |"
    )
    return lines


def oracle_section(runs: list[dict[str, Any]]) -> list[str]:
    """The BENCHMARKS.md section of ``poke_oracle.jsonl``, oldest run first."""
    if not runs:
        return []
    lines = [
        "## One poke's choice against an oracle (sim seeds >= 1000 only; `multiscope diagnose poke_oracle`)",
        "",
        "Wrench, random truth, `active` with the estimator in the loop; the pokes before poke K as the policy chose",
        "them, poke K the ranking's candidate j tried first. *Oracle*: the best j per trial (it needs the truth).",
        "Per trial, ranks 0.. in order: + where that rank gives task success after poke K. The trials may be chosen",
        "(those the policy failed, beside others): then the rows compare the ranks, not the policy's success rate.",
        "",
    ]
    for run in runs:
        seeds = run["seeds"]
        lines += [
            f"commit `{run['commit']}`, {run['machine']}, {run['date']}; poke {run['poke']}, ranks "
            f"0-{run['ranks'] - 1}, {len(seeds)} trials (sim seeds {', '.join(map(str, seeds))}):",
            "",
            *table_rows(run["table"], len(seeds)),
            "",
            "```text",
            *[f"{seed}: {marks}" for seed, marks in run["table"]["per_trial"].items()],
            "```",
            "",
        ]
    return lines
