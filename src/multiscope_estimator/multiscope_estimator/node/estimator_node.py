"""``estimator_node``: the live MultiSCOPE estimator, a lifecycle node over ``core.pipeline.EstimationPipeline``.

configure: parameters -> object models, kinematics, pipeline, publishers. activate: subscriptions (sensor data: best
effort, KEEP_LAST ``input_queue_depth``), taken in batches by a timer (``node/inbox.py``). cleanup: everything
configure made is destroyed. Each detected poke is published as a PokeEvent at once and its MultiSCOPE update runs
on a worker thread while the executor keeps receiving; the outputs carry the poke's measurement stamp. Topics are
relative (they resolve under the node's namespace: ``multiscope/...`` is ``/multiscope/...`` by default); TF goes to
``/tf`` and health to ``/diagnostics``, the standard absolute names. With ``autostart`` false the node waits for a
lifecycle manager. See the package README for topics, QoS and parameters.
"""

from __future__ import annotations

import heapq
import json
import operator
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped, WrenchStamped
from numpy.typing import NDArray
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.utilities import try_shutdown
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import Header, String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from multiscope_estimator.core.common.errors import EstimatorError
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from multiscope_estimator.core.pipeline import EstimationPipeline
from multiscope_estimator.core.policy.config import PRIOR_WRENCH_COV, PolicyConfig
from multiscope_estimator.core.policy.probe_touch import next_lead, past_touches, tilt_candidates
from multiscope_estimator.core.policy.ranking import facing_ee, past_contacts, past_pushes, rank, ranking_belief
from multiscope_estimator.core.policy.stopping import stop_decision
from multiscope_estimator.core.sensing.poke_detector import DetectedPoke
from multiscope_estimator.core.spec import EstimatorSpec
from multiscope_estimator.node.boundary import (
    InputRejectedError,
    joint_positions,
    joint_rows,
    stamp_ns,
    to_time,
    wrench_array,
    wrench_rows,
)
from multiscope_estimator.node.cdr import Batch, joint_state_layout, wrench_stamped_layout
from multiscope_estimator.node.cell import declare_cell_parameters, read_cell
from multiscope_estimator.node.inbox import RawInbox, RawMessage
from multiscope_estimator.node.intake import Entry, TopicIntake
from multiscope_estimator.node.outputs import contact_particles, estimate_pose, next_poke, particle_cloud, poke_event
from multiscope_estimator.node.remote_filter import RemoteFilter
from multiscope_estimator.node.spin import init, spin_until_shutdown
from multiscope_estimator.node.tf import TF_QOS, tf_message, transform_msg
from multiscope_estimator.node.visual import (
    COLOURS,
    contact_arrows,
    delete_all,
    diagnostics,
    marker_geometry,
    mesh_marker,
    pose_array,
)
from multiscope_msgs.msg import ContactParticles, EstimatorStatus, NextPoke, ParticleCloud, PokeEvent
from tf2_msgs.msg import TFMessage

Array = NDArray[np.float64]

CLOUD_QOS = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
POSE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
EVENT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
OBJECTS = ("tool", "probe")
FINAL_COUNTS_PREFIX = "multiscope_estimator final input counts: "
# the longest time between two drains of the input queues: past input_queue_depth / rate, a queue overflowed
LONGEST_PAUSE_PREFIX = "multiscope_estimator longest pause between input drains (s): "
STATE_NAMES = {
    EstimatorStatus.STATE_UNCONFIGURED: "unconfigured",
    EstimatorStatus.STATE_WAITING: "waiting for a poke",
    EstimatorStatus.STATE_IN_CONTACT: "in contact",
    EstimatorStatus.STATE_UPDATING: "updating",
    EstimatorStatus.STATE_ERROR: "error",
}


