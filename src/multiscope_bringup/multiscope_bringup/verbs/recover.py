"""``multiscope recover BAG OUT``: repair the bag of a killed recorder (complete messages into a new bag)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the recover verb's arguments."""
    parser.add_argument("bag", type=Path, help="the broken bag directory or .mcap file")
    parser.add_argument("out", type=Path, help="the new bag directory")


def run(args: argparse.Namespace) -> int:
    """Recover and print the message counts."""
    from multiscope_bringup.recover import recover_bag  # noqa: PLC0415

    try:
        counts = recover_bag(args.bag, args.out)
    except (FileNotFoundError, FileExistsError, OSError) as err:
        print(f"multiscope recover: error: {err}", file=sys.stderr)
        return 2
    print(f"recovered {sum(counts.values())} messages on {len(counts)} topics into {args.out}")
    return 0
