"""Recorder over DDS: every message lands in the bag with its offered QoS; a killed recorder is recoverable."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState

from multiscope_bringup.bag import typestore
from multiscope_bringup.recover import recover_bag

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[1]
RECORDER = ROOT / "install/multiscope_bringup/lib/multiscope_bringup/recorder_node"


def _record(ctx: Any, out: Path, n: int, stop: signal.Signals) -> tuple[subprocess.Popen[bytes], int]:
    env = {**os.environ, "ROS_DOMAIN_ID": str(ctx.get_domain_id())}
    proc = subprocess.Popen(
        [str(RECORDER), "--ros-args", "-p", f"output:={out}", "-p", "topics:=['/rec_test']"],
        env=env,
        stderr=subprocess.PIPE,
    )
    node = rclpy.create_node("rec_pub", context=ctx)
    pub = node.create_publisher(JointState, "/rec_test", QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    deadline = time.monotonic() + 20
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.1)
    assert pub.get_subscription_count() == 1, "recorder did not subscribe"
    for i in range(n):
        msg = JointState(name=["j"], position=[float(i)])
        msg.header.stamp.nanosec = i
        pub.publish(msg)
        time.sleep(0.002)
    time.sleep(2.5)  # past a flush period
    proc.send_signal(stop)
    proc.wait(timeout=20)
    node.destroy_node()
    return proc, n


def test_recorder_keeps_every_message_and_finalises_on_sigint(ros_context: Any, tmp_path: Path) -> None:
    out = tmp_path / "bag"
    proc, n = _record(ros_context, out, 500, signal.SIGINT)
    assert proc.returncode in (0, -2), proc.stderr.read().decode() if proc.stderr else ""
    with AnyReader([out], default_typestore=typestore()) as reader:
        (conn,) = [c for c in reader.connections if c.topic == "/rec_test"]
        assert conn.msgcount == n
        assert conn.ext.offered_qos_profiles[0].reliability.name == "RELIABLE"
        values = [reader.deserialize(raw, conn.msgtype).position[0] for _, _, raw in reader.messages([conn])]
    assert values == [float(i) for i in range(n)]


def test_killed_recorder_is_recovered(ros_context: Any, tmp_path: Path) -> None:
    out = tmp_path / "bag"
    _, n = _record(ros_context, out, 300, signal.SIGKILL)
    assert not (out / "metadata.yaml").exists()
    counts = recover_bag(out, tmp_path / "fixed")
    assert counts["/rec_test"] == n  # all were flushed more than a second before the kill
    with AnyReader([tmp_path / "fixed"], default_typestore=typestore()) as reader:
        assert sum(c.msgcount for c in reader.connections) == n
