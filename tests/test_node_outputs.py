"""What estimator_node gives a real cell: arm-only joint states, TF, standard visual types, diagnostics, lifecycle.

The wrench fixture's input stream goes through a real, configured node's subscription callbacks (no DDS traffic,
see ``multiscope_evaluation.reliability.harness``); every publisher's messages are captured.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from multiscope_evaluation.reliability.harness import feed, feed_payloads, make_node, new_node, outcome, run_stream
from multiscope_evaluation.reliability.streams import inject_copies, load_stream, reorder_and_extend_joints

pytestmark = pytest.mark.ros
BAG = Path(__file__).resolve().parents[1] / "bags" / "wrench_5pokes"
ARM_JOINTS = 7


@pytest.fixture(scope="module")
def stream() -> list[tuple[str, Any]]:
    """The first two pokes of the wrench fixture (joint states carry 9 joints: 7 arm joints and the 2 fingers)."""
    full = load_stream(BAG)
    ends = [i for i, (t, m) in enumerate(full) if t.endswith("joint_states") and m.header.stamp.sec >= 6]
    return full[: ends[0]]


@pytest.fixture
def context(module_ros_context: Any) -> Any:
    return module_ros_context


def _capture(node: Any) -> dict[str, list[Any]]:
    """Wrap the publishers of ``node``: every published message, by attribute name."""
    got: dict[str, list[Any]] = {}

    def wrap(name: str, pub: Any) -> None:
        got[name] = []
        original = pub.publish

        def publish(msg: Any) -> None:
            got[name].append(msg)
            original(msg)

        pub.publish = publish

    for name in ("pub_diagnostics", "pub_next"):
        wrap(name, getattr(node, name))
    wrap("pub_tf", node.outputs.tf)
    wrap("pub_markers", node.outputs.markers)
    for obj in ("tool", "probe"):
        wrap(f"pose_array_{obj}", node.outputs.pose_array[obj])
        wrap(f"cloud_{obj}", node.outputs.cloud[obj])
        wrap(f"pose_{obj}", node.outputs.pose[obj])
    return got


def test_arm_only_joint_states_give_the_same_estimates(context: Any, stream: list[tuple[str, Any]]) -> None:
    """franka_ros2's measured_joint_states carry the 7 arm joints only; the URDF has a hand and two fingers."""
    arm_only = []
    for topic, msg in stream:
        if not topic.endswith("joint_states"):
            arm_only.append((topic, msg))
            continue
        assert len(msg.name) == ARM_JOINTS + 2  # the fixture's full joint states
        short = copy.deepcopy(msg)
        short.name, short.position = list(msg.name)[:ARM_JOINTS], np.asarray(msg.position)[:ARM_JOINTS]
        short.velocity, short.effort = np.asarray(msg.velocity)[:ARM_JOINTS], np.asarray(msg.effort)[:ARM_JOINTS]
        arm_only.append((topic, short))
    full = run_stream(context, stream)
    reduced = run_stream(context, arm_only)
    assert len(full.estimates) == 2
    assert not reduced.reasons, reduced.reasons
    assert reduced.same_estimates(full)


