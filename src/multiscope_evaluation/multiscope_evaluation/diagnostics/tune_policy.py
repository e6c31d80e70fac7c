"""Tuning of the next-poke policy on seeds >= 1000 only (never the benchmark's): error and success after each poke.

    ./multiscope diagnose tune_policy [--first 1000] [--sets 10] [--seeds 1] [POLICY ...]

A policy is ``spread``, ``random``, ``active``, ``auto`` or ``active:<objective>`` / ``auto:<objective>`` (a
``PolicyConfig.objective``; other ``PolicyConfig`` fields after commas, ``active:design,novelty_bin=0.1``).
Prints one row per policy (tool translation mean and task success after 1..8 pokes, wrench, random truth) and
appends the run, stamped with commit and machine, to ``benchmarks/results/policy_tuning.jsonl``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from multiscope_estimator.bench.provenance import append_stamped
from multiscope_evaluation.policies import run_policy_comparison
from multiscope_evaluation.seeds import TUNING_SEED_BASE, add_first_seed, check_first_seed


def main(argv: list[str] | None = None) -> int:
    """Run the named policies and print their by-pokes rows."""
    parser = argparse.ArgumentParser(prog="multiscope diagnose tune_policy", description=__doc__.splitlines()[0])
    parser.add_argument("policies", nargs="*", default=["spread", "active:pose", "active:design"])
    add_first_seed(parser)
    parser.add_argument("--sets", type=int, default=10, help="action sets (sim seeds first..)")
    parser.add_argument("--seeds", type=int, default=1, help="filter seeds per set (1000..)")
    args = parser.parse_args(argv)
    check_first_seed(parser, args.first)
    result = run_policy_comparison(
        "wrench",
        range(args.first, args.first + args.sets),
        tuple(args.policies),
        filter_seeds=range(TUNING_SEED_BASE, TUNING_SEED_BASE + args.seeds),
    )
    for name, entry in result.items():
        e = entry["wrench"]
        cm = " ".join(f"{v:.2f}" for v in e["tool_trans_cm_mean_by_pokes"])
        ok = " ".join(f"{v:.0%}" for v in e["task_success_rate_by_pokes"])
        probe = " ".join(f"{v:.2f}" for v in e["probe_trans_cm_mean_by_pokes"])
        updates = f"update s median {e['update_s_median']:.2f} max {e['update_s_max']:.2f}"
        print(f"{name:14s} tool cm by pokes: {cm}  success: {ok}  probe cm: {probe}  {updates}")
    out = Path("benchmarks/results/policy_tuning.jsonl")
    doc = append_stamped(out, {"first": args.first, "sets": args.sets, "seeds": args.seeds, "result": result})
    print(f"appended {out} at {doc['commit']}")
    return 0


if __name__ == "__main__":  # Dask spawns workers: the guard keeps them from running main()
    raise SystemExit(main())
