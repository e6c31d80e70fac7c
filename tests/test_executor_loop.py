"""The loop closed over ROS interfaces only: estimator_node -> poke_executor -> sim_node's trajectory controllers ->
simulated physics -> the drivers' topics -> estimator_node, three processes over DDS (``multiscope sim --execution
executor``). Judged on the recording: every poke made through FollowJointTrajectory goals, each guarded approach
cancelled at contact, no poke of the simulator's own, the final estimate against the no-data baseline."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from multiscope_bringup import cli

POKES = 5


def _messages(bag: Path, topic: str) -> list[Any]:
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    from multiscope_bringup.bag import typestore  # noqa: PLC0415

    with AnyReader([bag], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=conns)]


@pytest.mark.ros
@pytest.mark.slow
def test_the_executor_closes_the_loop_through_the_controllers(tmp_path: Path) -> None:
    from multiscope_estimator.core.filter.multiscope import MultiScope  # noqa: PLC0415
    from multiscope_estimator.core.spec import EstimatorSpec  # noqa: PLC0415
    from multiscope_evaluation.trials import _model  # noqa: PLC0415

    out = tmp_path / "loop"
    argv = ["sim", "--execution", "executor", "--actions", str(POKES), "--fidelity", "ideal", "--rate", "1"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    events = [json.loads(m.data) for m in _messages(out / "bag", "/poke_executor/events")]
    assert [e["result"] for e in events].count("contact") == POKES, events
    assert len(results["actions"]) == POKES  # every poke the executor made, detected by the estimator
    assert _messages(out / "bag", "/sim/poke") == []  # the simulator made none of its own
    # the probe arm's goals: each approach of each poke cancelled at its contact (STATUS_CANCELED = 5), the
    # rest succeeded; the tool arm's only when the tool turned
    final: dict[bytes, int] = {}
    for msg in _messages(out / "bag", "/panda_2/fr3_arm_controller/follow_joint_trajectory/_action/status"):
        for st in msg.status_list:
            final[bytes(st.goal_info.goal_id.uuid)] = int(st.status)
    assert list(final.values()).count(5) >= 2 * POKES, final  # the fast touch and the slow one, per poke
    assert set(final.values()) <= {4, 5}, final  # succeeded or cancelled: nothing aborted
    # the final estimate against the estimator's own no-data answer on this run (its prior particles' mean)
    spec = EstimatorSpec.from_json(_messages(out / "bag", "/multiscope/config")[0].data)
    cfg = spec.pipeline_config().filter
    prior = MultiScope(_model(spec.tool), _model(spec.probe), cfg, np.random.default_rng(spec.seed)).prior_means
    baseline_cm = 100.0 * float(np.linalg.norm(prior[0][:2]))  # the truth is the nominal grasp (0, 0, 0)
    error_cm = 100.0 * results["tool"]["error"]["trans_m"]
    assert error_cm <= min(0.3, 0.5 * baseline_cm), (error_cm, baseline_cm)


@pytest.mark.ros
def test_the_dry_run_publishes_the_plan_and_moves_nothing(tmp_path: Path) -> None:
    """``dry_run``: the executor plans the estimator's first recommendation and publishes it (JointTrajectory of the
    probe arm's guarded line, a Marker), sends no goal, and the arms' joint states stay where they were."""
    import os  # noqa: PLC0415
    import threading  # noqa: PLC0415
    import time  # noqa: PLC0415

    import rclpy  # noqa: PLC0415
    from domain_coordinator import domain_id  # noqa: PLC0415
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415
    from trajectory_msgs.msg import JointTrajectory  # noqa: PLC0415
    from visualization_msgs.msg import Marker  # noqa: PLC0415

    from multiscope_bringup.processes import start_node, stop_all  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import urdf_parameters  # noqa: PLC0415

    with domain_id() as did:
        env = {**os.environ, "ROS_DOMAIN_ID": str(did), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        ctx = rclpy.context.Context()
        rclpy.init(context=ctx, domain_id=int(did))
        node = rclpy.create_node("listener", context=ctx)
        latched = QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
        )
        planned: list[Any] = []
        markers: list[Any] = []
        joints: list[np.ndarray] = []
        node.create_subscription(JointTrajectory, "/poke_executor/planned_trajectory", planned.append, latched)
        node.create_subscription(Marker, "/poke_executor/planned_line", markers.append, latched)
        sensor = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
        node.create_subscription(
            JointState, "/panda_2/joint_states", lambda m: joints.append(np.array(m.position)), sensor
        )
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        spin = threading.Thread(target=executor.spin, daemon=True)
        spin.start()
        procs = [
            start_node("panda_sim_bridge/lib/panda_sim_bridge/sim_node",
                       {"controllers": "true", "actions": 0}, env, tmp_path / "sim.log"),
            start_node("multiscope_estimator/lib/multiscope_estimator/estimator_node",
                       urdf_parameters(tmp_path / "urdf"), env, tmp_path / "estimator.log"),
            start_node("multiscope_bringup/lib/multiscope_bringup/poke_executor",
                       {"dry_run": "true", "pokes": 1, "use_sim_time": "true"}, env, tmp_path / "executor.log"),
        ]  # fmt: skip
        try:
            end = time.monotonic() + 90.0
            while not (planned and markers) and time.monotonic() < end:
                time.sleep(0.1)
            time.sleep(2.0)  # and the arms stay put after it
        finally:
            stop_all(procs, timeout_s=20)
            executor.shutdown()
            spin.join(timeout=5)
            node.destroy_node()
            ctx.try_shutdown()
    log = (tmp_path / "executor.log").read_text()
    assert planned and markers, log[-2000:]
    assert len(planned[0].points) > 10 and len(planned[0].joint_names) == 7 and len(markers[0].points) > 2
    assert '"dry_run": true' in log and "follow_joint_trajectory" not in log
    assert len(joints) > 100  # the simulator ran throughout
    moved = np.max(np.abs(np.array(joints) - joints[0]))
    assert moved < 1e-3, moved  # joint states unchanged (the arm holds its home under position control)


@pytest.mark.ros
def test_the_executor_refuses_settings_out_of_their_range(tmp_path: Path) -> None:
    """A parameter outside its descriptor's range, or inconsistent with another, is a one-line error at start."""
    import os  # noqa: PLC0415
    import subprocess  # noqa: PLC0415

    from multiscope_bringup.processes import ROOT  # noqa: PLC0415

    exe = str(ROOT / "install/multiscope_bringup/lib/multiscope_bringup/poke_executor")
    for setting, why in (("force_limit_n:=500.0", "force_limit_n"), ("force_limit_n:=1.0", "must exceed")):
        env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        args = [exe, "--ros-args", "-p", setting]
        done = subprocess.run(args, capture_output=True, text=True, timeout=60, env=env, check=False)
        assert done.returncode == 2, done.stderr[-500:]
        error = [ln for ln in done.stderr.splitlines() if ln.startswith("poke_executor: error:")]
        assert len(error) == 1 and why in error[0], done.stderr[-500:]
