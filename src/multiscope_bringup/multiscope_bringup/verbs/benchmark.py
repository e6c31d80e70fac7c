"""``multiscope benchmark {speed,calibration,latency} [--quick] [--out DIR]``: benchmarks that print numbers."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the benchmark verb's arguments."""
    parser.add_argument("which", choices=["speed", "calibration", "latency"], help="which benchmark to run")
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"), help="output directory")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (for a smoke run)")


def run(args: argparse.Namespace) -> int:
    """Run the chosen benchmark, print its JSON and write it under ``--out``."""
    if args.which == "latency":
        from multiscope_bringup.bench_latency import run_latency_benchmark  # noqa: PLC0415

        result = run_latency_benchmark(args.out, trials=1 if args.quick else 3)
    elif args.which == "calibration":
        from multiscope_bringup.bench_calibration import run_calibration_benchmark  # noqa: PLC0415

        result = run_calibration_benchmark(args.out, trials=2 if args.quick else 5)
    else:
        from multiscope_estimator.bench.speed import run_speed  # noqa: PLC0415  (heavy imports only when used)

        result = run_speed(args.out, quick=args.quick)
    print(json.dumps(result, indent=2))
    print(f"wrote {args.out / (args.which + '.json')}")
    return 0
