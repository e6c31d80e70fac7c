"""The live path over DDS: sim_node -> estimator_node, outputs stamped with the poke, equal to offline estimation."""

from __future__ import annotations

import os
import subprocess
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseWithCovarianceStamped, WrenchStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from multiscope_estimator.core.geometry.objects import load_object
from multiscope_estimator.core.pipeline import EstimationPipeline, PipelineConfig
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from multiscope_estimator.node.boundary import joint_positions, stamp_ns, wrench_array
from multiscope_estimator.node.estimator_node import EstimatorNode
from multiscope_msgs.msg import EstimatorStatus, ParticleCloud, PokeEvent
from panda_sim_bridge.core.urdf import ee_frame, prefixed_urdf, urdf_parameters
from panda_sim_bridge.sim_node import WRENCH_TOPIC

pytestmark = [pytest.mark.ros, pytest.mark.slow]
ROOT = Path(__file__).resolve().parents[1]


def test_live_estimates_equal_offline(ros_context: Any) -> None:
    """Never skipped: a run whose best-effort inputs lost messages is run again; a second loss fails the test.

    Loss is read from the node's own final counters (``est.received``) against what a capture node on the same
    graph received, not from a status message.
    """
    first = _attempt(ros_context)
    if first is not None:
        second = _attempt(ros_context)
        assert second is None, f"messages lost in two runs in a row: {first}; then {second}"


def _attempt(ctx: Any) -> str | None:
    """One run of the live check; returns why no equality is owed (messages lost), or None once every check passed."""
    listener = rclpy.create_node("capture", context=ctx)
    inputs: list[tuple[str, Any]] = []
    outputs: dict[str, list[Any]] = {"pose": [], "cloud": [], "poke": [], "status": [], "sim_poke": []}
    sensor = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
    for arm in ("panda_1", "panda_2"):
        listener.create_subscription(
            JointState, f"/{arm}/joint_states", lambda m, a=arm: inputs.append((f"js{a}", m)), sensor
        )
        listener.create_subscription(
            WrenchStamped, WRENCH_TOPIC.format(arm=arm), lambda m, a=arm: inputs.append((f"w{a}", m)), sensor
        )
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    listener.create_subscription(PoseWithCovarianceStamped, "/multiscope/tool/pose", outputs["pose"].append, latched)
    listener.create_subscription(
        ParticleCloud,
        "/multiscope/tool/particles",
        outputs["cloud"].append,
        QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT),
    )
    listener.create_subscription(PokeEvent, "/multiscope/poke", outputs["poke"].append, QoSProfile(depth=10))
    listener.create_subscription(PokeEvent, "/sim/poke", outputs["sim_poke"].append, QoSProfile(depth=10))
    listener.create_subscription(EstimatorStatus, "/multiscope/status", outputs["status"].append, QoSProfile(depth=10))
    cell = urdf_parameters(Path(tempfile.mkdtemp(prefix="multiscope-urdf-")))
    est = EstimatorNode(
        context=ctx, parameter_overrides=[Parameter("seed", value=5), *(Parameter(k, value=v) for k, v in cell.items())]
    )
    assert est.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert est.trigger_activate() == TransitionCallbackReturn.SUCCESS
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(listener)
    executor.add_node(est)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    time.sleep(1.5)  # discovery
    # the simulator in its own process, as beside real drivers (its physics thread does not share our GIL)
    env = {**os.environ, "ROS_DOMAIN_ID": str(ctx.get_domain_id())}
    cmd = [
        str(ROOT / "install/panda_sim_bridge/lib/panda_sim_bridge/sim_node"),
        "--ros-args",
        "-p",
        "actions:=2",
        "-p",
        "seed:=2",
        "-p",
        "shutdown_when_done:=true",
    ]
    sim = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        sim.wait(timeout=120)
        assert sim.returncode == 0, sim.stderr.read().decode()[-2000:] if sim.stderr else ""
        time.sleep(1.0)
        assert est.wait_idle(60.0)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and len(outputs["pose"]) < 2:
            time.sleep(0.1)
    finally:
        if sim.poll() is None:
            sim.kill()
        executor.shutdown()
        spin.join(timeout=5)
        est_results = list(est.pipeline.results) if est.pipeline else []
        received = dict(est.received)
        reasons = {**est.reasons, **(est.pipeline.rejected if est.pipeline else {})}
        est.destroy_node()
        listener.destroy_node()
    assert len(outputs["sim_poke"]) == 2
    counts = {k: sum(1 for n, _ in inputs if n == k) for k in ("jspanda_1", "jspanda_2", "wpanda_1", "wpanda_2")}
    if len(est_results) < 2 and sum(counts.values()) > sum(received.values()):
        # best-effort inputs on a loaded 2-core machine: a burst lost inside a contact discards that poke (counted)
        return f"the estimator lost messages the capture node got ({received} of {counts}); rejections {reasons}"
    assert len(est_results) == 2, f"both pokes detected and estimated live; rejections {reasons}"
    assert len(outputs["poke"]) == 2
    # outputs carry the measurement stamp of the poke, in the holding arm's EE frame
    last = outputs["pose"][-1]
    assert last.header.frame_id == "panda_1_grasptarget"
    assert stamp_ns(last) == est_results[-1].stamp_ns
    assert abs(last.pose.pose.position.x - est_results[-1].tool.mean[0]) < 1e-15
    # offline over the very messages the node received gives the same estimates (when nothing was lost)
    if counts["jspanda_1"] != received.get("panda_1/joint_states"):
        return f"the capture node and the estimator did not receive the same messages ({received} of {counts})"
    kin = tuple(
        ArmKinematics(prefixed_urdf(a), ee_frame(a), base)
        for a, base in (
            ("panda_1", np.eye(4)),
            ("panda_2", np.array([[-1.0, 0, 0, 1.0], [0, -1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])),
        )
    )
    pipe = EstimationPipeline(load_object("wrench"), load_object("probe"), (kin[0], kin[1]), PipelineConfig(seed=5))
    for name, msg in inputs:
        arm = 0 if name.endswith("panda_1") else 1
        if name.startswith("js"):
            done = pipe.feed_joint_state(arm, stamp_ns(msg), joint_positions(msg, kin[arm].joint_names))
        else:
            done = pipe.feed_wrench(arm, stamp_ns(msg), wrench_array(msg, ee_frame(("panda_1", "panda_2")[arm]), 200))
        for p in done:
            pipe.update(p)
    assert len(pipe.results) == 2
    for live, off in zip(est_results, pipe.results, strict=True):
        assert np.allclose(live.tool.mean, off.tool.mean, atol=1e-6)
        assert np.allclose(live.probe.mean, off.probe.mean, atol=1e-6)
    return None
