"""Two rclpy nodes exchange a multiscope_msgs/ParticleCloud over DDS and the received message equals the sent one."""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest
import rclpy
from geometry_msgs.msg import Pose
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

from multiscope_msgs.msg import Particle, ParticleCloud

pytestmark = pytest.mark.ros


def _cloud() -> Any:

    msg = ParticleCloud()
    msg.header.stamp.sec = 1_700_000_000
    msg.header.stamp.nanosec = 123_456_789
    msg.header.frame_id = "panda_1_hand_tcp"
    msg.object_id = "tool"
    for i in range(10):
        p = Particle(pose=Pose(), weight=0.1)
        p.pose.position.x = 0.001 * i
        p.pose.position.z = -0.002 * i
        p.pose.orientation.y = 0.0
        p.pose.orientation.w = 1.0
        msg.particles.append(p)
    return msg


def test_particle_cloud_round_trip_over_dds(ros_context: Any) -> None:

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    talker = rclpy.create_node("smoke_talker", context=ros_context)
    listener = rclpy.create_node("smoke_listener", context=ros_context)
    received: list[Any] = []
    got = threading.Event()

    def on_msg(msg: Any) -> None:
        received.append(msg)
        got.set()

    listener.create_subscription(ParticleCloud, "/multiscope/tool/particles", on_msg, qos)
    pub = talker.create_publisher(ParticleCloud, "/multiscope/tool/particles", qos)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(listener)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        sent = _cloud()
        deadline = time.monotonic() + 20.0
        while not got.is_set() and time.monotonic() < deadline:
            pub.publish(sent)
            got.wait(0.2)
        assert received, "no ParticleCloud arrived over DDS within 20 s"
        assert received[0] == sent
        assert received[0].particles[9].pose.position.z == pytest.approx(-0.018)
    finally:
        executor.shutdown()
        thread.join(timeout=5)
        talker.destroy_node()
        listener.destroy_node()
