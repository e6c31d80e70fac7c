"""Tuning under wrench noise on seeds >= 1000: estimator settings on noisy random-truth runs (never the benchmark's).

    ./multiscope diagnose tune_noise [--first 1020] [--sets 15] [--noise 5,8] [ARM ...]

Each run is the planner's random-truth run of sim seed ``first``.. (wrench, 5 pokes, as ``multiscope sim --random-gt``)
with the paper's Sec. V-C per-poke wrench offset of ``noise`` % (each level its own run), estimated with filter seed
1000. An ARM is ``default`` or comma-separated ``refine.<field>=value`` overrides of ``RefineConfig``
(``refine.noise_allowance=0``). Prints per arm the tool error's mean and median and the task successes after each
poke and the update time, and appends the run, stamped with commit and machine, to
``benchmarks/results/noise_tuning.jsonl``. About 10-60 s per run and arm on a 2-core VM (the wider searches dominate).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
from pathlib import Path
from typing import Any

import numpy as np

from multiscope_bringup.truth import pose_errors_cm_deg
from multiscope_estimator.bench.provenance import append_stamped
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.geometry.objects import load_object
from multiscope_evaluation.policies import field_value
from multiscope_evaluation.seeds import TUNING_SEED_BASE, add_first_seed
from multiscope_evaluation.task import task_success
from multiscope_evaluation.trials import SimulatedRun, random_truth_run, simulate


def arm_config(arm: str) -> MultiScopeConfig:
    """The filter settings of ``arm``: the defaults, or them with ``refine.<field>=value`` overrides."""
    base = MultiScopeConfig()
    if arm == "default":
        return base
    fields: dict[str, Any] = {}
    for item in arm.split(","):
        key, _, value = item.partition("=")
        if not key.startswith("refine.") or not value:
            raise ValueError(f"{item!r}: an override is refine.<field>=value")
        name = key.removeprefix("refine.")
        current = getattr(base.refine, name)  # AttributeError: no such field
        fields[name] = bool(int(value)) if isinstance(current, bool) else field_value(value)
    return dataclasses.replace(base, refine=dataclasses.replace(base.refine, **fields))


def run_arm(cfg: MultiScopeConfig, run_truth: tuple[Any, Any], simulated: SimulatedRun) -> dict[str, list[Any]]:
    """Per poke: tool error (cm), task success, update time (s) of one estimation of a simulated run."""
    filt = MultiScope(load_object("wrench"), load_object("probe"), cfg, np.random.default_rng(TUNING_SEED_BASE))
    out: dict[str, list[Any]] = {"tool_cm": [], "success": [], "update_s": []}
    for detected in simulated.pokes:
        res = filt.update(detected.poke)
        out["tool_cm"].append(pose_errors_cm_deg(res.tool.mean, res.probe.mean, list(run_truth))[0])
        out["success"].append(bool(task_success(res.tool.mean, np.asarray(run_truth[0]))))
        out["update_s"].append(res.duration_s)
    return out


def main(argv: list[str] | None = None) -> int:
    """Simulate each noisy run once, estimate it with every arm, print and append the table."""
    parser = argparse.ArgumentParser(prog="multiscope diagnose tune_noise", description=__doc__.splitlines()[0])
    parser.add_argument("arms", nargs="*", default=["default"])
    add_first_seed(parser, 1020)
    parser.add_argument("--sets", type=int, default=15, help="runs per noise level (sim seeds first..)")
    parser.add_argument("--noise", default="5,8", help="wrench noise levels, %% (comma-separated)")
    args = parser.parse_args(argv)
    if args.first < TUNING_SEED_BASE or args.sets < 1:
        parser.error(f"--first >= {TUNING_SEED_BASE} (tuning never uses the benchmark's seeds) and --sets >= 1")
    try:
        levels = [float(v) for v in args.noise.split(",")]
        configs = {arm: arm_config(arm) for arm in args.arms}
    except (ValueError, AttributeError) as err:
        parser.error(str(err))
    rows: dict[str, list[dict[str, Any]]] = {arm: [] for arm in args.arms}
    for level in levels:
        for seed in range(args.first, args.first + args.sets):
            run = dataclasses.replace(random_truth_run("wrench", seed), noise_percent=level)
            simulated = simulate(run)
            if isinstance(simulated, str):
                print(f"  {level:g} % seed {seed}: not planned ({simulated})")
                continue
            for arm, cfg in configs.items():
                rows[arm].append(
                    {"noise": level, "seed": seed, **run_arm(cfg, (run.truth, run.probe_truth), simulated)}
                )
    table = {}
    for arm, trials in rows.items():
        errors = np.array([t["tool_cm"] for t in trials])
        succ = np.array([t["success"] for t in trials])
        updates = [u for t in trials for u in t["update_s"][1:]]  # the first update has no polish
        table[arm] = {
            "trials": len(trials),
            "tool_cm_mean_by_pokes": errors.mean(axis=0).tolist(),
            "tool_cm_median_by_pokes": np.median(errors, axis=0).tolist(),
            "task_successes_by_pokes": succ.sum(axis=0).tolist(),
            "update_s_median": statistics.median(updates),
            "update_s_max": max(updates),
            "per_trial": trials,
        }
        t = table[arm]
        print(
            f"{arm}: {len(trials)} runs; tool cm by pokes "
            + " ".join(f"{v:.3f}" for v in t["tool_cm_mean_by_pokes"])
            + " (medians "
            + " ".join(f"{v:.3f}" for v in t["tool_cm_median_by_pokes"])
            + "); successes "
            + " ".join(str(v) for v in t["task_successes_by_pokes"])
            + f"; update s median {t['update_s_median']:.2f} max {t['update_s_max']:.1f}"
        )
    out = Path("benchmarks/results/noise_tuning.jsonl")
    fields = {"first": args.first, "sets": args.sets, "noise_percent": levels, "arms": table}
    doc = append_stamped(out, fields)
    print(f"appended {out} at {doc['commit']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
