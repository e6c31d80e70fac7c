"""``multiscope benchmark NAME [--quick] [--out DIR]``: benchmarks that print numbers and write JSON.

``speed``, ``mesh`` (object model build time and memory), ``calibration``, ``latency``, ``accuracy`` (also
writes BENCHMARKS.md), ``cell`` (the accuracy at the simulated cell's realistic fidelity, into ``accuracy.json``'s
``protocols.cell``), ``load`` (1 kHz, 60 s) and
``reliability`` (runs every reliability case and writes RELIABILITY.md, with ``load.json`` when present).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from multiscope_bringup.verbs.args import add_fidelity_argument

DEFAULT_OUT = Path("benchmarks/results")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the benchmark verb's arguments."""
    parser.add_argument(
        "which",
        choices=["speed", "mesh", "calibration", "latency", "accuracy", "cell", "policies", "load", "reliability"],
        help="which benchmark to run",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output directory")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (for a smoke run)")
    parser.add_argument("--trials", type=int, default=10, help="accuracy: trials per configuration (default 10)")
    parser.add_argument(
        "--scheduler", default=None, help="accuracy: address of an existing Dask scheduler (default: a LocalCluster)"
    )
    parser.add_argument("--workers", type=int, default=None, help="accuracy: LocalCluster processes (default: cores)")
    parser.add_argument("--in-process", action="store_true", help="accuracy: run every trial here, without Dask")
    parser.add_argument("--runs", type=int, default=1, help="load: runs in a row, targets judged on the worst")
    add_fidelity_argument(
        parser,
        "ideal",
        "accuracy: the simulated cell of its runs (ideal, the default: the estimator's own model; cell; or "
        "deviations joined by +); the cell benchmark runs cell with ideal beside it",
    )
    parser.add_argument("--tools", default=None, help="cell: comma-separated tools (default: all four)")
    parser.add_argument(
        "--filter-seeds",
        type=int,
        default=3,
        help="policies: filter seeds per action set (default 3); with --trials, another protocol than 10 x 3 is "
        "written beside the headline (accuracy.json policies_<trials>x<seeds>)",
    )


def write_docs(results: Path) -> Path:
    """Rewrite BENCHMARKS.md and docs/TUNING.md from ``results``; returns BENCHMARKS.md's path."""
    from multiscope_evaluation.report import write_benchmarks_md  # noqa: PLC0415
    from multiscope_evaluation.tuning_doc import write_tuning_md  # noqa: PLC0415

    write_tuning_md(Path("docs/TUNING.md"), results)
    return write_benchmarks_md(results, Path("BENCHMARKS.md"))


def run(args: argparse.Namespace) -> int:
    """Run the chosen benchmark, print its JSON and write it under ``--out``."""
    if args.trials < 2 or args.filter_seeds < 1:
        print("multiscope benchmark: error: --trials must be >= 2 and --filter-seeds >= 1", file=sys.stderr)
        return 2
    if args.which == "reliability":
        from multiscope_evaluation.reliability.report import write_reliability_md  # noqa: PLC0415

        md, passed = write_reliability_md(args.out, Path("RELIABILITY.md"))
        print(md.read_text(encoding="utf-8"))
        print(f"wrote {md}; every case {'passed' if passed else 'did NOT pass'}")
        return 0 if passed else 1
    if args.which == "mesh":
        from multiscope_evaluation.mesh import run_mesh_benchmark  # noqa: PLC0415

        doc = run_mesh_benchmark(args.out, quick=args.quick)
        print(f"wrote {args.out / ('mesh_quick.json' if args.quick else 'mesh.json')}")
        return 0 if doc["all_targets_met"] else 1
    if args.which == "load":
        from multiscope_evaluation.reliability.load import run_load_benchmarks  # noqa: PLC0415

        result = run_load_benchmarks(args.out, runs=args.runs, duration_s=15.0 if args.quick else 60.0)
        print(f"wrote {args.out / 'load.json'}")
        return 0
    if args.which == "accuracy":
        from multiscope_evaluation.accuracy import run_accuracy  # noqa: PLC0415
        from multiscope_evaluation.policies import policy_entries  # noqa: PLC0415

        if args.workers is not None and args.workers < 1:
            print("multiscope benchmark: error: --workers must be >= 1", file=sys.stderr)
            return 2
        doc = run_accuracy(
            args.out,
            fidelity=args.fidelity,
            trials=2 if args.quick else args.trials,
            quick=args.quick,
            scheduler=args.scheduler,
            workers=args.workers,
            in_process=args.in_process,
        )
        name = "accuracy_quick.json" if args.quick else "accuracy.json"
        args.out.mkdir(parents=True, exist_ok=True)
        if (args.out / name).exists():  # the policy comparison is its own benchmark: keep it
            old = json.loads((args.out / name).read_text())
            doc.update(policy_entries(old))
            if "cell" in old.get("protocols", {}):  # as is the cell protocol (``benchmark cell``)
                doc["protocols"]["cell"] = old["protocols"]["cell"]
        (args.out / name).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        from multiscope_evaluation.report import accuracy_summary  # noqa: PLC0415

        print("\n".join(accuracy_summary(doc)))
        print(f"wrote {args.out / name}")
        if not args.quick:
            md = write_docs(args.out)
            print(f"wrote {md}")
        return 0
    if args.which == "policies":
        return _policies(args)
    if args.which == "cell":
        from multiscope_evaluation.cell_report import run_cell_benchmark  # noqa: PLC0415

        rc = run_cell_benchmark(args, args.out)
        if rc == 0 and not args.quick and args.out == DEFAULT_OUT:
            print(f"wrote {write_docs(args.out)}")
        return rc
    if args.which == "latency":
        from multiscope_evaluation.latency import run_latency_benchmark  # noqa: PLC0415

        result = run_latency_benchmark(args.out, trials=1 if args.quick else 3)
    elif args.which == "calibration":
        from multiscope_evaluation.calibration_e2e import run_calibration_benchmark  # noqa: PLC0415

        result = run_calibration_benchmark(args.out, trials=2 if args.quick else 5)
    else:
        from multiscope_evaluation.speed import run_speed  # noqa: PLC0415  (heavy imports only when used)

        result = run_speed(args.out, quick=args.quick)
    print(json.dumps(result, indent=2))
    print(f"wrote {args.out / (args.which + '.json')}")
    if not args.quick and args.out == DEFAULT_OUT:
        print(f"wrote {write_docs(args.out)}")
    return 0