def test_tf_pose_arrays_markers_and_diagnostics(context: Any, stream: list[tuple[str, Any]]) -> None:
    from std_srvs.srv import Trigger  # noqa: PLC0415
    from visualization_msgs.msg import Marker  # noqa: PLC0415

    node = make_node(context)
    try:
        got = _capture(node)
        feed(node, stream)
        result = outcome(node)
        node._publish_status()
        reply = node._on_reset(Trigger.Request(), Trigger.Response())
        assert reply.success and node.pipeline.results == []  # ~/reset: a new estimation...
        feed(node, stream)
        again = outcome(node)
    finally:
        node.destroy_node()
    assert len(result.estimates) == 2
    assert again.same_estimates(result)  # ... with the same seed: the same estimates from the same data
    # TF: EE frame -> object frame, the mean pose, with the pose's stamp
    for k, obj in enumerate(("tool", "probe")):
        pose = got[f"pose_{obj}"][-1]
        tf = next(t for t in got["pub_tf"][-1].transforms if t.child_frame_id == f"multiscope_{obj}")
        assert tf.header.frame_id == pose.header.frame_id == ("panda_1_grasptarget", "panda_2_grasptarget")[k]
        assert tf.header.stamp == pose.header.stamp
        p, t = pose.pose.pose, tf.transform
        np.testing.assert_allclose([t.translation.x, t.translation.z], [p.position.x, p.position.z], atol=1e-12)
        q_tf = Rotation.from_quat([t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w])
        q_pose = Rotation.from_quat([p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w])
        assert (q_tf.inv() * q_pose).magnitude() < 1e-9
        np.testing.assert_allclose(result.estimates[-1][k][:2], [p.position.x, p.position.z], atol=1e-12)
        # PoseArray beside the weighted cloud: the same particles
        cloud, poses = got[f"cloud_{obj}"][-1], got[f"pose_array_{obj}"][-1]
        assert poses.header.frame_id == cloud.header.frame_id
        assert [q.position.x for q in poses.poses] == [c.pose.position.x for c in cloud.particles]
    # markers carry their geometry and follow TF; contacts as arrows
    markers = got["pub_markers"][0].markers
    meshes = [m for m in markers if m.type == Marker.TRIANGLE_LIST]
    assert {m.header.frame_id for m in meshes} == {"multiscope_tool", "multiscope_probe"}
    assert all(m.frame_locked and len(m.points) >= 3 and len(m.points) % 3 == 0 for m in meshes)
    arrows = [m for m in markers if m.type == Marker.ARROW]
    assert arrows and all(len(m.points) == 2 and m.frame_locked for m in arrows)
    assert got["pub_markers"][2].markers[0].action == Marker.DELETEALL  # after two updates the reset cleared them
    # /diagnostics: one status with the counters
    status, *inputs = got["pub_diagnostics"][-1].status
    assert [s.name.split(" input ")[-1] for s in inputs] == [
        "/panda_1/joint_states",
        "/panda_1/franka_robot_state_broadcaster/external_wrench_in_stiffness_frame",
        "/panda_2/joint_states",
        "/panda_2/franka_robot_state_broadcaster/external_wrench_in_stiffness_frame",
    ]
    values = {kv.key: kv.value for kv in status.values}
    assert values["pokes processed"] == "2"
    assert values["polish applied"] in ("True", "False") and float(values["polish cost per poke"]) >= 0.0
    assert 0.0 <= float(values["wrench offset read (share of |F|, |T|)"]) < 0.5
    assert 0.0 <= float(values["polish cost per poke the offset explains"]) <= 1.0
    assert int(values["received panda_1/joint_states"]) > 100
    assert status.level == status.OK


def test_cleanup_frees_and_namespace_applies(context: Any) -> None:
    from rclpy.lifecycle import TransitionCallbackReturn  # noqa: PLC0415

    node = new_node(context, {"tool": "hex_key"})
    try:
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        topics = {p.topic_name for p in node.publishers}
        assert {"/multiscope/tool/pose", "/multiscope/tool/particle_poses", "/tf_static", "/diagnostics"} <= topics
        assert node.trigger_cleanup() == TransitionCallbackReturn.SUCCESS
        left = {p.topic_name for p in node.publishers}
        assert not {t for t in left if "multiscope" in t or t in ("/tf_static", "/diagnostics")}, left
        assert node.pipeline is None and node._remote is None
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    finally:
        node.destroy_node()
    ns = _namespaced(context, "/cell_a")
    try:
        assert ns.trigger_configure() == TransitionCallbackReturn.SUCCESS
        topics = {p.topic_name for p in ns.publishers}
        assert "/cell_a/multiscope/tool/pose" in topics and "/tf_static" in topics
        assert ns.spec.joint_state_topics == ("/cell_a/panda_1/joint_states", "/cell_a/panda_2/joint_states")
    finally:
        ns.destroy_node()


def _namespaced(context: Any, namespace: str) -> Any:
    import tempfile  # noqa: PLC0415

    import rclpy  # noqa: PLC0415

    from multiscope_estimator.node.estimator_node import EstimatorNode  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import urdf_parameters  # noqa: PLC0415

    cell = urdf_parameters(Path(tempfile.mkdtemp(prefix="multiscope-urdf-")))
    overrides = [rclpy.parameter.Parameter(k, value=v) for k, v in cell.items()]
    return EstimatorNode(context=context, namespace=namespace, parameter_overrides=overrides)


