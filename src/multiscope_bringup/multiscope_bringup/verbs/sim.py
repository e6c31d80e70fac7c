"""``multiscope sim``: the live system over DDS: sim_node, estimator_node and recorder_node as separate processes.

Progress per poke is printed from the estimator's published poses (error against the simulator's ground truth).
When the simulator has finished, the estimator and the recorder are stopped with SIGINT, the bag is estimated
offline through the same pipeline, and ``results.json`` records both; the offline result equals the live one
whenever the node received every message.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

from multiscope_bringup.processes import estimator_counts, start_node, stop_all
from multiscope_bringup.verbs.args import (
    add_fidelity_argument,
    add_object_arguments,
    add_policy_argument,
    resolve_objects,
)

Pose = tuple[float, float, float]
OBJECTS = ("tool", "probe")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the sim verb's arguments."""
    add_object_arguments(parser)
    parser.add_argument(
        "--actions", type=_actions, default=5, help="pokes (default 5); auto: until the estimator says stop (at most 8)"
    )
    add_policy_argument(parser)
    parser.add_argument("--seed", type=int, default=0, help="seed of the simulator and the estimator")
    parser.add_argument("--noise", type=float, default=0.0, help="per-poke wrench noise, percent")
    add_fidelity_argument(parser)
    parser.add_argument(
        "--execution",
        choices=("oracle", "executor"),
        default="oracle",
        help="who moves the arms: sim_node's own poke planner (oracle, default) or the poke_executor node through "
        "sim_node's FollowJointTrajectory controllers (executor: the active policy as a real cell runs it)",
    )
    parser.add_argument("--rate", type=float, default=1.0, help="simulation speed, x real time (default 1)")
    parser.add_argument("--out", type=Path, default=None, help="run directory (default runs/sim-<time>)")


def _actions(text: str) -> int | str:
    """``--actions``: a count (checked by ``run``), or ``auto`` (the estimator's stopping rule decides)."""
    if text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of pokes or 'auto', got {text!r}") from None


def _latency(arrivals: dict[str, list[float]], i: int) -> float:
    """Seconds from the i-th PokeEvent (the estimator saw the release) to the later of the two i-th poses."""
    return max(arrivals["tool"][i], arrivals["probe"][i]) - arrivals["poke"][i]


def run(args: argparse.Namespace) -> int:
    """Validate, then run sim_node with the estimator and the recorder."""
    auto = args.actions == "auto"
    if (not auto and args.actions < 1) or args.rate <= 0:
        print("multiscope sim: error: --actions must be >= 1 (or auto) and --rate > 0", file=sys.stderr)
        return 2
    out: Path = args.out or Path("runs") / time.strftime("sim-%Y%m%d-%H%M%S")
    if out.exists():
        print(f"multiscope sim: error: output directory {out} exists", file=sys.stderr)
        return 2
    try:
        gt = resolve_objects(args)
    except ValueError as err:
        print(f"multiscope sim: error: {err}", file=sys.stderr)
        return 2
    sim_params = {
        "tool": args.tool,
        "probe": args.probe,
        "actions": -1 if auto else args.actions,  # sim_node: -1 runs until the estimator's stopping rule
        "policy": getattr(args, "policy", "active"),
        "seed": args.seed,
        "noise_percent": float(args.noise),
        "fidelity": getattr(args, "fidelity", "cell"),
        "tool_pose": list(gt[0]),
        "probe_pose": list(gt[1]),
        "real_time_factor": float(args.rate),
        "shutdown_when_done": "true",
        "start_delay_s": 0.5,
        "wait_for_subscribers": 2,  # the estimator and the recorder
    }
    sim = ("panda_sim_bridge/lib/panda_sim_bridge/sim_node", sim_params)
    extras: list[tuple[str, dict[str, Any], str]] = []
    if getattr(args, "execution", "oracle") == "executor":
        # sim_node only simulates (its controllers take the goals); the executor makes the pokes and ends the run
        sim_params.update(controllers="true", actions=0, shutdown_when_done="false")
        extras.append((*sim, "sim"))
        executor = {"pokes": -1 if auto else args.actions, "use_sim_time": "true", "shutdown_when_done": "true",
                    # simulated arms: a looser limit than a real cell's 15 N, as the fast touch's overshoot grows with
                    # the reaction latency over DDS (20 kN/m x 1 cm/s x 50 ms: 10 N) on a loaded machine
                    "force_limit_n": 40.0}  # fmt: skip
        sim = ("multiscope_bringup/lib/multiscope_bringup/poke_executor", executor)
    return run_system(
        out,
        (args.tool, args.probe),
        args.seed,
        sim,
        -1 if auto else args.actions,  # -1: as many estimates as pokes detected
        gt,
        "sim" if not extras else "executor",
        {"recommend_every_side": True},  # the tool is turned for a recommendation on its far side
        extras,
    )


OBSERVABILITY_LOG = "observability of the "  # sim_node's log line after each request (then the JSON summary)


