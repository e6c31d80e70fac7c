#!/usr/bin/env python3
"""How many answers explain the pokes after each poke: the competing answers of the active policy's runs.

    source scripts/env.sh && python3 scripts/competing_answers.py [--first 1000] [--sets 10] [--starts 32] [--pokes 5]

Tuning seeds only (>= 1000, never the benchmark's). Each run is the random-truth protocol's (wrench), poked by the
``active`` policy with the estimator in the loop; after every update from the second poke on, ``--starts`` pairs
drawn from both priors are polished on the pokes so far (``RefineConfig.answer_starts``,
``core/answers.py``) and the distinct ones that explain every poke kept. Prints per poke count: the runs with a
competing answer (another pose pair that explains the pokes, 2 mm / 2 deg or more from the estimate), the median
distance of the farthest one, the runs where some answer lies nearer the truth than the estimate, the runs where
the lowest-cost answer does, and the estimate's error; appends the run, stamped with commit and machine, to
``benchmarks/results/competing_answers.jsonl``.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

import numpy as np

from multiscope_estimator.bench.provenance import provenance
from multiscope_evaluation.policies import policy_run
from multiscope_evaluation.runner import run_two_stage
from multiscope_evaluation.trials import random_truth_run

FIRST_SEED = 1000  # the benchmark uses seeds 0..; tuning never does


def _record(job: tuple[str, str, int, int], rows: Any) -> dict[str, Any]:
    return {"seed": job[2], "rows": rows}


def summarise(records: list[dict[str, Any]], pokes: int) -> list[dict[str, Any]]:
    """Per poke count (2..pokes): the runs' competing answers against their truths (see the module docstring)."""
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


def main() -> int:
    """Run the active policy with the competing-answer search and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--first", type=int, default=FIRST_SEED, help=f"first sim seed (>= {FIRST_SEED})")
    parser.add_argument("--sets", type=int, default=10, help="action sets (sim seeds first..)")
    parser.add_argument("--starts", type=int, default=32, help="prior-wide pair starts per update")
    parser.add_argument("--pokes", type=int, default=5, help="pokes per run")
    args = parser.parse_args()
    if args.first < FIRST_SEED:
        parser.error(f"--first {args.first}: tuning never uses the benchmark's seeds (< {FIRST_SEED})")
    name = (
        f"active:,actions={args.pokes},refine.answer_starts={args.starts},"
        f"refine.answer_min_pokes=2,refine.answer_max_pokes={args.pokes}"
    )
    jobs = [("wrench", name, s, FIRST_SEED) for s in range(args.first, args.first + args.sets)]
    _, records = run_two_stage(
        policy_run, jobs, _record, [(job, i) for i, job in enumerate(jobs)], desc="competing answers"
    )
    table = summarise(records, args.pokes)
    print(
        "| pokes | runs | with a competing answer | farthest (cm, median) | an answer nearer the truth |"
        " the cheapest nearer | estimate (cm, mean) |"
    )
    print("|---|---|---|---|---|---|---|")
    for r in table:
        print(
            f"| {r['pokes']} | {r['runs']} | {r['with_competing_answer']} | {r['farthest_cm_median']:.2f} |"
            f" {r['an_answer_nearer_truth']} | {r['cheapest_answer_nearer_truth']} | {r['estimate_cm_mean']:.2f} |"
        )
    doc = {**provenance(), "first": args.first, "sets": args.sets, "starts": args.starts, "table": table}
    doc["runs"] = records
    out = Path("benchmarks/results/competing_answers.jsonl")
    with out.open("a", encoding="utf-8") as f:
        f.write(json.dumps(doc) + "\n")
    print(f"appended {out} at {doc['commit']}")
    return 0


if __name__ == "__main__":  # Dask spawns workers: the guard keeps them from running main()
    raise SystemExit(main())
