"""``multiscope estimate BAG``: offline estimation from a recorded bag (no DDS), the live node's code path.

A bag the estimator recorded names its own cell. A bag of real drivers needs the cell described: the cell's parameter
file (``--params``, the file the live nodes were started with: its cell, and the estimator's section for the objects,
the detector and the filter) and/or the flags below; URDFs then come from the files or the bag's
``robot_description``, base poses from the bag's ``/tf_static``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the estimate verb's arguments."""
    parser.add_argument("bag", type=Path, help="rosbag2 directory (MCAP) or a single .mcap file")
    parser.add_argument("--tool", default=None, help="tool: built-in name or mesh path (default: --params', or wrench)")
    parser.add_argument("--probe", default=None, help="probe: built-in name or mesh (default: --params', or probe)")
    parser.add_argument("--arms", default=None, help="tool arm and probe arm names (default panda_1,panda_2)")
    cell = parser.add_argument_group("cell of a bag without the estimator's spec (flags override --params)")
    cell.add_argument("--params", type=Path, default=None, help="the cell's ROS 2 parameter file")
    for flag, what in (
        ("joint-state-topic", "joint-state topic template, {arm} replaced (default {arm}/joint_states)"),
        ("wrench-topic", "external-wrench topic template"),
        ("ee-frame", "EE (stiffness) frame template of the wrenches"),
        ("base-frame", "base frame template, looked up in /tf_static (default {arm}_link0)"),
        ("world-frame", "frame of the base poses (default world)"),
        ("namespace", "namespace relative topic templates resolve under (default /)"),
        ("tool-arm-urdf", "URDF file of the tool arm (default: the bag's robot_description)"),
        ("probe-arm-urdf", "URDF file of the probe arm"),
    ):
        cell.add_argument(f"--{flag}", default=None, help=what)
    parser.add_argument("--seed", type=int, default=None, help="filter seed (default: --params', or 0)")
    parser.add_argument("--out", type=Path, default=None, help="write results.json into this new directory")


def _error(mean: Any, truth: Any) -> dict[str, float]:
    """``trans_m``: distance in the x-z plane; ``rot_rad``: estimate minus truth, wrapped to (-pi, pi]."""
    from multiscope_estimator.core.geometry.se3 import wrap_angle  # noqa: PLC0415

    return {
        "trans_m": float(((mean[:2] - truth[:2]) ** 2).sum() ** 0.5),
        "rot_rad": float(wrap_angle(mean[2] - truth[2])),
    }


def run(args: argparse.Namespace) -> int:
    """Estimate, print one line per poke, optionally write ``results.json``."""
    from multiscope_bringup.bag import BagError  # noqa: PLC0415
    from multiscope_bringup.bag_cell import CellError  # noqa: PLC0415
    from multiscope_bringup.offline import estimate_bag  # noqa: PLC0415
    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415
    from multiscope_estimator.core.common.errors import EstimatorError  # noqa: PLC0415
    from multiscope_estimator.core.pipeline import PipelineConfig  # noqa: PLC0415
    from multiscope_estimator.node.estimator_params import declared_defaults  # noqa: PLC0415

    quiet = bool(getattr(args, "quiet", False))  # a caller that prints its own per-poke lines (multiscope sim)
    if args.out is not None and args.out.exists():
        print(f"multiscope estimate: error: output directory {args.out} exists", file=sys.stderr)
        return 2
    try:
        cell = cell_from_args(args)
        # flags win over the file's estimator section, it over the node's declared defaults
        given = {**declared_defaults(), **dict(cell.estimator)}
        args.tool = args.tool or str(given["tool"])
        args.probe = args.probe or str(given["probe"])
        args.seed = args.seed if args.seed is not None else int(given["seed"])
        res = estimate_bag(
            args.bag,
            args.tool,
            args.probe,
            cell,
            PipelineConfig(seed=args.seed),
            None
            if quiet
            else lambda r: print(
                f"poke {r.action_index}: tool {r.tool.mean.round(4).tolist()} "
                f"probe {r.probe.mean.round(4).tolist()} ({r.duration_s:.2f} s)"
            ),
        )
    except (BagError, CellError, EstimatorError, ValueError) as err:
        print(f"multiscope estimate: error: {err}", file=sys.stderr)
        return 2
    for warning in res.warnings:
        print(f"multiscope estimate: warning: {warning}", file=sys.stderr)
    if not res.results:
        print("multiscope estimate: error: no poke detected in the bag", file=sys.stderr)
        return 1
    out = {**provenance(), "bag": str(args.bag), "seed": args.seed, "rejected": res.rejected, "counts": res.counts}
    names = {"tool": args.tool, "probe": args.probe}
    for name, est in (("tool", res.results[-1].tool), ("probe", res.results[-1].probe)):
        entry: dict[str, object] = {
            "name": names[name],
            "estimate": dict(zip(("x", "z", "theta"), est.mean.tolist(), strict=True)),
        }
        if name in res.ground_truth:
            entry["ground_truth"] = dict(zip(("x", "z", "theta"), res.ground_truth[name].tolist(), strict=True))
            entry["error"] = _error(est.mean, res.ground_truth[name])
        out[name] = entry
    actions: list[dict[str, object]] = []
    for r in res.results:
        action: dict[str, object] = {
            "index": r.action_index,
            "tool": r.tool.mean.tolist(),
            "probe": r.probe.mean.tolist(),
            "update_s": r.duration_s,
        }
        for name, est in (("tool", r.tool), ("probe", r.probe)):
            if name in res.ground_truth:
                action[f"{name}_error"] = _error(est.mean, res.ground_truth[name])
        actions.append(action)
    out["actions"] = actions
    if not quiet:
        print(json.dumps({k: out[k] for k in ("tool", "probe", "rejected")}, indent=2))
    if args.out is not None:
        args.out.mkdir(parents=True)
        (args.out / "results.json").write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
        if not quiet:
            print(f"wrote {args.out / 'results.json'}")
    return 0


def cell_from_args(args: argparse.Namespace) -> Any:
    """The ``BagCell`` of ``--params`` and the cell flags (flags win); raises ``CellError``."""
    import dataclasses  # noqa: PLC0415

    from multiscope_bringup.bag_cell import BagCell, CellError, from_parameter_file  # noqa: PLC0415

    params = getattr(args, "params", None)
    cell = from_parameter_file(params) if params is not None else BagCell()
    if getattr(args, "arms", None):
        arms = tuple(args.arms.split(","))
        if len(arms) != 2:
            raise CellError("--arms needs TOOL_ARM,PROBE_ARM")
        cell = dataclasses.replace(cell, arms=arms)
    names = ("joint_state_topic", "wrench_topic", "ee_frame", "base_frame", "world_frame", "namespace")
    cell = dataclasses.replace(cell, **{k: getattr(args, k) for k in names if getattr(args, k, None)})
    urdfs = [getattr(args, f"{r}_arm_urdf", None) or u for r, u in zip(("tool", "probe"), cell.urdf_files, strict=True)]
    return dataclasses.replace(cell, urdf_files=(urdfs[0], urdfs[1]))
