"""``multiscope report DIR``: (re)generate ``DIR/report.png`` from the run's recorded bag."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the report verb's arguments."""
    parser.add_argument("run_dir", type=Path, help="a run directory holding bag/")


def run(args: argparse.Namespace) -> int:
    """Render the report."""
    from multiscope_bringup.report import write_report  # noqa: PLC0415

    if not (args.run_dir / "bag").exists():
        print(f"multiscope report: error: {args.run_dir / 'bag'} not found", file=sys.stderr)
        return 2
    try:
        path = write_report(args.run_dir)
    except (ValueError, OSError) as err:
        print(f"multiscope report: error: {err}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0