def test_a_bad_ranking_setting_fails_configure_in_one_line(context: Any) -> None:
    """A probe lead turned onto the tip's flank (over 60 deg) or an unknown objective: configure fails with the
    setting named, before any poke is ranked; the default configures."""
    import rclpy  # noqa: PLC0415
    from rclpy.lifecycle import TransitionCallbackReturn  # noqa: PLC0415

    for name, value, words in (
        ("probe_lead_tilt_rad", 1.2, "probe_tilts within +-60 deg"),
        ("next_poke_objective", "entropy", "objective is 'information', 'pose' or 'design'"),
    ):
        node = _namespaced(context, "bad_ranking")
        try:
            node.set_parameters([rclpy.parameter.Parameter(name, value=value)])
            assert node.trigger_configure() == TransitionCallbackReturn.FAILURE
            assert words in node.last_error and "\n" not in node.last_error
        finally:
            node.destroy_node()
    node = _namespaced(context, "good_ranking")
    try:
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS, node.last_error
    finally:
        node.destroy_node()


def test_urdfs_from_latched_robot_descriptions(context: Any) -> None:
    """Empty ``*_arm_urdf``: the arms' robot_description (latched, as robot_state_publisher), or a one-line failure."""
    import rclpy  # noqa: PLC0415
    from rclpy.lifecycle import TransitionCallbackReturn  # noqa: PLC0415
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: PLC0415
    from std_msgs.msg import String  # noqa: PLC0415

    from multiscope_estimator.node.estimator_node import EstimatorNode  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import prefixed_urdf  # noqa: PLC0415

    quick = [rclpy.parameter.Parameter("robot_description_timeout_s", value=1.0)]
    missing = EstimatorNode(context=context, parameter_overrides=quick)
    try:
        assert missing.trigger_configure() == TransitionCallbackReturn.FAILURE
        assert "no robot description on /panda_1/robot_description" in missing.last_error
    finally:
        missing.destroy_node()
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    driver = rclpy.create_node("robot_state_publishers", context=context)
    pubs = [driver.create_publisher(String, f"/{a}/robot_description", latched) for a in ("panda_1", "panda_2")]
    for pub, arm in zip(pubs, ("panda_1", "panda_2"), strict=True):
        pub.publish(String(data=prefixed_urdf(arm)))
    node = EstimatorNode(context=context, parameter_overrides=[rclpy.parameter.Parameter("n_opp", value=5)])
    try:
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS, node.last_error
        assert node.spec.urdfs == (prefixed_urdf("panda_1"), prefixed_urdf("panda_2"))
    finally:
        node.destroy_node()
        driver.destroy_node()


def test_autostart_false_waits_for_a_lifecycle_manager(tmp_path: Path) -> None:
    """``autostart:=false``: the process stays unconfigured until a manager calls ``change_state``."""
    import os  # noqa: PLC0415
    import signal  # noqa: PLC0415
    import subprocess  # noqa: PLC0415
    import time  # noqa: PLC0415

    import rclpy  # noqa: PLC0415
    from domain_coordinator import domain_id  # noqa: PLC0415
    from lifecycle_msgs.msg import Transition  # noqa: PLC0415
    from lifecycle_msgs.srv import ChangeState  # noqa: PLC0415
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415

    from panda_sim_bridge.core.urdf import urdf_parameters  # noqa: PLC0415

    root = Path(__file__).resolve().parents[1]
    exe = root / "install/multiscope_estimator/lib/multiscope_estimator/estimator_node"
    params = [a for k, v in urdf_parameters(tmp_path).items() for a in ("-p", f"{k}:={v}")]
    with domain_id() as did:
        env = {**os.environ, "ROS_DOMAIN_ID": str(did)}
        proc = subprocess.Popen([str(exe), "--ros-args", "-p", "autostart:=false", *params], env=env)
        ctx = rclpy.context.Context()
        rclpy.init(context=ctx, domain_id=int(did))
        manager = rclpy.create_node("lifecycle_manager", context=ctx)
        try:
            client = manager.create_client(ChangeState, "/multiscope_estimator/change_state")
            assert client.wait_for_service(timeout_sec=30.0)
            time.sleep(1.0)
            assert "/multiscope/config" not in dict(manager.get_topic_names_and_types())  # not configured
            future = client.call_async(ChangeState.Request(transition=Transition(id=Transition.TRANSITION_CONFIGURE)))
            executor = SingleThreadedExecutor(context=ctx)
            executor.add_node(manager)
            executor.spin_until_future_complete(future, timeout_sec=60.0)
            assert future.result() is not None and future.result().success
            deadline = time.monotonic() + 10.0
            while "/multiscope/config" not in dict(manager.get_topic_names_and_types()):
                assert time.monotonic() < deadline, "configured, but no /multiscope/config advertised"
                time.sleep(0.2)
            assert proc.poll() is None
        finally:
            proc.send_signal(signal.SIGINT)
            assert proc.wait(timeout=30) == 0
            manager.destroy_node()
            ctx.try_shutdown()


