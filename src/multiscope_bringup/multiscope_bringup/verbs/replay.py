"""``multiscope replay BAG``: replay a recording through a live estimator over DDS and record the new run.

The bag's inputs (joint states, wrenches, descriptions, ground truth) are published by ``replay_node`` with their
original timing; a fresh ``estimator_node`` and ``recorder_node`` run beside it (the bag's own estimator outputs are
not replayed). The new recording is then estimated offline and checked against the live estimates.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the replay verb's arguments."""
    parser.add_argument("bag", type=Path, help="rosbag2 directory (MCAP)")
    parser.add_argument("--tool", default="wrench", help="tool: built-in name or mesh path (default wrench)")
    parser.add_argument("--probe", default="probe", help="probe: built-in name or mesh path (default probe)")
    parser.add_argument("--seed", type=int, default=0, help="estimator seed")
    parser.add_argument("--rate", type=float, default=1.0, help="replay speed factor (default 1)")
    parser.add_argument("--out", type=Path, default=None, help="run directory (default runs/replay-<time>)")


def run(args: argparse.Namespace) -> int:
    """Validate the bag, then run the replay with an estimator and a recorder."""
    from multiscope_bringup.bag import BagError  # noqa: PLC0415
    from multiscope_bringup.offline import count_pokes  # noqa: PLC0415
    from multiscope_bringup.verbs.sim import run_system  # noqa: PLC0415

    if args.rate <= 0:
        print("multiscope replay: error: --rate must be > 0", file=sys.stderr)
        return 2
    out: Path = args.out or Path("runs") / time.strftime("replay-%Y%m%d-%H%M%S")
    if out.exists():
        print(f"multiscope replay: error: output directory {out} exists", file=sys.stderr)
        return 2
    try:
        expected = count_pokes(args.bag)
    except BagError as err:
        print(f"multiscope replay: error: {err}", file=sys.stderr)
        return 2
    params = {
        "bag": str(args.bag.resolve()),
        "rate": float(args.rate),
        "shutdown_when_done": "true",
        "start_delay_s": 2.0,
        "wait_for_subscribers": 2,  # the estimator and the recorder
    }
    return run_system(
        out,
        (args.tool, args.probe),
        args.seed,
        ("multiscope_bringup/lib/multiscope_bringup/replay_node", params),
        expected,
        None,
        "replay",
    )