def _policies(args: argparse.Namespace) -> int:
    """``benchmark policies``: the comparison into ``accuracy.json`` (``policies``), its figure and judged targets."""
    import statistics  # noqa: PLC0415

    import numpy as np  # noqa: PLC0415

    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415
    from multiscope_estimator.core.filter.config import MultiScopeConfig  # noqa: PLC0415
    from multiscope_estimator.core.filter.multiscope import MultiScope  # noqa: PLC0415
    from multiscope_estimator.core.geometry.objects import load_object  # noqa: PLC0415
    from multiscope_evaluation.policies import (  # noqa: PLC0415
        judge,
        plot_policies,
        policy_figure,
        protocol_key,
        run_policy_comparison,
    )
    from multiscope_evaluation.trials import random_truth_run  # noqa: PLC0415

    trials = 2 if args.quick else args.trials
    filter_seeds = 1 if args.quick else args.filter_seeds
    # another protocol than the headline's is kept beside it, under its own key
    key = "policies" if args.quick else protocol_key(trials, filter_seeds)
    prov = provenance()  # the code the trials run (HEAD may move while they do)
    t0 = time.monotonic()
    pol = run_policy_comparison(
        "wrench",
        range(trials),
        filter_seeds=range(filter_seeds),
        scheduler=args.scheduler,
        workers=args.workers,
        in_process=args.in_process,
    )
    tool, probe = load_object("wrench"), load_object("probe")
    baseline = []
    for s in range(trials):  # the no-data baseline: the estimator's initial particle mean, each filter seed
        truth = np.asarray(random_truth_run("wrench", s).truth)
        for f in range(filter_seeds):
            est = MultiScope(tool, probe, MultiScopeConfig(), np.random.default_rng(f))
            baseline.append(float(np.linalg.norm(est.prior_means[0][:2] - truth[:2]) * 100))
    targets = judge(pol)
    meta = {**prov, "tool": "wrench", "trials": trials, "filter_seeds": filter_seeds,
            "wall_s": time.monotonic() - t0,
            "baseline_cm": statistics.fmean(baseline), "targets": targets}  # fmt: skip
    name = "accuracy_quick.json" if args.quick else "accuracy.json"
    path = args.out / name
    doc = json.loads(path.read_text()) if path.exists() else {}
    doc.update({key: pol, f"{key}_meta": meta})
    args.out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    figure = policy_figure(key).replace(".png", "_quick.png" if args.quick else ".png")
    plot_policies(pol, statistics.fmean(baseline), args.out / figure)
    for policy, entry in pol.items():
        e = entry["wrench"]
        print(f"{policy:7s} tool cm by pokes: {' '.join(f'{v:.2f}' for v in e['tool_trans_cm_mean_by_pokes'])}  "
              f"success: {' '.join(f'{v:.0%}' for v in e['task_success_rate_by_pokes'])}  "
              f"probe cm: {' '.join(f'{v:.2f}' for v in e['probe_trans_cm_mean_by_pokes'])}")  # fmt: skip
    for name_, t in targets.items():
        print(f"{name_}: {'met' if t['met'] else 'MISSED'} {t}")
    print(f"wrote {path}")
    if not args.quick and args.out == DEFAULT_OUT:
        print(f"wrote {write_docs(args.out)}")
    return 0
