"""The ``multiscope`` command-line front end: one verb per job, dispatched to a module that owns it.

Every verb module exposes ``add_arguments(parser)`` and ``run(args) -> int``. Verb modules keep their heavy imports
(numpy, pybullet, rclpy) inside ``run`` so that building the parser, and so ``multiscope --help``, stays fast.
Bad arguments give a one-line error on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import NoReturn

# verb -> (module, one-line help)
VERBS: dict[str, tuple[str, str]] = {
    "demo": ("multiscope_bringup.verbs.demo", "run the main job on the embedded simulated default"),
    "sim": ("multiscope_bringup.verbs.sim", "the live system over DDS: simulator, estimator and recorder nodes"),
    "estimate": ("multiscope_bringup.verbs.estimate", "offline estimation from a recorded bag (no DDS)"),
    "replay": ("multiscope_bringup.verbs.replay", "replay a recorded bag through a live estimator over DDS"),
    "calibrate": (
        "multiscope_bringup.verbs.calibrate",
        "end-effector-to-end-effector ICP calibration of the second arm",
    ),
    "report": ("multiscope_bringup.verbs.report", "regenerate a run directory's report.png from its bag"),
    "recover": ("multiscope_bringup.verbs.recover", "repair the bag of a killed recorder into a new bag"),
    # provided by the multiscope_evaluation package (not a runtime dependency: the verb is left out without it)
    "benchmark": ("multiscope_evaluation.verb", "accuracy, speed, mesh, latency, calibration, load, reliability"),
    "diagnose": ("multiscope_evaluation.diagnose_verb", "research diagnostics and tuning runs (tuning seeds only)"),
}

EXIT_USAGE = 2


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``<prog>: error: <message>`` and exit 2 (argparse would print the whole usage first)."""
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> OneLineParser:
    """Return the top-level parser with every verb registered."""
    parser = OneLineParser(
        prog="multiscope",
        description="MultiSCOPE-ROS: in-hand pose estimation of two grasped objects from joint states and wrenches.",
    )
    sub = parser.add_subparsers(dest="verb", metavar="VERB", parser_class=OneLineParser)
    for verb, (module_name, help_text) in VERBS.items():
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as err:
            if err.name is None or not module_name.startswith(err.name):
                raise
            continue  # an optional package (multiscope_evaluation) that this installation lacks
        verb_parser = sub.add_parser(verb, help=help_text, description=help_text)
        module.add_arguments(verb_parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` and run the chosen verb; return its exit status."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    if args_list and not args_list[0].startswith("-") and args_list[0] not in VERBS:
        # argparse would list every choice over several lines; keep it to one.
        sys.stderr.write(f"multiscope: error: unknown verb {args_list[0]!r} (verbs: {', '.join(VERBS)})\n")
        return EXIT_USAGE
    parser = build_parser()
    args = parser.parse_args(args_list)
    if args.verb is None:
        parser.print_help()
        return EXIT_USAGE
    module_name, _ = VERBS[args.verb]
    result: int = importlib.import_module(module_name).run(args)
    return result


if __name__ == "__main__":
    raise SystemExit(main())
