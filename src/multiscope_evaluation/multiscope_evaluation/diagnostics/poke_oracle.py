"""What another choice of one active poke would give: the ranking's candidates tried, one at a time, at poke K.

    ./multiscope diagnose poke_oracle [--first 1370] [--sets 10] [--poke 3] [--ranks 12]
    ./multiscope diagnose poke_oracle --seeds 1300,1304 [--poke 3] [--ranks 12]

Each trial (sim seeds ``first``.., random truth, wrench, filter seed 1000) runs ``active`` to poke K once per rank
j < ``ranks``: the pokes before K as the policy chose them, poke K the ranking's candidate j tried first
(``DemoSettings.pick_poke`` / ``pick_rank``; j = 0 is the policy itself). Prints, after poke K, task success and tool
error per rank, and per trial which ranks succeed; "oracle" counts the trials where some rank does (what a perfect
choice of that one poke among the first ``ranks`` would give). Appends the run, stamped with commit and machine, to
``benchmarks/results/poke_oracle.jsonl``. Tuning seeds only (>= 1000). About 4 s per run and poke on a 2-core VM.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from multiscope_estimator.bench.provenance import append_stamped
from multiscope_evaluation.oracle import oracle_table, rank_names, table_rows
from multiscope_evaluation.policies import run_policy_comparison
from multiscope_evaluation.seeds import TUNING_SEED_BASE, add_first_seed


def main(argv: list[str] | None = None) -> int:
    """Run every rank at poke K and print the table."""
    parser = argparse.ArgumentParser(prog="multiscope diagnose poke_oracle", description=__doc__.splitlines()[0])
    add_first_seed(parser, 1370)
    parser.add_argument("--sets", type=int, default=10, help="trials (sim seeds first..)")
    parser.add_argument("--seeds", default="", help="sim seeds, comma-separated (instead of --first and --sets)")
    parser.add_argument("--poke", type=int, default=3, help="the poke whose choice is varied (1-based)")
    parser.add_argument("--ranks", type=int, default=12, help="ranking candidates tried at that poke")
    args = parser.parse_args(argv)
    try:
        listed = [int(v) for v in args.seeds.split(",")] if args.seeds else []
        seeds = listed or list(range(args.first, args.first + args.sets))
    except ValueError:
        parser.error(f"--seeds {args.seeds!r}: integers separated by commas")
    if min(seeds) < TUNING_SEED_BASE:
        parser.error(f"seed {min(seeds)}: tuning never uses the benchmark's seeds (< {TUNING_SEED_BASE})")
    if args.poke < 1 or args.ranks < 1 or args.sets < 1:
        parser.error("--poke, --ranks and --sets must be >= 1")
    result = run_policy_comparison(
        "wrench",
        seeds,
        tuple(rank_names(args.poke, args.ranks)),
        filter_seeds=range(TUNING_SEED_BASE, TUNING_SEED_BASE + 1),
    )
    table = oracle_table(result, seeds, args.poke, args.ranks)
    print(f"after poke {args.poke}, {len(seeds)} trials (sim seeds {', '.join(map(str, seeds))}):")
    print("\n".join(table_rows(table, len(seeds))))
    print("per trial, ranks 0.. (+: task success):")
    print("\n".join(f"  {seed}: {marks}" for seed, marks in table["per_trial"].items()))
    out = Path("benchmarks/results/poke_oracle.jsonl")
    fields = {"seeds": seeds, "poke": args.poke, "ranks": args.ranks, "table": table}
    doc = append_stamped(out, fields)
    print(f"appended {out} at {doc['commit']}")
    return 0


if __name__ == "__main__":  # Dask spawns workers: the guard keeps them from running main()
    raise SystemExit(main())
