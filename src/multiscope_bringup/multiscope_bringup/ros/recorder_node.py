"""``recorder_node``: record topics to a rosbag2 directory (MCAP, metadata.yaml version 9) through rosbags.

Raw serialized subscriptions (no re-serialisation), one per topic, with a QoS compatible with every publisher (best
effort if any publisher is, transient local if all are) and KEEP_LAST ``queue_depth``; each topic's offered QoS is
recorded. The queues are taken every ``drain_period_s`` (``multiscope_estimator/node/inbox.py``: one executor
dispatch per tick, not per message, which is what kept the recorder from keeping up with 4 topics at 1 kHz) and
written merged in the order the middleware received them, with that receive time as log time.
Topics are discovered every ``discovery_period_s`` (all of them, or those in ``topics``). The pending chunk is
closed and flushed to disk every ``flush_period_s``, so a killed recorder loses at most that much: recover such a
bag with ``./multiscope recover BAG OUT``. SIGINT and SIGTERM finalise the bag (summary and metadata.yaml).
"""

from __future__ import annotations

import heapq
import time
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import try_shutdown
from rosbags.interfaces import Qos
from rosbags.rosbag2 import StoragePlugin, Writer

from multiscope_bringup.bag import qos, typestore
from multiscope_estimator.node.inbox import RawInbox, RawMessage
from multiscope_estimator.node.spin import init, spin_until_shutdown


def _offered(info: Any) -> Qos:
    q = info.qos_profile
    return qos(
        int(q.depth),
        reliable=q.reliability != ReliabilityPolicy.BEST_EFFORT,
        latched=q.durability == DurabilityPolicy.TRANSIENT_LOCAL,
        keep_all=q.history != HistoryPolicy.KEEP_LAST,
    )


class RecorderNode(Node):
    """Raw-subscription recorder (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        output = str(self.declare_parameter("output", "").value)
        self.wanted = [t for t in self.declare_parameter("topics", [""]).value if t]
        discovery = float(self.declare_parameter("discovery_period_s", 0.5).value)
        self.flush_period = float(self.declare_parameter("flush_period_s", 1.0).value)
        drain = float(self.declare_parameter("drain_period_s", 0.01).value)
        self.depth = int(self.declare_parameter("queue_depth", 1000).value)  # >= the input rate x the longest pause
        if not drain > 0 or self.depth < 1:
            raise ValueError("drain_period_s must be > 0 and queue_depth >= 1")
        if not output:
            raise ValueError("parameter 'output' (the new bag directory) is required")
        if Path(output).exists():
            raise ValueError(f"output {output} exists (refusing to overwrite)")
        self.store = typestore()
        self.writer = Writer(Path(output), version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.connections: dict[str, Any] = {}
        self.inbox = RawInbox(self)
        self.counts: dict[str, int] = {}
        self.skipped: set[str] = set()
        self._last_flush = time.monotonic()
        self.create_timer(discovery, self._discover)
        self.create_timer(drain, self.drain)
        self.create_timer(min(self.flush_period, 0.5), self._maybe_flush)
        self._discover()

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.connections or topic in self.skipped or (self.wanted and topic not in self.wanted):
                continue
            msgtype = types[0]
            if msgtype not in self.store.types:
                self.skipped.add(topic)
                self.get_logger().warning(f"not recording {topic}: type {msgtype} unknown to the typestore")
                continue
            pubs = self.get_publishers_info_by_topic(topic)
            if not pubs:
                continue
            offered = [_offered(p) for p in pubs]
            best_effort = any(p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for p in pubs)
            latched = all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in pubs)
            qos = QoSProfile(
                depth=self.depth,
                reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
            )
            self.connections[topic] = self.writer.add_connection(
                topic, msgtype, typestore=self.store, offered_qos_profiles=offered
            )
            module, _, name = msgtype.rpartition("/")
            pkg = module.split("/")[0]
            cls = getattr(__import__(f"{pkg}.msg", fromlist=[name]), name)
            self.inbox.add(topic, cls, qos)
            self.counts[topic] = 0
            self.get_logger().info(f"recording {topic} ({msgtype})")

    def drain(self) -> None:
        """Write what every topic received since the last tick."""
        self.inbox.drain(self._write)

    def _write(self, batch: dict[str, list[RawMessage]]) -> None:
        streams = [[(t, topic, data) for data, t in msgs] for topic, msgs in batch.items()]
        for t, topic, data in heapq.merge(*streams):  # receive order across topics, as one callback each would be
            self.writer.write(self.connections[topic], t, data)  # log time = receive time
            self.counts[topic] += 1

    def _maybe_flush(self) -> None:
        if time.monotonic() - self._last_flush < self.flush_period:
            return
        storage: Any = self.writer.storage  # rosbags' McapWriter: close_chunk() is public, chunk/bio are not typed
        if storage is not None and hasattr(storage, "close_chunk") and any(storage.chunk.msgs.values()):
            storage.close_chunk()  # rosbags starts a new chunk itself on the next write
            storage.bio.flush()
        self._last_flush = time.monotonic()

    def close(self) -> None:
        """Write what is still queued, then finalise the bag (summary, metadata.yaml)."""
        try:
            self.drain()
        except Exception as err:  # the context may be gone already (a signal shut it down): keep what was written
            self.get_logger().warning(f"messages still queued at shutdown not written: {err}")
        self.writer.close()


def main(args: list[str] | None = None) -> None:
    """Entry point of ``ros2 run multiscope_bringup recorder_node``; exits 2 with one line on bad parameters."""
    import sys  # noqa: PLC0415

    init(args=args)
    try:
        node = RecorderNode()
    except ValueError as err:
        print(f"recorder_node: error: {err}", file=sys.stderr)
        try_shutdown()
        raise SystemExit(2) from None
    try:
        spin_until_shutdown(node)
    finally:
        node.close()
        node.destroy_node()
        try_shutdown()
        print(f"recorder_node: {sum(node.counts.values())} messages on {len(node.counts)} topics", file=sys.stderr)


if __name__ == "__main__":
    main()
