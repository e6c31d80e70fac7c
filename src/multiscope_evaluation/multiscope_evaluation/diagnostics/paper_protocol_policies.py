"""Next-poke policies under the paper's protocol (truth at the prior's centre, as ``./multiscope demo``), tuning seeds.

    ./multiscope diagnose paper_protocol_policies [--first 1000] [--sets 20] [--actions 5]
        [POLICY ...] [--set FIELD=VALUE ...]

Each sim seed is one run of ``DemoSettings`` defaults (wrench and probe at [0, 0, 0]_EE) under each policy
(``active``, ``spread``, ``random``); ``--set`` overrides a ``PolicyConfig`` field for ``active``. Prints the tool's
and the probe's translation mean (median) and the task success after each poke, and each run's final errors. What
chose the demo's default policy (closing note of issue 15); the random-truth comparison is ``benchmark policies``.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
from multiprocessing import Pool
from typing import Any

import numpy as np

from multiscope_bringup.sim_pipeline import DemoSettings, run_sim_demo
from multiscope_evaluation.policies import field_value
from multiscope_evaluation.seeds import add_first_seed, check_first_seed
from multiscope_evaluation.task import task_success


def _run(job: tuple[str, int, int, tuple[tuple[str, Any], ...]]) -> tuple[str, int, list[tuple[float, float, bool]]]:
    policy, seed, actions, overrides = job
    settings = dataclasses.replace(
        DemoSettings(),
        policy=policy,
        seed=seed,
        actions=actions,
        policy_overrides=overrides if policy == "active" else (),
    )
    rows: list[Any] = []
    run_sim_demo(settings, None, rows.append)
    truth = np.asarray(settings.tool_pose, dtype=np.float64)
    return (
        policy,
        seed,
        [(r.tool_trans_err_cm, r.probe_trans_err_cm, task_success(np.asarray(r.tool_mean), truth)) for r in rows],
    )


def main(argv: list[str] | None = None) -> int:
    """Run the policies on the seeds and print their by-pokes rows."""
    parser = argparse.ArgumentParser(
        prog="multiscope diagnose paper_protocol_policies", description=__doc__.splitlines()[0]
    )
    parser.add_argument("policies", nargs="*", default=["active", "spread"])
    add_first_seed(parser)
    parser.add_argument("--sets", type=int, default=20, help="sim seeds first..")
    parser.add_argument("--actions", type=int, default=5)
    parser.add_argument("--set", action="append", default=[], help="FIELD=VALUE of PolicyConfig for active")
    args = parser.parse_args(argv)
    check_first_seed(parser, args.first)
    overrides = tuple((k, field_value(v)) for k, _, v in (s.partition("=") for s in args.set))
    jobs = [(p, s, args.actions, overrides) for s in range(args.first, args.first + args.sets) for p in args.policies]
    with Pool(2) as pool:
        out = pool.map(_run, jobs)
    for policy in args.policies:
        runs = [rows for p, _, rows in out if p == policy]
        for k in range(args.actions):
            at = [rows[min(k, len(rows) - 1)] for rows in runs]
            tool, probe = [a[0] for a in at], [a[1] for a in at]
            print(
                f"{policy} {k + 1} tool {statistics.fmean(tool):.2f} (med {statistics.median(tool):.2f}) probe "
                f"{statistics.fmean(probe):.2f} (med {statistics.median(probe):.2f}) "
                f"succ {100 * statistics.fmean(float(a[2]) for a in at):.0f}%"
            )
        finals = [(s, round(rows[-1][0], 2), round(rows[-1][1], 2)) for p, s, rows in out if p == policy]
        print(policy, "per seed final tool/probe cm:", finals)
    return 0


if __name__ == "__main__":  # the pool spawns workers: the guard keeps them from running main()
    raise SystemExit(main())
