"""How many answers explain the pokes after each poke: the competing answers of the active policy's runs.

    ./multiscope diagnose competing_answers [--first 1000] [--sets 10] [--starts 32] [--pokes 5]

Tuning seeds only (>= 1000, never the benchmark's); see ``multiscope_evaluation/answers.py``. Prints the table
by poke count and appends the run, stamped with commit and machine, to ``benchmarks/results/competing_answers.jsonl``
(BENCHMARKS.md shows every run). About 1 min per run of 5 pokes at 32 starts on a 2-core VM.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from multiscope_estimator.bench.provenance import append_stamped
from multiscope_evaluation.answers import answer_runs, summarise, table_rows
from multiscope_evaluation.seeds import add_first_seed, check_first_seed


def main(argv: list[str] | None = None) -> int:
    """Run the active policy with the competing-answer search and print the table."""
    parser = argparse.ArgumentParser(prog="multiscope diagnose competing_answers", description=__doc__.splitlines()[0])
    add_first_seed(parser)
    parser.add_argument("--sets", type=int, default=10, help="runs (sim seeds first..)")
    parser.add_argument("--starts", type=int, default=32, help="prior-wide pair starts per update")
    parser.add_argument("--pokes", type=int, default=5, help="pokes per run")
    parser.add_argument("--keep", type=int, default=0, help="starts polished in full after screening (0: all)")
    args = parser.parse_args(argv)
    check_first_seed(parser, args.first)
    records = answer_runs(args.first, args.sets, args.starts, args.pokes, keep=args.keep)
    table = summarise(records, args.pokes)
    print("\n".join(table_rows(table)))
    out = Path("benchmarks/results/competing_answers.jsonl")
    fields = {"first": args.first, "sets": args.sets, "starts": args.starts, "keep": args.keep, "table": table}
    fields["runs"] = records
    doc = append_stamped(out, fields)
    print(f"appended {out} at {doc['commit']}")
    return 0


if __name__ == "__main__":  # Dask spawns workers: the guard keeps them from running main()
    raise SystemExit(main())