def _observability_from_log(log: Path) -> dict[str, Any] | None:
    """The last observability summary sim_node logged (``panda_sim_bridge.core.observability``), if any."""
    if not log.exists():
        return None
    lines = [ln for ln in log.read_text(encoding="utf-8", errors="replace").splitlines() if OBSERVABILITY_LOG in ln]
    if not lines:
        return None
    try:
        summary: dict[str, Any] = json.loads(lines[-1][lines[-1].index("{") :])  # the JSON ends the line
    except (ValueError, IndexError):
        return None
    return summary


def observability_line(obs: dict[str, Any]) -> str:
    """One line for the user: the tool's and the probe's linearised standard deviations (mm)."""
    probe = [obs["std_mm"][k] for k in ("probe_x", "probe_z", "probe_theta")]
    return (
        f"observability of the pokes (linearised std, least observable direction): tool {obs['tool_worst_std_mm']} "
        f"mm, probe x/z/theta {probe} mm (None: not observable; a probe touching with its tip cannot show its "
        "rotation about the tip)"
    )


def run_system(
    out: Path,
    objects: tuple[str, str],
    seed: int,
    source: tuple[str, dict[str, Any]],
    expected: int,
    gt: tuple[Pose, Pose] | None,
    label: str,
    estimator_params: dict[str, Any] | None = None,
    extras: list[tuple[str, dict[str, Any], str]] | None = None,
) -> int:
    """Run estimator_node and recorder_node, then the ``source`` node (sim_node or replay_node), over DDS.

    ``extras``: more nodes (executable, parameters, log name) started before the source and stopped after it.

    Prints each poke's estimate (and its error when ``gt`` is known), stops everything with SIGINT once the source
    has exited and ``expected`` estimates arrived (or 30 s after it exited), estimates the recorded bag offline and
    writes ``results.json`` with the live-versus-offline check.
    """
    import math  # noqa: PLC0415

    import rclpy  # noqa: PLC0415
    from domain_coordinator import domain_id  # noqa: PLC0415
    from geometry_msgs.msg import PoseWithCovarianceStamped  # noqa: PLC0415
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: PLC0415

    from multiscope_msgs.msg import EstimatorStatus, PokeEvent  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import urdf_parameters  # noqa: PLC0415

    out.mkdir(parents=True)
    with domain_id() as did:
        env = {**os.environ, "ROS_DOMAIN_ID": str(did)}
        env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        ctx = rclpy.context.Context()
        rclpy.init(context=ctx, domain_id=int(did))
        node = rclpy.create_node("multiscope_cli", context=ctx)
        poses: dict[str, list[Any]] = {"tool": [], "probe": []}
        # wall-clock arrival of each PokeEvent (published at release) and of each pose: the end-to-end latency
        arrivals: dict[str, list[float]] = {"poke": [], "tool": [], "probe": []}

        def arrived(key: str, store: list[Any] | None = None) -> Any:
            def cb(msg: Any) -> None:
                arrivals[key].append(time.monotonic())
                if store is not None:
                    store.append(msg)

            return cb

        latched = QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
        )
        for obj, received in poses.items():
            node.create_subscription(
                PoseWithCovarianceStamped, f"/multiscope/{obj}/pose", arrived(obj, received), latched
            )
        node.create_subscription(PokeEvent, "/multiscope/poke", arrived("poke"), 10)
        # the estimator's own wall time of each update (live, beside the simulator), by pokes processed. Only a
        # status outside UPDATING counts: the 1 Hz timer's status during an update already counts the new poke
        # (its results are in) but still carries the previous duration, and the update's own status comes only
        # after its recommendation on /multiscope/next_poke, so waiting for it is waiting for the recommendation
        live_update_s: dict[int, float] = {}

        def status(msg: Any) -> None:
            if msg.pokes_processed > 0 and msg.state != EstimatorStatus.STATE_UPDATING:
                live_update_s[int(msg.pokes_processed) - 1] = float(msg.last_update_duration_s)

        node.create_subscription(EstimatorStatus, "/multiscope/status", status, 10)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        spin = threading.Thread(target=executor.spin, daemon=True)
        spin.start()
        procs = {
            "recorder": start_node(
                "multiscope_bringup/lib/multiscope_bringup/recorder_node",
                {"output": str(out / "bag")},
                env,
                out / "recorder.log",
            ),
            "estimator": start_node(
                "multiscope_estimator/lib/multiscope_estimator/estimator_node",
                {
                    "tool": objects[0],
                    "probe": objects[1],
                    "seed": seed,
                    **urdf_parameters(out / "urdf"),
                    **(estimator_params or {}),
                },
                env,
                out / "estimator.log",
            ),
        }
        for exe, params, name in extras or []:
            procs[name] = start_node(exe, params, env, out / f"{name}.log")
        time.sleep(3.0)  # configure and discovery before the first sample
        t0 = time.monotonic()
        procs["source"] = start_node(source[0], source[1], env, out / f"{label}.log")
        print(
            f"MultiSCOPE over DDS (domain {did}): {Path(source[0]).name}, estimator_node, recorder_node; "
            f"tool={objects[0]}, probe={objects[1]}, seed {seed}; logs in {out}"
        )
        shown = 0
        exited: float | None = None
        try:
            while True:
                if len(poses["tool"]) > shown and len(poses["probe"]) > shown:
                    t, p = poses["tool"][shown].pose.pose, poses["probe"][shown].pose.pose
                    text = (
                        f"poke {shown}: t={time.monotonic() - t0:5.1f} s  tool ({t.position.x:.4f}, {t.position.z:.4f})"
                    )
                    if len(arrivals["poke"]) > shown:
                        text += f"  latency {_latency(arrivals, shown):.2f} s"
                    if gt is not None:
                        (tx, tz, _), (px, pz, _) = gt
                        text += (
                            f"  tool error {math.hypot(t.position.x - tx, t.position.z - tz) * 100:.2f} cm"
                            f"  probe error {math.hypot(p.position.x - px, p.position.z - pz) * 100:.2f} cm"
                        )
                    print(text, flush=True)
                    shown += 1
                    continue
                if procs["source"].poll() is not None:
                    exited = exited or time.monotonic()
                    target = len(arrivals["poke"]) if expected < 0 else expected  # auto: every detected poke
                    done = shown >= target and len(live_update_s) >= shown  # the last update's status too
                    if done or time.monotonic() - exited > 30.0:
                        time.sleep(0.5)  # what the estimator published last is on its way to the recorder too
                        break
                time.sleep(0.1)
        finally:
            others = [name for _, _, name in extras or []]
            stop_all((procs[name] for name in ("estimator", "recorder", "source", *others)), timeout_s=20)
            executor.shutdown()
            spin.join(timeout=5)
            node.destroy_node()
            ctx.try_shutdown()
    if procs["source"].returncode != 0:
        print(
            f"multiscope {label}: error: {Path(source[0]).name} failed (see {out / (label + '.log')})", file=sys.stderr
        )
        return 1
    from multiscope_bringup.verbs.estimate import run as estimate  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import WRENCH_TOPIC  # noqa: PLC0415

    est_args = argparse.Namespace(
        bag=out / "bag", tool=objects[0], probe=objects[1], seed=seed, out=out / "offline", quiet=True
    )
    rc = estimate(est_args)
    if rc == 0:
        offline = json.loads((out / "offline" / "results.json").read_text())
        live = [[p.pose.pose.position.x, p.pose.pose.position.z] for p in poses["tool"]]
        same = len(live) == len(offline["actions"]) and all(
            abs(a[0] - b["tool"][0]) < 1e-12 and abs(a[1] - b["tool"][1]) < 1e-12
            for a, b in zip(live, offline["actions"], strict=False)
        )
        offline["live_equals_offline"] = same
        if gt is not None:
            offline["ground_truth"] = {
                obj: dict(zip(("x", "z", "theta"), pose, strict=True)) for obj, pose in zip(OBJECTS, gt, strict=True)
            }
        for i, action in enumerate(offline["actions"]):
            if i < min(len(arrivals["poke"]), len(arrivals["tool"]), len(arrivals["probe"])):
                action["latency_s"] = _latency(arrivals, i)
            if i in live_update_s:  # update_s is the offline estimation's (no simulator beside it)
                action["live_update_s"] = live_update_s[i]
        offline["estimator_received"], offline["estimator_received_source"] = estimator_counts(
            out / "estimator.log", out / "bag"
        )
        # equality is expected whenever the estimator received every message the recorder did
        offline["all_messages_received"] = all(
            offline["estimator_received"].get(f"{a}/{k}") == offline["counts"].get(topic)
            for a in ("panda_1", "panda_2")
            for k, topic in (("joint_states", f"/{a}/joint_states"), ("wrench", WRENCH_TOPIC.format(arm=a)))
        )
        observed = _observability_from_log(out / f"{label}.log")
        if observed is not None:
            offline["simulator"] = {"observability": observed}
        (out / "results.json").write_text(json.dumps(offline, indent=2) + "\n", encoding="utf-8")
        from multiscope_bringup.report import write_report  # noqa: PLC0415

        write_report(out)
        if gt is not None and "error" in offline["tool"]:
            te, pe = offline["tool"]["error"], offline["probe"]["error"]
            print(
                f"final: tool error {te['trans_m'] * 100:.2f} cm, {math.degrees(te['rot_rad']):+.2f} deg; "
                f"probe error {pe['trans_m'] * 100:.2f} cm, {math.degrees(pe['rot_rad']):+.2f} deg"
            )
        if observed is not None:
            print(observability_line(observed))
        print(f"live estimates equal offline estimation of the bag: {same}")
        print(f"run directory: {out}")
    return rc
