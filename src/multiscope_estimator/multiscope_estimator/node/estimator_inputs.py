"""The estimator node's input side: both arms' joint states and wrenches, subscribed, drained, checked and fed.

Subscriptions take CDR payloads (sensor data: best effort, KEEP_LAST ``input_queue_depth``) into queues that a timer
drains every ``input_drain_period_s`` (``node/inbox.py``); each drained batch is read in rows where its layout
allows (``node/cdr.py``, ``node/intake.py``) and decoded message by message otherwise, merged by stamp and fed to
the pipeline. Every input is counted, every rejection counted by reason and logged once per reason; a malformed
payload never stops the node. ``EstimatorNode`` builds on this and says what a detected poke leads to.
"""

from __future__ import annotations

import heapq
import operator
import time
from typing import Any

import numpy as np
from geometry_msgs.msg import WrenchStamped
from numpy.typing import NDArray
from rclpy.lifecycle import LifecycleNode
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState

from multiscope_estimator.core.pipeline import EstimationPipeline
from multiscope_estimator.core.sensing.poke_detector import DetectedPoke
from multiscope_estimator.core.spec import EstimatorSpec
from multiscope_estimator.node.boundary import (
    InputRejectedError,
    joint_positions,
    joint_rows,
    stamp_ns,
    wrench_array,
    wrench_rows,
)
from multiscope_estimator.node.cdr import Batch, joint_state_layout, wrench_stamped_layout
from multiscope_estimator.node.inbox import RawInbox, RawMessage
from multiscope_estimator.node.intake import Entry, TopicIntake

Array = NDArray[np.float64]


class EstimatorInputs(LifecycleNode):
    """The input half of ``EstimatorNode`` (see the module docstring); its subclass handles the pokes."""

    # set by the subclass's configure
    pipeline: EstimationPipeline | None
    spec: EstimatorSpec
    arms: tuple[str, str]
    frames: tuple[str, str]
    joint_names: list[list[str]]
    _input_qos: QoSProfile
    _drain_period: float

    def __init__(self, name: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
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
        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self.last_received: dict[str, float] = {}  # input -> monotonic time of its last message (s)
        self.last_stamp_ns: dict[str, int] = {}  # input -> the stamp of its last message fed
        self.activated_at: float | None = None  # monotonic time of the last activation (inputs expected since)

    # ------------------------------------------------------------------------------------------ what a subclass does
    def _handle(self, pokes: list[DetectedPoke]) -> None:
        """The pokes the pipeline detected on the last input."""
        raise NotImplementedError

    def _on_tool_joint_state(self, t_ns: int, q: Array) -> None:
        """A tool-arm joint state was fed (stamp ns, joint positions in URDF order)."""

    # ------------------------------------------------------------------------------------------ subscriptions
    def _subscribe(self) -> None:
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
        self.activated_at = time.monotonic()
        self._drain_timer = self.create_timer(self._drain_period, self._drain)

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

    def input_topics(self) -> dict[str, str]:
        """Each input's counter key (``<arm>/joint_states``, ``<arm>/wrench``) -> its resolved topic."""
        out = {}
        for i, a in enumerate(self.arms):
            out[f"{a}/joint_states"] = self.spec.joint_state_topics[i]
            out[f"{a}/wrench"] = self.spec.wrench_topics[i]
        return out

    def _unsubscribe(self) -> None:
        self.activated_at = None
        if self._drain_timer is not None:
            self.destroy_timer(self._drain_timer)
            self._drain_timer = None
        if self._inbox is not None:
            self._drain()  # what already arrived is counted and fed, not dropped
            self._inbox.destroy()
            self._inbox = None

    # ------------------------------------------------------------------------------------------ counting and feeding
    def _count(self, key: str, reason: str | None = None, detail: str = "") -> None:
        if reason is None:
            self.received[key] = self.received.get(key, 0) + 1
            self.last_received[key] = time.monotonic()
            return
        self.rejected_inputs[key] = self.rejected_inputs.get(key, 0) + 1
        self.reasons[reason] = self.reasons.get(reason, 0) + 1
        if reason not in self._warned:  # log once per kind; the counters carry the rest
            self._warned.add(reason)
            self.get_logger().warning(f"rejecting {key}: {detail} (further '{reason}' rejections only counted)")

    def _counter(self, key: str) -> Any:
        def received(n: int) -> None:
            self.received[key] = self.received.get(key, 0) + n
            self.last_received[key] = time.monotonic()

        return received

    def _js_feed(self, arm: int) -> Any:
        """(stamp ns, joint positions in URDF order) of ``arm`` -> the pipeline (and ``_on_tool_joint_state``)."""
        key = f"{self.arms[arm]}/joint_states"

        def feed(t_ns: int, q: Array) -> None:
            assert self.pipeline is not None
            self.last_stamp_ns[key] = t_ns
            self._handle(self.pipeline.feed_joint_state(arm, t_ns, q))
            if arm == 0:
                self._on_tool_joint_state(t_ns, q)

        return feed

    def _w_feed(self, arm: int) -> Any:
        """(stamp ns, libfranka wrench) of ``arm`` -> the pipeline."""
        key = f"{self.arms[arm]}/wrench"

        def feed(t_ns: int, w: Array) -> None:
            assert self.pipeline is not None
            self.last_stamp_ns[key] = t_ns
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