def _next_pokes(context: Any, stream: list[tuple[str, Any]], in_process: bool) -> list[Any]:
    node = make_node(context, {"update_in_process": in_process})
    got = _capture(node)
    try:
        feed(node, stream)
        outcome(node)
    finally:
        node.destroy_node()
    return got["pub_next"]


def _differing_fields(a: Any, b: Any, path: str = "") -> list[str]:
    """The fields (dotted paths) where messages ``a`` and ``b`` differ: numbers beyond 1e-12 relative, else any."""
    if hasattr(a, "get_fields_and_field_types"):
        if type(a) is not type(b):
            return [path or "<type>"]
        fields = a.get_fields_and_field_types()
        return [d for f in fields for d in _differing_fields(getattr(a, f), getattr(b, f), f"{path}.{f}")]
    if isinstance(a, float) or isinstance(b, float):
        return [] if np.isclose(a, b, rtol=1e-12, atol=1e-15) else [path]
    if not isinstance(a, str) and hasattr(a, "__len__"):
        if len(a) != len(b):
            return [f"{path} (length)"]
        return [d for i, (x, y) in enumerate(zip(a, b, strict=True)) for d in _differing_fields(x, y, f"{path}[{i}]")]
    return [] if a == b else [path]


def test_next_poke_ranked_in_the_worker_process_equals_the_in_process_one(
    context: Any, stream: list[tuple[str, Any]]
) -> None:
    """The ranking runs in the MultiSCOPE worker process (off the 1 kHz inputs' GIL): the first poke's and every
    later recommendation equal, field for field, those of the node ranking in its own process: the same candidates
    in the same order, flags and reasons, and every number to 1e-12 relative (the demo's own live-offline check).
    Not bit for bit: one full run (session 35) differed by 1e-15 in an expected information, with no cause found and
    never reproduced; a ranking on other inputs differs by far more (broken once on purpose: the worker ranking
    with the previous poke's particles fails on every recommendation after the first)."""
    remote, local = _next_pokes(context, stream, True), _next_pokes(context, stream, False)
    assert len(remote) == len(local) == 3  # before the first poke, after each of the two
    for k, (a, b) in enumerate(zip(remote, local, strict=True)):
        differ = _differing_fields(a, b)
        assert not differ, f"recommendation {k} differs in {len(differ)} fields, first {differ[:4]}"
    assert len(remote[-1].ranked_points) > 0


