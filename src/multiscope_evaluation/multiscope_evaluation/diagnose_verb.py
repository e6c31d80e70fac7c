"""``multiscope diagnose NAME [ARGS...]``: the research diagnostics and tuning runs (sim seeds >= 1000 only).

Each is a module of ``multiscope_evaluation.diagnostics`` with its own arguments (``multiscope diagnose NAME
--help``); each refuses seeds below ``seeds.TUNING_SEED_BASE`` and appends its run, stamped with commit and machine,
to ``benchmarks/results/<its file>.jsonl``.
"""

from __future__ import annotations

import argparse
import importlib

DIAGNOSTICS = {
    "tune": "the filter's and the polish's candidates on random-truth runs (tuning.jsonl, docs/TUNING.md)",
    "tune_policy": "next-poke policies after each poke (policy_tuning.jsonl)",
    "tune_stop": "stopping rules replayed on recorded policy runs",
    "tune_noise": "the polish under wrench noise, per arm (noise_tuning.jsonl)",
    "competing_answers": "the other pose pairs that explain every poke, by poke count (competing_answers.jsonl)",
    "poke_oracle": "the ranking's other candidates tried at one poke (poke_oracle.jsonl)",
    "poke_consistency": "the simulated pokes against the estimator's contact model (poke_consistency.jsonl)",
    "truth_basin": "whether the polish started at the truth stays there (truth_basin.jsonl)",
    "paper_protocol_policies": "next-poke policies under the paper's protocol (truth at the prior's centre)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the diagnose verb's arguments: the diagnostic's name, then its own arguments."""
    parser.add_argument(
        "which",
        choices=sorted(DIAGNOSTICS),
        metavar="NAME",
        help="; ".join(f"{k}: {v}" for k, v in DIAGNOSTICS.items()),
    )
    parser.add_argument("rest", nargs=argparse.REMAINDER, help="the diagnostic's own arguments (NAME --help)")


def run(args: argparse.Namespace) -> int:
    """Run the chosen diagnostic with its own arguments; returns its exit status."""
    module = importlib.import_module(f"multiscope_evaluation.diagnostics.{args.which}")
    status: int = module.main(list(args.rest))
    return status
