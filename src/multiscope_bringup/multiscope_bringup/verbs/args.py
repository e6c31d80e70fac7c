"""Argument types shared by the verbs."""

from __future__ import annotations

import argparse
from collections.abc import Callable


def float_list(count: int, what: str) -> Callable[[str], tuple[float, ...]]:
    """An argparse type for ``count`` comma-separated floats; ``what`` names them in the error (e.g. "X,Z,THETA")."""

    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in text.split(","))
        except ValueError:
            values = ()
        if len(values) != count:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return values

    return parse


SE2_DEG = float_list(3, "X,Z,THETA_DEG (m, m, deg)")


def add_object_arguments(parser: argparse.ArgumentParser) -> None:
    """``--tool``, ``--probe`` (built-in name or mesh path) and the true in-hand poses (``--random-gt`` or offsets)."""
    parser.add_argument(
        "--tool", default="wrench", help="tool: built-in (wrench, hex_key, pawl, gear) or a .stl/.obj/.ply in metres"
    )
    parser.add_argument("--probe", default="probe", help="probe: built-in (probe) or a .stl/.obj/.ply in metres")
    parser.add_argument(
        "--random-gt",
        action="store_true",
        help="draw both true in-hand poses uniformly among valid grasps in the estimator's prior (seeded by --seed)",
    )
    parser.add_argument(
        "--gt-offset", type=SE2_DEG, default=None, help="true tool in-hand pose X,Z (m), THETA (deg); default 0,0,0"
    )
    parser.add_argument(
        "--probe-gt-offset",
        type=SE2_DEG,
        default=None,
        help="true probe in-hand pose X,Z (m), THETA (deg); default 0,0,0",
    )


def resolve_objects(args: argparse.Namespace) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The true (tool, probe) in-hand poses in (m, m, rad); raises ``ValueError`` with a one-line reason.

    Also checks that both objects load (built-in name or a usable mesh) before anything starts.
    """
    import math  # noqa: PLC0415

    from multiscope_estimator.core.common.errors import EstimatorError  # noqa: PLC0415
    from multiscope_estimator.core.geometry.objects import load_mesh  # noqa: PLC0415

    for what in ("tool", "probe"):
        try:
            load_mesh(getattr(args, what))
        except EstimatorError as err:
            raise ValueError(f"--{what}: {err}") from err
    if args.random_gt and (args.gt_offset is not None or args.probe_gt_offset is not None):
        raise ValueError("--random-gt draws both poses; do not combine it with --gt-offset/--probe-gt-offset")
    if args.random_gt:
        from multiscope_bringup.truth import random_ground_truth  # noqa: PLC0415

        try:
            return random_ground_truth(args.tool, args.probe, args.seed)
        except EstimatorError as err:
            raise ValueError(f"--random-gt: {err}") from err
    tool = args.gt_offset or (0.0, 0.0, 0.0)
    probe = args.probe_gt_offset or (0.0, 0.0, 0.0)
    return (
        (tool[0], tool[1], math.radians(tool[2])),
        (probe[0], probe[1], math.radians(probe[2])),
    )


def add_policy_argument(parser: argparse.ArgumentParser) -> None:
    """``--policy``: how the simulator chooses the pokes after the first (``sim_node``'s ``policy``)."""
    parser.add_argument(
        "--policy",
        choices=("active", "spread", "random"),
        default="active",
        help="the estimator's recommendation (active, default: what a real cell runs, BENCHMARKS.md), the planner's "
        "novel directions on the true grasp (spread) or any reachable poke (random)",
    )


def fidelity_name(text: str) -> str:
    """An argparse type: ``text`` if it names a fidelity (``panda_sim_bridge.core.fidelity.fidelity_named``)."""
    from panda_sim_bridge.core.fidelity import fidelity_named  # noqa: PLC0415

    try:
        fidelity_named(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return text


def add_fidelity_argument(parser: argparse.ArgumentParser, default: str = "cell", help_text: str | None = None) -> None:
    """``--fidelity``: how far the simulated cell departs from the estimator's model (``sim_node``'s ``fidelity``)."""
    parser.add_argument(
        "--fidelity",
        type=fidelity_name,
        default=default,
        help=help_text
        or f"the simulated cell: cell (default {default}: friction, a compliant grasp, a Franka's 1 kHz wrench "
        "estimate, encoder noise, a 2 mm probe-base residual, objects as made), ideal (the estimator's own model), "
        "or deviations joined by + (friction, grasp, wrench_sensing, encoders, base_residual, mesh_tolerance)",
    )