def test_raw_payloads_decode_and_a_malformed_one_is_counted(context: Any) -> None:
    """Subscriptions take CDR bytes: a valid payload counts as received, a torn one as a 'malformed_message'."""
    from rclpy.serialization import serialize_message  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415

    node = make_node(context)
    try:
        raw = node.raw_callbacks["/panda_1/joint_states"]
        js = JointState(name=[f"panda_1_joint{i}" for i in range(1, 8)], position=[0.1] * 7)
        js.header.stamp.sec = 1
        payload = bytes(serialize_message(js))
        raw(payload)
        raw(payload[: len(payload) // 2])
        assert node.received["panda_1/joint_states"] == 2
        assert node.reasons == {"malformed_message": 1}
    finally:
        node.destroy_node()


@pytest.mark.parametrize("kind", ["every corrupted copy", "joints reordered plus one"])
def test_payloads_read_in_batches_count_and_estimate_as_messages_fed_one_by_one(
    context: Any, stream: list[tuple[str, Any]], kind: str
) -> None:
    """The live input path (CDR payloads drained in batches, most read as rows of one layout, ``node/intake.py``) and
    the message callbacks fed one by one give the same estimates, received counts and rejections by reason, on a
    stream with every corrupted-copy fault of RELIABILITY.md and on one whose joint states the batch must reorder.
    (Broken once on purpose: rows with a NaN joint fed instead of left to the callback: no `joint_state_not_finite`.)"""
    dirty = inject_copies(stream, every=13)[0] if kind == "every corrupted copy" else reorder_and_extend_joints(stream)
    by_message = run_stream(context, dirty)
    node = make_node(context)
    try:
        feed_payloads(node, dirty, chunk=37)
        got = outcome(node)
        rows = sum(node.rows_read.values())
    finally:
        node.destroy_node()
    assert got.same_estimates(by_message) and len(got.estimates) == 2
    assert got.reasons == by_message.reasons and got.received == by_message.received
    assert sum(got.received.values()) == len(dirty)
    faults = sum(by_message.reasons.values())
    assert rows >= len(dirty) - 2 * faults - 100, f"only {rows} of {len(dirty)} payloads read as rows"
    assert (faults > 9) == (kind == "every corrupted copy")


def test_inputs_taken_in_batches_through_dds_give_the_same_estimates(
    context: Any, stream: list[tuple[str, Any]]
) -> None:
    """The stream published over DDS in chunks of 0.5 s whose messages are grouped topic by topic (not interleaved),
    the node's queues taken by hand between chunks: every message is received, and the estimates equal those of the
    stream fed one message at a time in order. (Broken once: fed topic by topic instead of merged by stamp, the
    pairer took the later topics for silent streams and the estimates differed.)"""
    import time  # noqa: PLC0415

    from geometry_msgs.msg import WrenchStamped  # noqa: PLC0415
    from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: PLC0415
    from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415

    clean = run_stream(context, stream)
    store = get_typestore(Stores.ROS2_JAZZY)
    node = make_node(context)
    try:
        assert node._drain_timer is not None
        node.destroy_timer(node._drain_timer)  # no executor spins here: the test drains by hand
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        pubs = {}
        for topic, _ in stream:
            if topic not in pubs:
                msg_type = JointState if topic in node.spec.joint_state_topics else WrenchStamped
                pubs[topic] = node.create_publisher(msg_type, topic, qos)
        time.sleep(1.0)  # discovery
        chunk = 200  # 0.5 s of the 100 Hz stream per topic: longer than the pairer waits for a silent stream
        for start in range(0, len(stream), chunk):
            part = stream[start : start + chunk]
            for topic in reversed(list(pubs)):  # the chunk's messages grouped by topic
                for t, msg in part:
                    if t == topic:
                        pubs[t].publish(bytes(store.serialize_cdr(msg, msg.__msgtype__)))
            time.sleep(0.002)
            node._drain()
        deadline = time.monotonic() + 10.0
        while sum(node.received.values()) < len(stream) and time.monotonic() < deadline:
            time.sleep(0.05)
            node._drain()
        got = outcome(node)
    finally:
        node.destroy_node()
    assert sum(got.received.values()) == len(stream)
    assert len(clean.estimates) == 2
    assert got.same_estimates(clean)


def test_a_killed_worker_is_restarted_and_the_estimates_stay_exact(context: Any, stream: list[tuple[str, Any]]) -> None:
    """The MultiSCOPE worker process dies between two pokes: the node counts it, starts a new worker, replays the
    earlier pokes into it, and its estimates equal those of an undisturbed run."""
    clean = run_stream(context, stream)
    first_poke_done = next(i for i, (_, m) in enumerate(stream) if m.header.stamp.sec >= 4)  # the first ends at 2.5 s
    node = make_node(context)
    try:
        feed(node, stream[:first_poke_done])
        assert node.wait_idle(120.0) and len(node.pipeline.results) == 1
        node._remote._proc.kill()
        node._remote._proc.join(timeout=10)
        feed(node, stream[first_poke_done:])
        got = outcome(node)
    finally:
        node.destroy_node()
    assert got.reasons == {"worker_restarted": 1}, got.reasons
    assert got.same_estimates(clean)


def test_the_in_hand_transforms_reach_a_listener_that_starts_later(context: Any, stream: list[tuple[str, Any]]) -> None:
    """``<EE> -> multiscope_tool`` stays resolvable from what is on the wire after the last poke (issue 51).

    The poses go out on ``/tf_static``, transient local: a listener that subscribes seconds after the last update
    (as an RViz or a MoveIt started later, or tf2's static buffer at any later time) still receives both in-hand
    transforms, equal to the published estimate. The wheels have no tf2, so the wire is checked, not a lookup.
    """
    import time  # noqa: PLC0415

    import rclpy  # noqa: PLC0415
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415

    from multiscope_estimator.node.tf import TF_STATIC_QOS  # noqa: PLC0415
    from tf2_msgs.msg import TFMessage  # noqa: PLC0415

    node = make_node(context)
    listener = None
    try:
        feed(node, stream)
        result = outcome(node)
        time.sleep(2.0)  # the estimate is old news when the listener starts
        listener = rclpy.create_node("late_tf_listener", context=context)
        got: list[Any] = []
        listener.create_subscription(TFMessage, "/tf_static", got.append, TF_STATIC_QOS)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(listener)
        deadline = time.monotonic() + 20.0
        while not got and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        assert got, "no /tf_static message reached the late listener"
        transforms = {t.child_frame_id: t for t in got[-1].transforms}
        assert set(transforms) == {"multiscope_tool", "multiscope_probe"}
        for k, child in enumerate(("multiscope_tool", "multiscope_probe")):
            t = transforms[child]
            assert t.header.frame_id == ("panda_1_grasptarget", "panda_2_grasptarget")[k]
            np.testing.assert_allclose(
                [t.transform.translation.x, t.transform.translation.z], result.estimates[-1][k][:2], atol=1e-12
            )
    finally:
        if listener is not None:
            listener.destroy_node()
        node.destroy_node()


def test_a_silent_input_warns_by_name_and_clears_when_it_returns(context: Any, stream: list[tuple[str, Any]]) -> None:
    """/diagnostics per input: OK with its rate while it flows, WARN naming the topic once silent past
    ``input_stale_s``, OK again when it returns (issue 51: a silent tool arm had left the node OK)."""
    import time  # noqa: PLC0415

    from diagnostic_msgs.msg import DiagnosticStatus  # noqa: PLC0415

    node = make_node(context, {"input_stale_s": 0.3})
    try:
        got = _capture(node)

        def inputs() -> dict[str, Any]:
            node._publish_status()
            return {s.name.split(" input ")[-1]: s for s in got["pub_diagnostics"][-1].status[1:]}

        feed(node, stream[:200])
        assert {s.level for s in inputs().values()} == {DiagnosticStatus.OK}
        time.sleep(0.5)
        silent = inputs()
        assert {s.level for s in silent.values()} == {DiagnosticStatus.WARN}
        tool_js = "/panda_1/joint_states"
        assert silent[tool_js].message.startswith(f"no message on {tool_js} for ")
        feed(node, [(t, m) for t, m in stream[200:] if t == tool_js][:5])  # the tool arm's joint states return
        back = inputs()
        assert back[tool_js].level == DiagnosticStatus.OK
        assert {s.level for k, s in back.items() if k != tool_js} == {DiagnosticStatus.WARN}
        assert float({kv.key: kv.value for kv in back[tool_js].values}["last stamp (s)"]) > 0.0
        outcome(node)
    finally:
        node.destroy_node()


def test_the_parameter_files_node_section_applies_under_a_namespace_remap(context: Any, tmp_path: Path) -> None:
    """``/**/multiscope_estimator`` (the shipped files' section) reaches the node under ``-r __ns:=/cell_a``.

    Read by rcl's own parameter-file parser, as ``ros2 run`` would: the README's two-cell recipe no longer drops the
    file's node section (``/multiscope_estimator`` matches only the root namespace: with it, this test fails on
    ``/cell_a``) for the built-in defaults.
    """
    import yaml  # noqa: PLC0415

    from multiscope_estimator.node.estimator_node import EstimatorNode  # noqa: PLC0415

    shipped = Path(__file__).resolve().parents[1] / "src/multiscope_bringup/config/franka_duo.yaml"
    assert "/**/multiscope_estimator" in yaml.safe_load(shipped.read_text())
    path = tmp_path / "cell.yaml"
    path.write_text(yaml.safe_dump({"/**/multiscope_estimator": {"ros__parameters": {"tool": "hex_key"}}}))
    for ns in ("/cell_a", "/"):
        node = EstimatorNode(context=context, cli_args=["--ros-args", "-r", f"__ns:={ns}", "--params-file", str(path)])
        try:
            assert node.get_namespace() == ns
            assert node.get_parameter("tool").value == "hex_key", ns
        finally:
            node.destroy_node()