class EstimatorNode(LifecycleNode):
    """The live estimator (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("multiscope_estimator", **kwargs)
        declare_cell_parameters(self)
        d = self.declare_parameter
        d("autostart", True)  # configure and activate at start; false: leave it to a lifecycle manager
        d("tool_frame", "multiscope_tool")  # TF child of the tool arm's EE frame: the tool's mean pose
        d("probe_frame", "multiscope_probe")  # TF child of the probe arm's EE frame
        d("next_poke", True)  # rank candidate pokes after every update and publish the best (core/policy/ranking.py)
        d("next_poke_objective", PolicyConfig().objective)  # the ranking's objective: design, pose or information
        # recommend pokes on every side of the tool (the tool arm turns it for the probe to reach, as the simulator
        # does); false: only sides facing the probe arm
        d("recommend_every_side", False)
        # which point of the probe's tip leads the next poke (NextPoke.probe_lead, policy/probe_touch.py): the first
        # touch turned by 0, +t or -t rad (PolicyConfig.probe_tilts: 30 deg); 0.0: no preference, the tip's end
        d("probe_lead_tilt_rad", max(PolicyConfig().probe_tilts, default=0.0))
        d("tool", "wrench")
        d("probe", "probe")
        d("seed", 0)
        filter_defaults = MultiScopeConfig()
        d("n_opp", filter_defaults.n_opp)
        d("n_scope_steps", filter_defaults.n_scope_steps)
        d("n_clp_min", filter_defaults.n_clp_min)
        # pairs of one step that may share an OPP (0: no cap): 2 is more accurate, 0 about 12 % faster per update
        d("max_pairs_per_opp", filter_defaults.max_pairs_per_opp)
        # polish each estimate by least squares on the recent pokes' contact model (core/polish/refine.py)
        d("refine_estimate", filter_defaults.refine.enabled)
        d("mu", 0.4)
        d("pairing_tolerance_s", 0.005)
        d("onset_force", 0.6)
        d("release_force", 0.3)
        d("max_force", 200.0)
        # inputs are taken from their queues every this many seconds (node/inbox.py); the queues hold
        # input_queue_depth messages each, which must cover the longest pause of the node at the input rate
        d("input_drain_period_s", 0.01)
        d("input_queue_depth", 1000)
        d("update_in_process", True)  # run MultiSCOPE in a worker process (no GIL contention with ingestion)
        self.pipeline: EstimationPipeline | None = None
        self._policy = PolicyConfig()  # the ranking's settings from the parameters, set at configure
        self._worker = ThreadPoolExecutor(max_workers=1)
        self._pending: list[Future[None]] = []
        self._lock = threading.Lock()
        self._first_poke_due = False  # recommend the first poke on the next tool-arm joint state
        self.received: dict[str, int] = {}
        self.rejected_inputs: dict[str, int] = {}
        self.reasons: dict[str, int] = {}
        self._warned: set[str] = set()
        self._inbox: RawInbox | None = None
        self._drain_timer: Any = None
        self._intakes: dict[str, TopicIntake] = {}  # topic -> its drained payloads' feed calls
        self._last_drain: float | None = None  # monotonic time of the last drain
        self.longest_drain_pause_s = 0.0  # the longest time between two drains since activation
        self.input_callbacks: dict[str, Any] = {}  # topic -> the callback of decoded messages (fault injection)
        self.raw_callbacks: dict[str, Any] = {}  # topic -> one message's CDR bytes handled at once (fault injection)
        self.last_error = ""
        self._remote: RemoteFilter | None = None
        self.last_duration = 0.0
        self.state_code = EstimatorStatus.STATE_UNCONFIGURED
        self._made: list[tuple[str, Any]] = []  # (kind, entity) created by configure, destroyed by cleanup
        self._typestore = get_typestore(Stores.ROS2_JAZZY)

    # ------------------------------------------------------------------------------------------ lifecycle
    def _param(self, name: str) -> Any:
        return self.get_parameter(name).value

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load models and kinematics, build the pipeline, create publishers."""
        try:
            cell = read_cell(self)
            bases = [tuple(float(v) for v in b.reshape(16)) for b in cell.bases]
            self.spec = EstimatorSpec(
                arms=cell.arms,
                frames=cell.frames,
                urdfs=cell.urdfs,
                bases=(bases[0], bases[1]),
                joint_state_topics=tuple(self._resolve(cell.joint_state_topic, a) for a in cell.arms),
                wrench_topics=tuple(self._resolve(cell.wrench_topic, a) for a in cell.arms),
                tool=str(self._param("tool")),
                probe=str(self._param("probe")),
                seed=int(self._param("seed")),
                n_opp=int(self._param("n_opp")),
                n_scope_steps=int(self._param("n_scope_steps")),
                n_clp_min=int(self._param("n_clp_min")),
                max_pairs_per_opp=int(self._param("max_pairs_per_opp")),
                refine=bool(self._param("refine_estimate")),
                mu=float(self._param("mu")),
                pairing_tolerance_ns=int(self._param("pairing_tolerance_s") * 1e9),
                onset_force=float(self._param("onset_force")),
                release_force=float(self._param("release_force")),
                max_force=float(self._param("max_force")),
            )
            self.arms, self.frames = self.spec.arms, self.spec.frames
            depth = int(self._param("input_queue_depth"))
            self._drain_period = float(self._param("input_drain_period_s"))
            if depth < 1 or not self._drain_period > 0:
                raise ValueError("input_queue_depth must be >= 1 and input_drain_period_s > 0")
            # the ranking's settings, refused here (one line, configure fails) rather than at every ranking
            self._policy = PolicyConfig(
                objective=str(self._param("next_poke_objective")),
                probe_tilts=tilt_candidates(float(self._param("probe_lead_tilt_rad"))),
            )
            self._input_qos = QoSProfile(
                depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST
            )
            # the worker process is started by the first reset, after the spec's models and settings validated
            factory = self._remote_filter if bool(self._param("update_in_process")) else None
            self.pipeline = self.spec.build(factory)
            self.models = self.pipeline.models
            self.joint_names = [k.joint_names for k in self.pipeline.kinematics]
        except (EstimatorError, OSError, ValueError, TypeError, RuntimeError, KeyError, IndexError) as err:
            self.last_error = f"configure failed: {err}"
            self.get_logger().error(self.last_error)
            return TransitionCallbackReturn.FAILURE
        self.child_frames = (str(self._param("tool_frame")), str(self._param("probe_frame")))
        self.mesh_markers = [  # each object in its own TF frame, at identity
            mesh_marker(Header(frame_id=child), obj, 0, *marker_geometry(m.mesh), COLOURS[obj])
            for child, obj, m in zip(self.child_frames, OBJECTS, self.models, strict=True)
        ]
        pub = self._lifecycle_publisher
        self.pub_cloud = {o: pub(ParticleCloud, f"multiscope/{o}/particles", CLOUD_QOS) for o in OBJECTS}
        self.pub_pose_array = {o: pub(PoseArray, f"multiscope/{o}/particle_poses", CLOUD_QOS) for o in OBJECTS}
        self.pub_pose = {o: pub(PoseWithCovarianceStamped, f"multiscope/{o}/pose", POSE_QOS) for o in OBJECTS}
        self.pub_contacts = {o: pub(ContactParticles, f"multiscope/{o}/contacts", CLOUD_QOS) for o in OBJECTS}
        self.pub_markers = pub(MarkerArray, "multiscope/markers", EVENT_QOS)
        self.pub_status = pub(EstimatorStatus, "multiscope/status", EVENT_QOS)
        self.pub_poke = pub(PokeEvent, "multiscope/poke", EVENT_QOS)
        self.pub_next = pub(NextPoke, "multiscope/next_poke", POSE_QOS)
        self.pub_tf = pub(TFMessage, "/tf", TF_QOS)
        self.pub_diagnostics = pub(DiagnosticArray, "/diagnostics", EVENT_QOS)
        # the spec of this run, latched, so that a recording of it can be estimated offline bit for bit
        self.pub_config = self.create_publisher(String, "multiscope/config", POSE_QOS)
        self.pub_config.publish(String(data=self.spec.to_json()))
        self._made += [
            ("publisher", self.pub_config),
            ("service", self.create_service(Trigger, "~/reset", self._on_reset)),
            ("timer", self.create_timer(1.0, self._publish_status)),
        ]
        self.state_code = EstimatorStatus.STATE_WAITING
        self._first_poke_due = True
        return super().on_configure(state)

    def _resolve(self, template: str, arm: str) -> str:
        """The full name of an input topic template for ``arm`` (relative names under this node's namespace)."""
        return str(self.resolve_topic_name(template.format(arm=arm)))

    def _lifecycle_publisher(self, msg_type: Any, topic: str, qos: QoSProfile) -> Any:
        publisher = self.create_lifecycle_publisher(msg_type, topic, qos)
        self._made.append(("lifecycle_publisher", publisher))
        return publisher

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy what configure made: publishers, service, timer, the pipeline and the worker process."""
        self.wait_idle()
        for kind, entity in reversed(self._made):
            getattr(self, f"destroy_{kind}")(entity)
        self._made.clear()
        if self._remote is not None:
            self._remote.close()
            self._remote = None
        self.pipeline = None
        self.state_code = EstimatorStatus.STATE_UNCONFIGURED
        return super().on_cleanup(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Shut down from any state: unsubscribe and free as cleanup does."""
        self._unsubscribe()
        if self._made:
            self.on_cleanup(state)
        return TransitionCallbackReturn.SUCCESS

    def _restart_worker(self, poke: DetectedPoke, why: str) -> ActionResult:
        """A new worker process, brought to the state before ``poke`` by replaying the earlier pokes, then ``poke``.

        The filter is deterministic for its seed and inputs, so the replayed state and every later estimate are the
        ones the dead worker would have given (``tests/test_node_outputs.py``).
        """
        assert self.pipeline is not None
        assert self._remote is not None
        done = self.pipeline.pokes[: len(self.pipeline.results)]
        self._count("update", "worker_restarted", f"{why}; restarting it and replaying {len(done)} poke(s)")
        self._remote.close()
        self._remote = None
        self.pipeline.filter = self._remote_filter()
        for earlier in done:
            self.pipeline.filter.update(earlier.poke)
        return self.pipeline.update(poke)

    def _remote_filter(self) -> RemoteFilter:
        if self._remote is None:
            self._remote = RemoteFilter(self.spec.to_json())
        return self._remote.fresh()

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Subscribe to both arms' joint states and wrenches (drained every ``input_drain_period_s``)."""
        inbox = self._inbox = RawInbox(self)
        for i, a in enumerate(self.arms):
            js_topic, w_topic = self.spec.joint_state_topics[i], self.spec.wrench_topics[i]
            feed_js, feed_w = self._js_feed(i), self._w_feed(i)
            self.input_callbacks[js_topic] = self._js_cb(i, f"{a}/joint_states", feed_js)
            self.input_callbacks[w_topic] = self._w_cb(i, f"{a}/wrench", feed_w)
            names, frame, max_force = self.joint_names[i], self.frames[i], self.spec.max_force

            def js_rows(batch: Batch, names: list[str] = names) -> tuple[Array, Any]:
                return joint_rows(batch.layout.names, batch.values, names)

            def w_rows(batch: Batch, frame: str = frame, max_force: float = max_force) -> tuple[Array, Any]:
                return batch.values, wrench_rows(batch.layout.frame_id, batch.values, frame, max_force)

            for topic, msg_type, key, parse, rows, feed in (
                (js_topic, JointState, "joint_states", joint_state_layout, js_rows, feed_js),
                (w_topic, WrenchStamped, "wrench", wrench_stamped_layout, w_rows, feed_w),
            ):
                self._intakes[topic] = TopicIntake(
                    parse,
                    rows,
                    self._decoder(msg_type, f"{a}/{key}"),
                    self.input_callbacks[topic],
                    feed,
                    self._counter(f"{a}/{key}"),
                )
                self.raw_callbacks[topic] = self._raw_callback(topic)
                inbox.add(topic, msg_type, self._input_qos)
        self._last_drain = None
        self._drain_timer = self.create_timer(self._drain_period, self._drain)
        return super().on_activate(state)

    def _decoder(self, msg_type: Any, key: str) -> Any:
        """CDR bytes -> message (rosbags' decoder), or None for a malformed payload (counted).

        For the payloads a batch read leaves (``node/intake.py``). rosbags' deserializer instead of rclpy's typed
        messages: it decodes a JointState in 16 us, a WrenchStamped in 6 us, and the messages it returns are those
        offline estimation reads from a bag, so live and offline run the very same boundary code.
        """
        typename = msg_type.__module__.split(".")[0] + "/msg/" + msg_type.__name__
        deserialize = self._typestore.deserialize_cdr

        def decode(data: bytes) -> Any:
            try:
                return deserialize(data, typename)
            except Exception:  # rosbags insists on the exact size: Fast-CDR pads empty sequences, rosbags does not
                try:
                    return deserialize_message(data, msg_type)  # rclpy's own decoder, the slow path
                except Exception as err:  # a malformed payload must not kill the node: counted like any rejection
                    self._count(key)
                    self._count(key, "malformed_message", f"cannot decode {typename}: {err}")
                    return None

        return decode

    def _raw_callback(self, topic: str) -> Any:
        """One message of ``topic`` as CDR bytes, handled at once (a drain of that message alone)."""

        def raw_cb(data: bytes) -> None:
            self.ingest({topic: [(data, 0)]})

        return raw_cb

    @property
    def rows_read(self) -> dict[str, int]:
        """Per input topic, the payloads fed as rows of a batch read (the rest were decoded one by one)."""
        return {topic: intake.rows for topic, intake in self._intakes.items()}

    def _drain(self) -> None:
        """Take what every input queued since the last tick and feed it in stamp order (see ``node/inbox.py``)."""
        if self._inbox is not None:
            now = time.monotonic()
            if self._last_drain is not None:
                self.longest_drain_pause_s = max(self.longest_drain_pause_s, now - self._last_drain)
            self._last_drain = now
            self._inbox.drain(self.ingest)

    def ingest(self, batch: dict[str, list[RawMessage]]) -> None:
        """Feed a drained batch (topic -> CDR payloads, in arrival order) merged by stamp (see ``node/intake.py``).

        Merged, as one callback per message would have interleaved them: after a pause of the node longer than the
        pairer's patience (20 pairing tolerances), one topic's backlog fed whole before the others' would read as a
        silent stream and its wrenches be rejected as unpaired. ``heapq.merge`` keeps each topic's order, so a stamp
        that goes backwards is still rejected as such.
        """
        streams: list[list[Entry]] = [self._intakes[topic].entries(messages) for topic, messages in batch.items()]
        for _, call, args in heapq.merge(*streams, key=operator.itemgetter(0)):
            call(*args)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Unsubscribe (outputs stop with the lifecycle publishers)."""
        self._unsubscribe()
        return super().on_deactivate(state)

    def _unsubscribe(self) -> None:
        if self._drain_timer is not None:
            self.destroy_timer(self._drain_timer)
            self._drain_timer = None
        if self._inbox is not None:
            self._drain()  # what already arrived is counted and fed, not dropped
            self._inbox.destroy()
            self._inbox = None

    # ------------------------------------------------------------------------------------------ inputs
    def _count(self, key: str, reason: str | None = None, detail: str = "") -> None:
        if reason is None:
            self.received[key] = self.received.get(key, 0) + 1
            return
        self.rejected_inputs[key] = self.rejected_inputs.get(key, 0) + 1
        self.reasons[reason] = self.reasons.get(reason, 0) + 1
        if reason not in self._warned:  # log once per kind; the counters carry the rest
            self._warned.add(reason)
            self.get_logger().warning(f"rejecting {key}: {detail} (further '{reason}' rejections only counted)")

    def _counter(self, key: str) -> Any:
        def received(n: int) -> None:
            self.received[key] = self.received.get(key, 0) + n

        return received

    def _js_feed(self, arm: int) -> Any:
        """(stamp ns, joint positions in URDF order) of ``arm`` -> the pipeline (and the first poke's ranking)."""

        def feed(t_ns: int, q: Array) -> None:
            assert self.pipeline is not None
            self._handle(self.pipeline.feed_joint_state(arm, t_ns, q))
            if arm == 0 and self._first_poke_due and bool(self._param("next_poke")):
                self._first_poke_due = False
                with self._lock:  # on the update worker: in order with the updates, off the input path
                    self._pending.append(self._worker.submit(self._publish_first_poke, t_ns, q))

        return feed

    def _w_feed(self, arm: int) -> Any:
        """(stamp ns, libfranka wrench) of ``arm`` -> the pipeline."""

        def feed(t_ns: int, w: Array) -> None:
            assert self.pipeline is not None
            self._handle(self.pipeline.feed_wrench(arm, t_ns, w))

        return feed

    def _js_cb(self, arm: int, key: str, feed: Any) -> Any:
        def cb(msg: JointState) -> None:
            self._count(key)
            try:
                q = joint_positions(msg, self.joint_names[arm])
            except InputRejectedError as rej:
                self._count(key, rej.reason, str(rej))
                return
            feed(stamp_ns(msg), q)

        return cb

    def _w_cb(self, arm: int, key: str, feed: Any) -> Any:
        max_force = self.spec.max_force

        def cb(msg: WrenchStamped) -> None:
            self._count(key)
            try:
                w = wrench_array(msg, self.frames[arm], max_force)
            except InputRejectedError as rej:
                self._count(key, rej.reason, str(rej))
                return
            feed(stamp_ns(msg), w)

        return cb

    def _handle(self, pokes: list[DetectedPoke]) -> None:
        for poke in pokes:
            self._publish_poke(poke)
            with self._lock:
                self._pending.append(self._worker.submit(self._update, poke))

    # ------------------------------------------------------------------------------------------ outputs
    def _publish_poke(self, poke: DetectedPoke) -> None:
        assert self.pipeline is not None
        self.pub_poke.publish(poke_event(poke, len(self.pipeline.pokes) - 1, self.frames))

    def _update(self, poke: DetectedPoke) -> None:
        assert self.pipeline is not None
        self.state_code = EstimatorStatus.STATE_UPDATING
        t0 = time.perf_counter()
        try:
            try:
                result = self.pipeline.update(poke)
            except RuntimeError as err:
                if self._remote is None or self._remote.alive:
                    raise
                result = self._restart_worker(poke, str(err))
        except Exception as err:  # a failed update must not kill the node; it is reported and counted
            self._count("update", "update_failed", str(err))
            self.last_error = f"update failed: {err}"
            self.state_code = EstimatorStatus.STATE_ERROR
            return
        self.last_duration = time.perf_counter() - t0
        self._publish_result(result)
        if bool(self._param("next_poke")):
            try:
                self._publish_next_poke(result, poke)
            except Exception as err:  # a failed ranking must not stop the estimation
                self._count("update", "next_poke_failed", str(err))
        self.state_code = EstimatorStatus.STATE_WAITING
        self._publish_status()

    def _publish_result(self, res: ActionResult) -> None:
        """Poses and TF first (what an operator or a planner waits for), then particles, contacts and markers."""
        stamp = to_time(res.stamp_ns)
        estimates = (("tool", res.tool), ("probe", res.probe))
        transforms = []
        for k, (obj, est) in enumerate(estimates):
            self.pub_pose[obj].publish(estimate_pose(est, stamp, self.frames[k]))
            transforms.append(transform_msg(se2_to_matrix(est.mean), stamp, self.frames[k], self.child_frames[k]))
        self.pub_tf.publish(tf_message(transforms))
        markers = MarkerArray()
        for k, (obj, est) in enumerate(estimates):
            frame = self.frames[k]
            cloud = particle_cloud(est, stamp, frame, obj)
            self.pub_cloud[obj].publish(cloud)
            self.pub_pose_array[obj].publish(pose_array(cloud.header, est.poses))
            contacts = contact_particles(est, stamp, frame, obj)
            self.pub_contacts[obj].publish(contacts)
            mesh = self.mesh_markers[k]  # built once at configure (thousands of points): only its stamp changes
            mesh.header.stamp = stamp
            markers.markers.append(mesh)
            if len(est.contacts.weights):
                arrows = contact_arrows(
                    contacts.header,
                    f"{obj}_contacts",
                    est.contacts.points_ee,
                    est.contacts.forces_ee,
                    est.contacts.weights,
                )
                markers.markers += arrows
        self.pub_markers.publish(markers)

    def _publish_next_poke(self, res: ActionResult, poke: DetectedPoke) -> None:
        """Rank candidate pokes after ``res`` (its tool particles, ``ranking_belief``) and publish the best."""
        poses, weights = ranking_belief(res, self._policy)
        self._publish_ranking(res.stamp_ns, poke.poke.w_T_ee[0], poses, weights, poke.poke.wrench_cov[0])

    def _publish_first_poke(self, stamp: int, q_tool: Array) -> None:
        """The recommendation before any poke: the prior's particles, ranked at the tool arm's pose ``q_tool``.

        Published once per estimation (after configure and each reset), on the first tool-arm joint state, so an
        operator, or ``sim_node --policy active``, has the first poke from the estimator as well as the later ones.
        """
        assert self.pipeline is not None
        if self.pipeline.results:  # a poke came first: its update already recommended
            return
        try:
            poses, _ = self.pipeline.prior_particles()
            w_t_ee = self.pipeline.kinematics[0].fk(q_tool)
            self._publish_ranking(stamp, w_t_ee, poses, np.full(len(poses), 1.0 / len(poses)), PRIOR_WRENCH_COV)
        except Exception as err:  # a failed ranking must not stop the estimation
            self._count("update", "next_poke_failed", str(err))

    def _publish_ranking(self, stamp: int, w_t_ee: Array, poses: Array, weights: Array, cov: Array) -> None:
        """Rank candidate pokes for tool particles ``poses``, the tool arm's EE at ``w_t_ee``; publish the best."""
        assert self.pipeline is not None
        probe_base = self.pipeline.kinematics[1].world_T_base[:3, 3]
        # towards the probe arm's side, or all round where the tool arm turns the tool for the probe to reach
        every_side = bool(self._param("recommend_every_side"))
        facing = None if every_side else facing_ee(w_t_ee, w_t_ee[:3, 3], probe_base)
        config = self._policy
        results = self.pipeline.results
        args = (poses, weights, cov, config, facing, past_contacts(results), past_pushes(results))
        # in the worker process where there is one (off the GIL of the 1 kHz inputs), the same function either way
        ranking = self._remote.rank(*args) if self._remote is not None else rank(self.models[0], *args)
        lead = next_lead(past_touches(results), config.probe_tilts)
        stop = stop_decision(ranking, results, config)
        self.pub_next.publish(next_poke(ranking, stamp, self.frames[0], lead, stop))

    def _publish_status(self) -> None:
        if self.pipeline is None:
            return
        st = EstimatorStatus()
        st.header.stamp = self.get_clock().now().to_msg()
        st.state = self.state_code
        st.pokes_processed = len(self.pipeline.results)
        st.last_update_duration_s = float(self.last_duration)
        st.memory_dropped = [bool(r.memory_dropped) for r in self.pipeline.results]
        keys = sorted(set(self.received) | set(self.rejected_inputs))
        st.input_names = keys
        st.received = [self.received.get(k, 0) for k in keys]
        st.rejected = [self.rejected_inputs.get(k, 0) for k in keys]
        reasons = {**self.reasons, **self.pipeline.rejected}
        st.rejection_reasons = sorted(reasons)
        st.rejection_counts = [reasons[r] for r in st.rejection_reasons]
        values: dict[str, Any] = {"pokes processed": st.pokes_processed, "last update (s)": f"{self.last_duration:.3f}"}
        values.update({f"received {k}": n for k, n in zip(keys, st.received, strict=True)})
        values.update({f"rejected: {r}": reasons[r] for r in st.rejection_reasons})
        polish = self.pipeline.results[-1].refinement if self.pipeline.results else {}
        if "pokes" in polish:  # the last polish: is the published pose it, how well it explains the pokes
            values["polish applied"] = polish["applied"] == 1.0
            values["polish cost per poke"] = f"{polish['cost'] / max(polish['pokes'], 1.0):.2f}"
            values["wrench offset read (share of |F|, |T|)"] = f"{polish.get('wrench_offset_rel', 0.0):.3f}"
            values["polish cost per poke the offset explains"] = (
                f"{polish.get('noise_cost', 0.0) / max(polish['pokes'], 1.0):.2f}"
            )
        error = self.last_error if self.state_code == EstimatorStatus.STATE_ERROR else ""
        diag = diagnostics(
            st.header.stamp,
            f"{self.get_name()}: estimation",
            STATE_NAMES.get(st.state, "unknown"),
            error,
            values,
            sum(reasons.values()),
            "/".join(self.arms),
        )
        try:
            self.pub_status.publish(st)
            self.pub_diagnostics.publish(diag)
        except Exception as err:  # publishing while inactive is refused by lifecycle publishers
            self.get_logger().debug(f"status not published: {err}")

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            pending = list(self._pending)
            self._pending.clear()
        for f in pending:
            f.result()
        assert self.pipeline is not None
        self.pipeline.reset()
        self._first_poke_due = True
        try:
            self.pub_markers.publish(delete_all())
        except Exception as err:  # inactive: nothing is drawn to clear
            self.get_logger().debug(f"markers not cleared: {err}")
        response.success = True
        response.message = "estimation reset"
        return response

    def wait_idle(self, timeout: float = 60.0) -> bool:
        """Block until every submitted update has finished (for tests and shutdown)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                if all(f.done() for f in self._pending):
                    return True
            time.sleep(0.05)
        return False

    def destroy_node(self) -> None:
        """Finish the running update, then destroy."""
        self._worker.shutdown(wait=True)
        if self._remote is not None:
            self._remote.close()
            self._remote = None
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """Entry point of ``ros2 run multiscope_estimator estimator_node``.

    With ``autostart`` (the default) it configures and activates itself and exits 1 with a one-line error when
    configuration fails; otherwise it waits in ``unconfigured`` for a lifecycle manager. SIGINT and SIGTERM end it
    cleanly.
    """
    init(args=args)
    node = EstimatorNode()
    if bool(node.get_parameter("autostart").value):
        if node.trigger_configure() != TransitionCallbackReturn.SUCCESS:
            node.destroy_node()
            try_shutdown()
            raise SystemExit(1)
        node.trigger_activate()
    try:
        spin_until_shutdown(node)
    finally:
        try:
            node._drain()  # what is still queued counts as received
        except Exception as err:  # the context may be gone already (a signal shut it down)
            node.get_logger().warning(f"inputs still queued at shutdown not read: {err}")
        # the final per-input receive counts, one JSON line: what a supervisor compares with a recording (the last
        # 1 Hz status can be up to a second stale)
        print(FINAL_COUNTS_PREFIX + json.dumps(dict(sorted(node.received.items()))), flush=True)
        print(f"{LONGEST_PAUSE_PREFIX}{node.longest_drain_pause_s:.4f}", flush=True)
        node.destroy_node()
        try_shutdown()


if __name__ == "__main__":
    main()
