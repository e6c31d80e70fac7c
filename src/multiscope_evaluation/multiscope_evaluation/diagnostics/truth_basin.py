"""Is the tool's error after N active pokes the search's or the data's? The truth's basin against the estimate.

    ./multiscope diagnose truth_basin [--first 1000] [--sets 10] [--pokes 3] [POLICY_FIELD=V ...]

Tuning seeds only (>= 1000, never the benchmark's). Per random-truth run of the ``active`` policy (wrench, the
estimator in the loop, ``--pokes`` pokes): the polish's cost at the reported estimate (its prior term about
itself), and the polish started at the true pair with its prior term there (``refine.refine_pair`` from one start,
no wider search): where it ends (the data's own optimum near the truth) and at what cost. A run is a *search
failure* where that basin explains the pokes at a lower cost than the estimate (the polish's own model prefers
the truth's answer, the search did not reach it), *data* where the estimate's cost is the lower (another answer
explains the pokes at least as well). Prints a row per run and the counts, and appends the run, stamped with
commit and machine, to ``benchmarks/results/truth_basin.jsonl``. About 15 s per run on a 2-core VM.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from multiscope_bringup.sim_pipeline import run_sim_demo
from multiscope_bringup.truth import pose_errors_cm_deg
from multiscope_estimator.bench.provenance import append_stamped
from multiscope_estimator.core.pipeline import EstimationPipeline
from multiscope_estimator.core.polish.problem import PolishProblem
from multiscope_estimator.core.polish.refine import refine_pair
from multiscope_evaluation.policies import field_value
from multiscope_evaluation.seeds import add_first_seed, check_first_seed
from multiscope_evaluation.trials import random_truth_run


def _cm(x: np.ndarray, truth: np.ndarray) -> float:
    """The tool's translation error (cm) of a pair (6,) against the true pair (``pose_errors_cm_deg``)."""
    return pose_errors_cm_deg(x[:3], x[3:], [truth[:3], truth[3:]])[0]


def basin_run(seed: int, pokes: int, overrides: tuple[tuple[str, Any], ...]) -> dict[str, Any]:
    """One run's estimate and the truth's basin after ``pokes`` pokes (tool cm, costs)."""
    run = random_truth_run("wrench", seed)
    settings = dataclasses.replace(run.settings(), actions=pokes, policy="active", policy_overrides=overrides)
    held: list[EstimationPipeline] = []
    run_sim_demo(settings, None, lambda _row: None, pipeline_out=held)
    pipeline = held[0]
    tool, probe = pipeline.models
    cfg, gripper = pipeline.config.filter.refine, pipeline.config.filter.gripper
    data = [d.poke for d in pipeline.pokes]
    truth = np.concatenate([np.asarray(run.truth, dtype=np.float64), np.asarray(settings.probe_pose, dtype=float)])
    last = pipeline.results[-1]
    estimate = np.concatenate([last.tool.mean, last.probe.mean])
    at_estimate = PolishProblem(tool, probe, data, estimate, cfg, gripper)
    at_estimate.select(estimate)
    basin = refine_pair(tool, probe, data, truth, [truth], cfg, gripper=gripper)
    found = np.concatenate([basin.tool, basin.probe])
    return {
        "seed": seed,
        "pokes": len(data),
        "estimate_cm": _cm(estimate, truth),
        "estimate_cost": at_estimate.cost(estimate),
        "basin_cm": _cm(found, truth),
        "basin_cost": basin.cost,
    }


def main(argv: list[str] | None = None) -> int:
    """Run the active policy on ``--sets`` tuning seeds and compare each estimate with the truth's basin."""
    parser = argparse.ArgumentParser(prog="multiscope diagnose truth_basin", description=__doc__.splitlines()[0])
    add_first_seed(parser)
    parser.add_argument("--sets", type=int, default=10, help="runs (sim seeds first..)")
    parser.add_argument("--pokes", type=int, default=3, help="pokes per run")
    parser.add_argument("fields", nargs="*", help="PolicyConfig overrides FIELD=VALUE (as tune_policy's)")
    args = parser.parse_args(argv)
    check_first_seed(parser, args.first)
    overrides = tuple((k, field_value(v)) for k, _, v in (f.partition("=") for f in args.fields))
    rows = []
    for seed in range(args.first, args.first + args.sets):
        row = basin_run(seed, args.pokes, overrides)
        kind = "search failure" if row["basin_cost"] < row["estimate_cost"] else "data"
        row["kind"] = kind
        rows.append(row)
        print(
            f"seed {seed}: estimate {row['estimate_cm']:.3f} cm at cost {row['estimate_cost']:.3f}; the truth's"
            f" basin {row['basin_cm']:.3f} cm at {row['basin_cost']:.3f}: {kind}",
            flush=True,
        )
    failures = [r for r in rows if r["kind"] == "search failure"]
    summary = {
        "runs": len(rows),
        "search_failures": len(failures),
        "estimate_cm_mean": float(np.mean([r["estimate_cm"] for r in rows])),
        "estimate_cm_median": float(np.median([r["estimate_cm"] for r in rows])),
        "basin_cm_median": float(np.median([r["basin_cm"] for r in rows])),
        # the mean were each search failure to end in the truth's basin
        "mended_cm_mean": float(np.mean([r["basin_cm"] if r in failures else r["estimate_cm"] for r in rows])),
    }
    s = summary
    print(f"{s['search_failures']} of {len(rows)} runs are search failures")
    print(f"estimate {s['estimate_cm_mean']:.3f} cm mean, {s['estimate_cm_median']:.3f} median")
    print(f"the truth's basin {s['basin_cm_median']:.3f} cm median; failures mended {s['mended_cm_mean']:.3f} cm mean")
    out = Path("benchmarks/results/truth_basin.jsonl")
    doc = append_stamped(
        out,
        {
            "first": args.first,
            "sets": args.sets,
            "pokes": args.pokes,
            "fields": args.fields,
            "summary": summary,
            "rows": rows,
        },
    )
    print(f"appended {out} at {doc['commit']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
