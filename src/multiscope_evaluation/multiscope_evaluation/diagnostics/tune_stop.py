"""Tuning of the stopping rule ``settled`` by replaying recorded policy runs (seeds >= 1000 only).

    ./multiscope diagnose tune_stop [--policy active] [--run -1 ...] [--pokes 2 3 4] ...

A stopping rule only cuts a run short: the estimates up to the stop are those of the full run. So each rule is
replayed on a ``multiscope diagnose tune_policy`` run's per-trial, per-poke tool means, polish costs and task successes
(``benchmarks/results/policy_tuning.jsonl``) through the estimator's own ``settled_step``: pokes used, task
success and tool error at the stop, for every combination of the given thresholds. Prints one row per rule, the
runs pooled (each run's after it), and the rule the decision rule (``--min-success``, ``--max-pokes``) picks.
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
from pathlib import Path
from typing import Any

import numpy as np

from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.stopping import settled_step

TUNING = Path("benchmarks/results/policy_tuning.jsonl")


def replay(entry: dict[str, Any], config: PolicyConfig) -> tuple[list[int], list[bool], list[float]]:
    """Pokes used, task success and tool cm at the stop of every trial of a run's ``wrench`` entry."""
    used, ok, cm = [], [], []
    trials = zip(
        entry["tool_mean_by_trial_by_pokes"],
        entry["refine_cost_by_trial_by_pokes"],
        entry["task_success_by_trial_by_pokes"],
        entry["tool_trans_cm_by_trial_by_pokes"],
        strict=True,
    )
    for means, costs, success, errors in trials:
        stop = len(means) - 1
        for k in range(1, len(means)):
            cost = costs[k]
            pokes = min(k + 1, 8)  # RefineConfig.max_pokes: the polish fits the most recent 8
            if cost is not None and settled_step(
                np.array(means[k - 1]), np.array(means[k]), cost, pokes, k + 1, config
            ):
                stop = k
                break
        used.append(stop + 1)
        ok.append(bool(success[stop]))
        cm.append(float(errors[stop]))
    return used, ok, cm


def _entries(parser: argparse.ArgumentParser, runs: list[int], policies: list[str]) -> list[dict[str, Any]]:
    """The ``wrench`` entries of the named runs (lines of policy_tuning.jsonl), a policy name per run or one for all."""
    if len(policies) not in (1, len(runs)):
        parser.error("give one --policy for every run, or one for all")
    lines = TUNING.read_text(encoding="utf-8").splitlines()
    out = []
    for run, policy in zip(runs, policies * len(runs) if len(policies) == 1 else policies, strict=True):
        doc = json.loads(lines[run])
        first = doc.get("first", 1000)  # the earliest runs did not record it: they started at 1000
        if first < 1000:
            parser.error(f"run {run} used benchmark seeds (< 1000): tuning never does")
        if policy not in doc["result"]:
            parser.error(f"run {run} has no policy {policy!r}; it has {', '.join(map(repr, doc['result']))}")
        entry = doc["result"][policy]["wrench"]
        if "tool_mean_by_trial_by_pokes" not in entry:
            parser.error(f"the run at {doc['commit']} did not record what a stopping rule reads")
        print(f"run {run} at {doc['commit']}, sim seeds {first}..{first + doc['sets'] - 1}, {policy}")
        out.append(entry)
    return out


def main(argv: list[str] | None = None) -> int:
    """Replay the rules, print their rows (every run pooled, then each run) and the rule the decision rule picks."""
    parser = argparse.ArgumentParser(prog="multiscope diagnose tune_stop", description=__doc__.splitlines()[0])
    parser.add_argument("--policy", nargs="+", default=["active"], help="the policy's name in each run (or all)")
    parser.add_argument("--run", type=int, nargs="+", default=[-1], help="lines of policy_tuning.jsonl (the last)")
    parser.add_argument("--pokes", type=int, nargs="+", default=[2, 3, 4], help="settle_pokes")
    parser.add_argument("--cost", type=float, nargs="+", default=[0.3, 0.6, 1.0], help="settle_cost_per_poke")
    parser.add_argument("--mm", type=float, nargs="+", default=[0.5, 1.0, 2.0], help="settle_m, mm")
    parser.add_argument("--deg", type=float, nargs="+", default=[0.5, 1.0], help="settle_rad, deg")
    # the decision rule: among rules at >= --min-success and <= --max-pokes (pooled), the fewest pokes; ties to the
    # higher success, then the smaller thresholds
    parser.add_argument("--min-success", type=float, default=0.95, help="pooled task success a rule must keep")
    parser.add_argument("--max-pokes", type=float, default=4.5, help="pooled mean pokes a rule may use")
    args = parser.parse_args(argv)
    entries = _entries(parser, args.run, args.policy)
    kept = []
    for pokes, cost, mm, deg in itertools.product(args.pokes, args.cost, args.mm, args.deg):
        cfg = PolicyConfig(settle_pokes=pokes, settle_cost_per_poke=cost, settle_m=mm / 1e3, settle_rad=np.deg2rad(deg))
        each = [replay(entry, cfg) for entry in entries]
        used, ok, cm = ([v for r in each for v in r[i]] for i in range(3))
        rule = f"settle_pokes {pokes} cost/poke {cost:.2f} moved {mm:.1f} mm {deg:.1f} deg"
        per_run = "; ".join(f"{statistics.fmean(u):.2f} pokes {statistics.fmean(o):.1%}" for u, o, _ in each)
        pooled = f"pokes {statistics.fmean(used):.2f} success {statistics.fmean(ok):.1%}"
        print(f"{rule}: {pooled} tool cm {statistics.fmean(cm):.2f} (median {statistics.median(cm):.2f}) [{per_run}]")
        if statistics.fmean(ok) >= args.min_success and statistics.fmean(used) <= args.max_pokes:
            kept.append((round(statistics.fmean(used), 9), -statistics.fmean(ok), mm, deg, cost, pokes, rule))
    if not kept:
        print(f"no rule keeps {args.min_success:.0%} within {args.max_pokes} pokes")
        return 0
    print(f"chosen (the fewest pokes at >= {args.min_success:.0%} and <= {args.max_pokes} pokes): {min(kept)[-1]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
