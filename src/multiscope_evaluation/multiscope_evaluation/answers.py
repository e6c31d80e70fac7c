"""Competing answers by poke count (``multiscope diagnose competing_answers``): how many pose pairs explain the pokes.

Each run is the random-truth protocol's (wrench) poked by the ``active`` policy with the estimator in the loop; after
every update from the second poke on, prior-wide pairs are polished on the pokes so far
(``RefineConfig.answer_starts``, ``core/polish/answers.py``) and the distinct ones that explain every
poke kept. Tuning seeds only (>= 1000).
"""

from __future__ import annotations

import statistics
from typing import Any

import numpy as np

from multiscope_evaluation.policies import policy_run
from multiscope_evaluation.runner import run_two_stage
from multiscope_evaluation.trials import random_truth_run

COLUMNS = (
    "| pokes | runs | with a competing answer | farthest from the estimate (cm, median) | an answer nearer the truth |"
    " the cheapest answer nearer | estimate error (cm, mean) |"
)


def _record(job: tuple[str, str, int, int], rows: Any) -> dict[str, Any]:
    return {"seed": job[2], "rows": rows}


def answer_runs(
    first: int, sets: int, starts: int, pokes: int, filter_seed: int = 1000, keep: int = 0
) -> list[dict[str, Any]]:
    """Per run (sim seeds ``first``..): its seed and ``policy_run`` rows with the competing answers of each update.

    ``keep``: ``RefineConfig.answer_keep`` (0: every start polished in full).
    """
    search = f"refine.answer_starts={starts},refine.answer_keep={keep},refine.answer_min_pokes=2,"
    search += f"refine.answer_max_pokes={pokes}"
    name = f"active:,actions={pokes},{search}"
    jobs = [("wrench", name, s, filter_seed) for s in range(first, first + sets)]
    _, records = run_two_stage(
        policy_run, jobs, _record, [(job, i) for i, job in enumerate(jobs)], desc="competing answers"
    )
    return records


def summarise(records: list[dict[str, Any]], pokes: int) -> list[dict[str, Any]]:
    """Per poke count (2..``pokes``): the runs' competing answers against their truths.

    The runs with another answer (outside ``answer_merge`` of the estimate), the median distance of the farthest,
    the runs where some answer, and where the lowest-cost one, lies more than 1 mm nearer the truth than the
    estimate, and the estimate's mean error.
    """
    out = []
    for k in range(2, pokes + 1):
        far, nearer, cheapest, err, runs = [], 0, 0, [], 0
        for rec in records:
            rows = rec["rows"]
            if len(rows) < k or "tool_answers" not in rows[k - 1]:
                continue
            runs += 1
            truth = np.asarray(random_truth_run("wrench", rec["seed"]).truth)[:2]
            answers = np.asarray(rows[k - 1]["tool_answers"])
            costs = np.asarray(rows[k - 1]["answer_costs"])
            dist = np.hypot(*(answers[:, :2] - truth).T) * 100  # cm from the truth, the estimate first
            err.append(float(dist[0]))
            if len(answers) > 1:
                far.append(float(np.hypot(*(answers[1:, :2] - answers[0, :2]).T).max() * 100))
            nearer += int(dist[1:].min(initial=np.inf) < dist[0] - 0.1)
            cheapest += int(dist[int(np.argmin(costs))] < dist[0] - 0.1)
        out.append(
            {
                "pokes": k,
                "runs": runs,
                "with_competing_answer": len(far),
                "farthest_cm_median": statistics.median(far) if far else 0.0,
                "an_answer_nearer_truth": nearer,
                "cheapest_answer_nearer_truth": cheapest,
                "estimate_cm_mean": statistics.fmean(err) if err else float("nan"),
            }
        )
    return out


def table_rows(table: list[dict[str, Any]]) -> list[str]:
    """The markdown table (header first) of ``summarise``'s rows."""
    lines = [COLUMNS, "|---" * 7 + "|"]
    for r in table:
        lines.append(
            f"| {r['pokes']} | {r['runs']} | {r['with_competing_answer']} | {r['farthest_cm_median']:.2f} |"
            f" {r['an_answer_nearer_truth']} | {r['cheapest_answer_nearer_truth']} | {r['estimate_cm_mean']:.2f} |"
        )
    return lines


def answers_section(runs: list[dict[str, Any]]) -> list[str]:
    """The BENCHMARKS.md section of ``competing_answers.jsonl``, oldest run first."""
    if not runs:
        return []
    lines = [
        "## Competing answers by poke count (sim seeds >= 1000 only; `multiscope diagnose competing_answers`)",
        "",
        "Wrench, random truth, the `active` policy with the estimator in the loop. After each update prior-wide pose",
        "pairs are polished on the pokes so far and the distinct ones that explain every poke (the polish's own",
        "bound, valid grasps) kept: other answers the data cannot yet rule out. With a frictional point contact a",
        "poke tells the tool one equation (its surface passes through the contact), so three pokes meet the tool's",
        "three unknowns exactly and the fourth is the first that can refute a wrong answer. *Runs*: those whose",
        "update was polished (the search runs only then).",
        "",
    ]
    for run in runs:
        lines += [
            f"commit `{run['commit']}`, {run['machine']}, {run['date']}; {run['sets']} runs (sim seeds from "
            f"{run['first']}), {run['starts']} starts per update"
            + (f", {run['keep']} polished in full after screening:" if run.get("keep") else ":"),
            "",
            *table_rows(run["table"]),
            "",
        ]
    return lines
