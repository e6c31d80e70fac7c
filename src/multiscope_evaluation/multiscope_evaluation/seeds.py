"""Tuning seeds: sim seeds from ``TUNING_SEED_BASE`` on, never the benchmark's (0..); the scripts' ``--first``.

Every tuning and diagnostic script takes its first sim seed as ``--first`` and refuses one below the base: the
argument and its check are written here once.
"""

from __future__ import annotations

import argparse

TUNING_SEED_BASE = 1000  # the benchmark uses seeds 0..; tuning never does


def add_first_seed(parser: argparse.ArgumentParser, default: int = TUNING_SEED_BASE) -> None:
    """Add ``--first`` (the first sim seed, at least ``TUNING_SEED_BASE``) to ``parser``."""
    parser.add_argument("--first", type=int, default=default, help=f"first sim seed (>= {TUNING_SEED_BASE})")


def check_first_seed(parser: argparse.ArgumentParser, first: int) -> None:
    """Exit through ``parser.error`` where ``first`` is one of the benchmark's seeds (below ``TUNING_SEED_BASE``)."""
    if first < TUNING_SEED_BASE:
        parser.error(f"--first {first}: tuning never uses the benchmark's seeds (< {TUNING_SEED_BASE})")
