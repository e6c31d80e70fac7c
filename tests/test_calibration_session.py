"""Calibration from a session: the coupled-motion fixture bag, the CLI on it, and the live calibration node."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from multiscope_bringup import cli
from multiscope_bringup.bag import BagError
from multiscope_bringup.calibration_bag import calibrate_bag

BAG = Path(__file__).resolve().parents[1] / "bags" / "calibration_coupled"


def test_fixture_calibrates_within_bounds() -> None:
    cal = calibrate_bag(BAG)
    assert cal.true_base is not None
    truth = cal.true_base @ np.linalg.inv(cal.nominal_base)
    # encoder noise 1e-4 rad and 0.5 mm link errors: the paper's targets are RMS after <= 3 mm
    assert cal.fit.rms_before_m > 5e-3
    assert cal.fit.rms_after_m < 3e-3
    assert np.linalg.norm(cal.fit.translation - truth[:3, 3]) < 3e-3  # the link errors are absorbed, not removed
    assert not cal.rejected


def test_fixture_decodes_without_ros() -> None:
    (mcap_file,) = BAG.glob("*.mcap")
    assert mcap_file.stat().st_size < 5e6
    counts: dict[str, int] = {}
    with mcap_file.open("rb") as f:
        for _, channel, _, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "/panda_2/joint_states":
                assert len(msg.name) == len(msg.position) == 9
    assert counts["/panda_1/joint_states"] == counts["/panda_2/joint_states"] > 100
    assert counts["/calibration/attachment"] == 1


def test_cli_calibrates_a_bag_and_refuses_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["calibrate", str(BAG), "--out", str(tmp_path / "cal")]) == 0
    data = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    assert data["rms_after_m"] < data["rms_before_m"]
    assert set(data["true_error"]) >= {"translation_m", "rotation_rad"}
    assert set(data["estimated_correction"]) >= {"translation_m", "rotation_rad"}
    assert (tmp_path / "cal" / "calibration.yaml").exists()
    capsys.readouterr()
    assert cli.main(["calibrate", str(tmp_path / "none"), "--out", str(tmp_path / "x")]) == 2
    assert cli.main(["calibrate", "--sim", str(BAG), "--out", str(tmp_path / "y")]) == 2  # not both
    err = capsys.readouterr().err
    assert err.count("\n") == 2 and "Traceback" not in err


# the fixture's attachment (panda_sim_bridge.core.coupled.EE1_T_EE2): probe EE facing the tool EE, 2 cm apart
ATTACH = np.array([[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, -1.0, 0.02], [0, 0, 0, 1.0]])


def _without_attachment(tmp_path: Path) -> Path:
    """A copy of the fixture without /calibration/attachment (raw messages rewritten through rosbags)."""
    from rosbags.highlevel import AnyReader  # noqa: PLC0415
    from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: PLC0415

    from multiscope_bringup.bag import typestore  # noqa: PLC0415

    out = tmp_path / "no_attachment"
    store = typestore()
    with (
        AnyReader([BAG], default_typestore=store) as reader,
        Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as writer,
    ):
        conns = {
            c.id: writer.add_connection(c.topic, c.msgtype, typestore=store)
            for c in reader.connections
            if c.topic != "/calibration/attachment"
        }
        for c, t, raw in reader.messages():
            if c.id in conns:
                writer.write(conns[c.id], t, raw)
    return out


def test_bag_without_attachment_needs_the_argument(tmp_path: Path) -> None:
    bag = _without_attachment(tmp_path)
    with pytest.raises(BagError, match="lacks required topic"):
        calibrate_bag(bag)
    assert calibrate_bag(bag, attachment=ATTACH).fit.rms_after_m < 3e-3
    assert cli.main(["calibrate", str(bag), "--attachment", "0,0,0.02,180,0,0", "--out", str(tmp_path / "c")]) == 0


@pytest.mark.ros
def test_calibration_node_start_stop_over_dds(ros_context: Any, tmp_path: Path) -> None:
    import rclpy  # noqa: PLC0415
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    from rosbags.highlevel import AnyReader  # noqa: PLC0415
    from scipy.spatial.transform import Rotation  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415
    from std_srvs.srv import Trigger  # noqa: PLC0415

    from multiscope_bringup.bag import typestore  # noqa: PLC0415
    from multiscope_calibration.node import LATCHED_QOS, CalibrationNode  # noqa: PLC0415
    from multiscope_estimator.core.geometry.se3 import base_matrix  # noqa: PLC0415
    from multiscope_estimator.node.tf import TF_STATIC_QOS  # noqa: PLC0415
    from multiscope_msgs.msg import CalibrationResult  # noqa: PLC0415
    from tf2_msgs.msg import TFMessage  # noqa: PLC0415

    with AnyReader([BAG], default_typestore=typestore()) as reader:
        by_topic = {c.topic: c for c in reader.connections}
        urdf = {a: next(reader.messages([by_topic[f"/{a}/robot_description"]]))[2] for a in ("panda_1", "panda_2")}
        urdf_text = {a: reader.deserialize(raw, "std_msgs/msg/String").data for a, raw in urdf.items()}
        samples = [
            (c.topic, reader.deserialize(raw, c.msgtype))
            for c, _, raw in reader.messages([by_topic["/panda_1/joint_states"], by_topic["/panda_2/joint_states"]])
        ]
    paths = {}
    for arm, text in urdf_text.items():
        paths[arm] = tmp_path / f"{arm}.urdf"
        paths[arm].write_text(text)
    params = [
        rclpy.parameter.Parameter("tool_arm_urdf", value=str(paths["panda_1"])),
        rclpy.parameter.Parameter("probe_arm_urdf", value=str(paths["panda_2"])),
        rclpy.parameter.Parameter("output_dir", value=str(tmp_path / "out")),
    ]
    node = CalibrationNode(context=ros_context, parameter_overrides=params)
    peer = rclpy.create_node("calibration_peer", context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    executor.add_node(peer)
    results: list[Any] = []
    peer.create_subscription(CalibrationResult, "/multiscope/calibration", results.append, LATCHED_QOS)
    statics: list[Any] = []
    peer.create_subscription(TFMessage, "/tf_static", statics.append, TF_STATIC_QOS)
    pubs = {t: peer.create_publisher(JointState, t, 1000) for t in ("/panda_1/joint_states", "/panda_2/joint_states")}
    start = peer.create_client(Trigger, "/multiscope_calibration/start")
    stop = peer.create_client(Trigger, "/multiscope_calibration/stop")

    def call(client: Any) -> Any:
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(Trigger.Request())
        executor.spin_until_future_complete(future, timeout_sec=30.0)
        return future.result()

    def spin_for(seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)

    try:
        failed = call(stop)  # nothing collected yet: a clear refusal, and the node lives on
        assert failed.success is False and "no joint-state pairs" in failed.message
        assert call(start).success
        spin_for(1.0)  # discovery of the publishers
        for topic, msg in samples:
            js = JointState()
            js.header.stamp.sec, js.header.stamp.nanosec = msg.header.stamp.sec, msg.header.stamp.nanosec
            # the 7 arm joints only, as franka_ros2's measured_joint_states (fingers come on the gripper's topic)
            js.name, js.position = list(msg.name)[:7], [float(v) for v in msg.position][:7]
            pubs[topic].publish(js)
            executor.spin_once(timeout_sec=0.0)
        spin_for(1.0)
        done = call(stop)
        assert done.success, done.message
        spin_for(1.0)
        assert results and results[-1].arm == "panda_2"
        assert results[-1].rms_after_m < 3e-3 < results[-1].rms_before_m
        written = json.loads((tmp_path / "out" / "calibration.json").read_text())
        assert written["rms_after_m"] == pytest.approx(results[-1].rms_after_m)
        # the corrected base on /tf_static, the full 6-DoF pose the parameter file gets
        (tf,) = statics[-1].transforms
        assert (tf.header.frame_id, tf.child_frame_id) == ("world", "panda_2_link0")
        t, q = tf.transform.translation, tf.transform.rotation
        got = np.eye(4)
        got[:3, :3] = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
        got[:3, 3] = [t.x, t.y, t.z]
        np.testing.assert_allclose(got, base_matrix(written["corrected_base"]), atol=1e-9)
    finally:
        executor.shutdown()
        node.destroy_node()
        peer.destroy_node()


def test_a_real_driver_session_calibrates_the_same(tmp_path: Path) -> None:
    """The fixture as franka_ros2 records it: arm-only measured_joint_states, bases on /tf_static, no base_pose."""
    import yaml  # noqa: PLC0415
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    from multiscope_bringup.bag import LATCHED_QOS, BagRecorder, typestore  # noqa: PLC0415

    store = typestore()
    real = tmp_path / "real"
    with AnyReader([BAG], default_typestore=store) as reader, BagRecorder(real, store) as rec:
        t = rec.store.types
        statics = []
        for conn, t_ns, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            topic = conn.topic
            if topic.endswith("/base_pose") and not topic.startswith("/sim/"):
                p, q = msg.pose.position, msg.pose.orientation
                tr = t["geometry_msgs/msg/Transform"](
                    translation=t["geometry_msgs/msg/Vector3"](x=p.x, y=p.y, z=p.z), rotation=q
                )
                child = topic.split("/")[1] + "_link0"
                statics.append(
                    t["geometry_msgs/msg/TransformStamped"](header=msg.header, child_frame_id=child, transform=tr)
                )
            elif topic.endswith("/joint_states"):
                msg.name, msg.position = msg.name[:7], msg.position[:7]
                msg.velocity, msg.effort = msg.velocity[:7], msg.effort[:7]
                arm = topic.split("/")[1]
                rec.write(f"/{arm}/franka_robot_state_broadcaster/measured_joint_states", msg, t_ns)
            elif not topic.startswith("/sim/"):
                rec.write(topic, msg, t_ns, LATCHED_QOS)
        rec.write("/tf_static", t["tf2_msgs/msg/TFMessage"](transforms=statics), 0, LATCHED_QOS)
    params = {"joint_state_topic": "/{arm}/franka_robot_state_broadcaster/measured_joint_states"}
    (tmp_path / "cell.yaml").write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
    assert (
        cli.main(["calibrate", str(real), "--params", str(tmp_path / "cell.yaml"), "--out", str(tmp_path / "c")]) == 0
    )
    got = json.loads((tmp_path / "c" / "calibration.json").read_text())
    expected = calibrate_bag(BAG)
    np.testing.assert_allclose(got["estimated_correction"]["matrix"], expected.fit.correction, atol=1e-9)
