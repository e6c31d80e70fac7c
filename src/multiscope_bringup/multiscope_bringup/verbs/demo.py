"""``multiscope demo``: the simulated main job, end to end, recorded to MCAP.

Two simulated Pandas (pybullet) hold the wrench and the probe at the paper's ground truth [0, 0, 0]_EE and poke
them together; the estimator sees only joint states and libfranka-convention wrenches (weight, bias and noise
included), detects each poke, zeroes it on the static window, and runs MultiSCOPE after every poke.

By default this is the live system over DDS (``multiscope sim`` with its defaults: sim_node, estimator_node and
recorder_node as processes). ``--in-process`` runs the same pipeline in one process without DDS (deterministic,
used by the tests and the bag fixtures; writes ``<run>/bag`` and ``<run>/result.json``); ``--analytic`` replaces
the physics with the statics model of ``multiscope_estimator.core.sensing.synthetic``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from multiscope_bringup.verbs.args import (
    add_fidelity_argument,
    add_object_arguments,
    add_policy_argument,
    resolve_objects,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the demo verb's arguments."""
    add_object_arguments(parser)
    parser.add_argument("--actions", type=int, default=5, help="number of pokes (default: 5)")
    add_policy_argument(parser)
    parser.add_argument(
        "--execution",
        choices=("oracle", "executor"),
        default="oracle",
        help="in-process, active: who turns a recommended line into motion: the simulator's oracle (default; the true "
        "mesh's ray-cast) or the poke executor's core (planned from the estimates, run against the truth)",
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    parser.add_argument("--noise", type=float, default=0.0, help="per-poke wrench noise, percent (paper Sec. V-C)")
    add_fidelity_argument(parser)
    parser.add_argument("--analytic", action="store_true", help="analytic statics instead of the pybullet sim")
    parser.add_argument("--in-process", action="store_true", help="one process, no DDS (deterministic)")
    parser.add_argument("--out", type=Path, default=None, help="run directory (default: runs/demo-<time>)")


def _fail(msg: str) -> int:
    print(f"multiscope demo: error: {msg}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Run the demo and write ``result.json`` (and the bag) into the run directory."""
    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415
    from multiscope_estimator.core.common.errors import EstimatorError  # noqa: PLC0415

    if args.actions < 1:
        return _fail("--actions must be >= 1")
    if not (args.in_process or args.analytic):
        from multiscope_bringup.verbs import sim  # noqa: PLC0415

        return int(sim.run(argparse.Namespace(**{**vars(args), "rate": 2.0})))
    try:
        tool_pose, probe_pose = resolve_objects(args)
    except ValueError as err:
        return _fail(str(err))
    if args.analytic and args.probe != "probe":
        return _fail("--analytic models the built-in probe only")
    out: Path = args.out or Path("runs") / time.strftime("demo-%Y%m%d-%H%M%S")
    if out.exists():
        return _fail(f"output directory {out} exists (refusing to overwrite)")
    mode = "analytic" if args.analytic else "pybullet"
    print(
        f"MultiSCOPE demo ({mode}): tool={args.tool} probe={args.probe}, truth (m, m, rad) tool "
        f"{[round(v, 4) for v in tool_pose]} probe {[round(v, 4) for v in probe_pose]}, {args.actions} pokes, "
        f"seed {args.seed}, noise {args.noise}%" + ("" if args.analytic else f", fidelity {args.fidelity}")
    )
    print("poke  tool_err_cm  tool_rot_deg  probe_err_cm  probe_rot_deg  update_s  memory_dropped")

    def show(row: Any) -> None:
        print(
            f"{row.action:4d}  {row.tool_trans_err_cm:11.2f}  {row.tool_rot_err_deg:12.1f}  "
            f"{row.probe_trans_err_cm:12.2f}  {row.probe_rot_err_deg:13.1f}  {row.update_s:8.2f}  "
            f"{row.memory_dropped}",
            flush=True,
        )

    out.mkdir(parents=True)
    report: dict[str, Any] = {}  # the simulator's: observability of the pokes, sequences planned
    try:
        if args.analytic:
            from multiscope_bringup.analytic_demo import run_analytic_demo  # noqa: PLC0415

            rows = run_analytic_demo(args.tool, args.actions, args.seed, tool_pose, probe_pose, show)
        else:
            from multiscope_bringup.sim_pipeline import DemoSettings, run_sim_demo  # noqa: PLC0415
            from panda_sim_bridge.core.fidelity import fidelity_named  # noqa: PLC0415

            settings = DemoSettings(
                tool=args.tool,
                probe=args.probe,
                tool_pose=tool_pose,
                probe_pose=probe_pose,
                actions=args.actions,
                policy=args.policy,
                execution=args.execution,
                noise_percent=args.noise,
                seed=args.seed,
                fidelity=fidelity_named(args.fidelity),
            )
            rows = run_sim_demo(settings, out / "bag", show, report=report)
            from multiscope_bringup.verbs.sim import observability_line  # noqa: PLC0415

            print(observability_line(report["observability"]))
    except EstimatorError as err:
        return _fail(str(err))
    if len(rows) < args.actions:
        print(f"multiscope demo: warning: {len(rows)} of {args.actions} pokes were detected", file=sys.stderr)
    result = {
        **provenance(),
        "mode": mode,
        "settings": {k: v for k, v in vars(args).items() if k != "out"},
        "ground_truth": {"tool": list(tool_pose), "probe": list(probe_pose)},
        "actions": [vars(r) for r in rows],
        "simulator": report,
    }
    (out / "result.json").write_text(json.dumps(result, indent=2, default=str) + "\n", encoding="utf-8")
    print(f"wrote {out / 'result.json'}" + ("" if args.analytic else f" and the bag {out / 'bag'}"))
    return 0
