#!/usr/bin/env python3
"""Tuning of the stopping rule ``settled`` by replaying recorded policy runs (seeds >= 1000 only).

    source scripts/env.sh && python3 scripts/tune_stop.py [--policy active] [--run -1] [--pokes 2 3 4] ...

A stopping rule only cuts a run short: the estimates up to the stop are those of the full run. So each rule is
replayed on a ``scripts/tune_policy.py`` run's per-trial, per-poke tool means, polish costs and task successes
(``benchmarks/results/policy_tuning.jsonl``) through the estimator's own ``settled_step``: pokes used, task
success and tool error at the stop, for every combination of the given thresholds. Prints one row per rule.
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
from pathlib import Path
from typing import Any

import numpy as np

from multiscope_estimator.core.policy import PolicyConfig, settled_step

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


def main() -> int:
    """Replay the rules and print their rows."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default="active", help="the policy's name in the run")
    parser.add_argument("--run", type=int, default=-1, help="which line of policy_tuning.jsonl (default: the last)")
    parser.add_argument("--pokes", type=int, nargs="+", default=[2, 3, 4], help="settle_pokes")
    parser.add_argument("--cost", type=float, nargs="+", default=[0.3, 0.6, 1.0], help="settle_cost_per_poke")
    parser.add_argument("--mm", type=float, nargs="+", default=[0.5, 1.0, 2.0], help="settle_m, mm")
    parser.add_argument("--deg", type=float, nargs="+", default=[0.5, 1.0], help="settle_rad, deg")
    args = parser.parse_args()
    doc = json.loads(TUNING.read_text(encoding="utf-8").splitlines()[args.run])
    if doc["first"] < 1000:
        parser.error("the run used benchmark seeds (< 1000): tuning never does")
    entry = doc["result"][args.policy]["wrench"]
    if "tool_mean_by_trial_by_pokes" not in entry:
        parser.error(f"the run at {doc['commit']} did not record what a stopping rule reads")
    print(f"run at {doc['commit']}, sim seeds {doc['first']}..{doc['first'] + doc['sets'] - 1}, {args.policy}")
    for pokes, cost, mm, deg in itertools.product(args.pokes, args.cost, args.mm, args.deg):
        cfg = PolicyConfig(settle_pokes=pokes, settle_cost_per_poke=cost, settle_m=mm / 1e3, settle_rad=np.deg2rad(deg))
        used, ok, cm = replay(entry, cfg)
        rule = f"settle_pokes {pokes} cost/poke {cost:.2f} moved {mm:.1f} mm {deg:.1f} deg"
        print(
            f"{rule}: pokes {statistics.fmean(used):.2f} success {statistics.fmean(ok):.0%}"
            f" tool cm {statistics.fmean(cm):.2f} (median {statistics.median(cm):.2f})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
