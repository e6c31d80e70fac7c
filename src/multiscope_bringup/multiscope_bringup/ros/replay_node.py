"""``replay_node``: publish a bag's messages with their original timing (``rate`` factor), raw, with recorded QoS.

Messages go out in log-time order, paced against the wall clock (no burst: at the default rate nothing is dropped
that the recording kept). Each topic is offered with the reliability and durability it was recorded with. With
``clock`` true, ``/clock`` is published from the log times (recorded ``/clock`` messages are then skipped).
Topics in ``skip_topics`` (default: the estimator's outputs, so a new estimator can be recorded) are not replayed.
"""

from __future__ import annotations

import importlib
import threading
import time
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import try_shutdown
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock

from multiscope_bringup.bag import typestore
from multiscope_estimator.node.spin import init, spin_until_shutdown

DEFAULT_SKIP = ["/multiscope/*", "/rosout", "/parameter_events", "/multiscope_estimator/transition_event"]


def _skipped(topic: str, patterns: list[str]) -> bool:
    return any(topic == p or (p.endswith("*") and topic.startswith(p[:-1])) for p in patterns)


def _qos(conn: Any) -> QoSProfile:
    offered = list(getattr(conn.ext, "offered_qos_profiles", []) or [])
    best_effort = any(q.reliability.name == "BEST_EFFORT" for q in offered)
    latched = bool(offered) and all(q.durability.name == "TRANSIENT_LOCAL" for q in offered)
    return QoSProfile(
        depth=100 if not latched else 1,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class ReplayNode(Node):
    """Replays one bag (see the module docstring); ``done`` is set when the last message is out."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("replay", **kwargs)
        bag = Path(str(self.declare_parameter("bag", "").value))
        self.rate = float(self.declare_parameter("rate", 1.0).value)
        self.clock = bool(self.declare_parameter("clock", True).value)
        self.start_delay = float(self.declare_parameter("start_delay_s", 1.0).value)
        # wait (60 s at most) until every joint-state and wrench topic has this many subscribers (the estimator and
        # a recorder: 2), so that no sensor message is published before they listen; then start_delay_s more
        self.wait_for_subscribers = int(self.declare_parameter("wait_for_subscribers", 0).value)
        self.shutdown_when_done = bool(self.declare_parameter("shutdown_when_done", False).value)
        skip = [s for s in self.declare_parameter("skip_topics", DEFAULT_SKIP).value if s]
        if not bag.exists():
            raise ValueError(f"bag not found: {bag}")
        if self.rate <= 0:
            raise ValueError("rate must be > 0")
        if self.clock:
            skip.append("/clock")
        self.reader = AnyReader([bag], default_typestore=typestore())
        self.reader.open()
        self.conns = [c for c in self.reader.connections if not _skipped(c.topic, skip)]
        self.pubs: dict[int, Any] = {}
        for conn in self.conns:
            pkg, _, name = conn.msgtype.partition("/msg/")
            cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
            self.pubs[conn.id] = self.create_publisher(cls, conn.topic, _qos(conn))
        self.pub_clock = self.create_publisher(Clock, "/clock", QoSProfile(depth=10)) if self.clock else None
        self.published = 0
        self.done = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        sensors = [self.pubs[c.id] for c in self.conns if "joint_states" in c.topic or "wrench" in c.topic]
        deadline = time.monotonic() + 60.0
        while self.wait_for_subscribers > 0 and time.monotonic() < deadline:
            if all(pub.get_subscription_count() >= self.wait_for_subscribers for pub in sensors):
                break
            if self._stop.wait(0.1):
                return
        if self._stop.wait(self.start_delay):
            return
        t_first: int | None = None
        wall0 = time.monotonic()
        for conn, t_ns, raw in self.reader.messages(connections=self.conns):
            if self._stop.is_set():
                return
            t_first = t_ns if t_first is None else t_first
            delay = wall0 + (t_ns - t_first) / 1e9 / self.rate - time.monotonic()
            if delay > 0 and self._stop.wait(delay):
                return
            if self.pub_clock is not None:
                clock = Clock()
                clock.clock.sec, clock.clock.nanosec = t_ns // 1_000_000_000, t_ns % 1_000_000_000
                self.pub_clock.publish(clock)
            self.pubs[conn.id].publish(bytes(raw))
            self.published += 1
        self.done.set()

    def destroy_node(self) -> None:
        """Stop the replay thread, close the bag, destroy."""
        self._stop.set()
        self._thread.join(timeout=5)
        self.reader.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """Entry point of ``ros2 run multiscope_bringup replay_node``; exits 2 with one line on bad parameters."""
    import sys  # noqa: PLC0415

    init(args=args)
    try:
        node = ReplayNode()
    except (ValueError, OSError) as err:
        print(f"replay_node: error: {err}", file=sys.stderr)
        try_shutdown()
        raise SystemExit(2) from None

    stop = threading.Event()

    def stop_when_done() -> None:
        node.done.wait()
        if node.shutdown_when_done:
            time.sleep(1.0)  # let the last messages leave
            stop.set()

    stopper = threading.Thread(target=stop_when_done, daemon=True)
    stopper.start()
    try:
        spin_until_shutdown(node, stop)
    finally:
        print(f"replay_node: published {node.published} messages", file=sys.stderr)
        node.destroy_node()
        try_shutdown()


if __name__ == "__main__":
    main()
