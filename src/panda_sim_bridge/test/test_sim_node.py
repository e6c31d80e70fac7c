"""sim_node over DDS: every topic at its rate, frame and QoS; latched topics reach a late subscriber."""

from __future__ import annotations

import os
import threading
import time
from typing import Any

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseStamped, WrenchStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from multiscope_msgs.msg import PokeEvent
from panda_sim_bridge.sim_node import WRENCH_TOPIC, SimNode

pytestmark = pytest.mark.ros
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"


def test_sim_node_publishes_like_the_drivers(context: Any) -> None:
    listener = rclpy.create_node("listener", context=context)
    got: dict[str, list[Any]] = {}

    def keep(topic: str) -> Any:
        got[topic] = []
        return got[topic].append

    sensor = QoSProfile(depth=200, reliability=ReliabilityPolicy.BEST_EFFORT)
    for arm in ("panda_1", "panda_2"):
        listener.create_subscription(JointState, f"/{arm}/joint_states", keep(f"{arm}/js"), sensor)
        listener.create_subscription(WrenchStamped, WRENCH_TOPIC.format(arm=arm), keep(f"{arm}/w"), sensor)
    listener.create_subscription(Clock, "/clock", keep("clock"), sensor)
    listener.create_subscription(PokeEvent, "/sim/poke", keep("poke"), QoSProfile(depth=10))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    time.sleep(1.0)  # discovery before the simulation starts
    node = SimNode(
        context=context,
        parameter_overrides=[
            Parameter("actions", value=1),
            Parameter("real_time_factor", value=3.0),
            Parameter("seed", value=1),
        ],
    )
    try:
        assert node.done.wait(30.0), "the poke did not finish"
        time.sleep(0.5)
        latched = QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
        )
        late = rclpy.create_node("late", context=context)
        executor.add_node(late)
        for name, mtype, topic in (
            ("desc", String, "/panda_1/robot_description"),
            ("gt", PoseStamped, "/sim/ground_truth/tool"),
            ("base", PoseStamped, "/panda_2/base_pose"),
        ):
            late.create_subscription(mtype, topic, keep(name), latched)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not all(got[k] for k in ("desc", "gt", "base")):
            time.sleep(0.1)
    finally:
        executor.shutdown()
        spin.join(timeout=5)
        node.destroy_node()
        listener.destroy_node()
    js = got["panda_1/js"]
    stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in js])
    assert len(js) > 300  # 0.5 s settle + 2.5 s poke at 100 Hz, best effort
    assert np.median(np.diff(stamps)) == 10_000_000  # 100 Hz in sim time
    assert js[0].name[0] == "panda_1_joint1" and len(js[0].position) == 9
    assert got["panda_2/w"][-1].header.frame_id == "panda_2_grasptarget"
    assert len(got["poke"]) == 1 and got["poke"][0].tool_frame_id == "panda_1_grasptarget"
    assert len(got["clock"]) > 300
    assert "panda_1_joint1" in got["desc"][0].data
    assert got["gt"][0].header.frame_id == "panda_1_grasptarget"
    assert got["base"][0].pose.position.x == pytest.approx(1.0)


def test_fidelity_parameter_puts_the_probe_base_off_what_is_published(context: Any) -> None:
    """``fidelity``: the simulated probe base stands off the base the cell publishes (what a calibration says)."""
    from panda_sim_bridge.core.config import ArmConfig  # noqa: PLC0415
    from panda_sim_bridge.core.coupled import base_matrix  # noqa: PLC0415

    node = SimNode(
        context=context,
        parameter_overrides=[Parameter("actions", value=0), Parameter("fidelity", value="base_residual")],
    )
    try:
        told = base_matrix(ArmConfig("panda_2", (1.0, 0.0, 0.0), float(np.pi), ()))  # the parameter's default
        true = node.sim.world_T_base(1)
        np.testing.assert_allclose(np.linalg.norm(true[:3, 3] - told[:3, 3]), 2e-3, rtol=1e-3)
        assert node.sim.config.fidelity.name == "base_residual" and node.sim.config.control_rate == 100
    finally:
        node.destroy_node()
    with pytest.raises(ValueError, match="unknown fidelity"):
        SimNode(context=context, parameter_overrides=[Parameter("fidelity", value="realistic")])
    node = SimNode(
        context=context, parameter_overrides=[Parameter("actions", value=0), Parameter("fidelity", value="cell")]
    )
    try:
        assert node.sim.config.control_rate == 1000  # a Franka's rate where its wrench is modelled
    finally:
        node.destroy_node()
