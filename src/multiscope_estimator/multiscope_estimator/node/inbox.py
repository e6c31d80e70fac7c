"""Raw subscriptions drained in batches from a timer: 1 kHz inputs without the executor's per-message cost.

An executor dispatches every message on its own: ``benchmark load`` profiled the estimator at 2 x 2 topics x 1 kHz
and found about half of its main thread in the EventsExecutor's dispatch (58 us per message for a callback that does
nothing), more than decoding and estimation together. ``take_message`` on the subscription's own handle costs about
2 us (measured on this 2-core VM), so a timer that takes whatever arrived since its last tick pays the dispatch once
per tick instead of once per message. The subscriptions are made on the node's rcl handle but not registered with an
executor (rclpy has no public call for an executor-less subscription: ``Node.create_subscription`` always hands the
subscription to the node's callback group, and every executor then dispatches it message by message); their queues
(KEEP_LAST ``depth``) hold what arrives between ticks, so ``depth`` must cover the longest pause of the node's
thread at the input rate (1000 samples: 1 s at 1 kHz).

Each taken message keeps the middleware's receive time (``received_timestamp``, ns, system clock), which the
recorder writes as log time exactly as it did when it took the clock in a per-message callback.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.qos import QoSProfile
from rclpy.type_support import check_for_type_support

RawMessage = tuple[bytes, int]  # CDR bytes, receive time (ns)


class RawInbox:
    """Executor-less raw subscriptions of one node, drained together by ``drain`` (from a timer or by hand)."""

    def __init__(self, node: Any) -> None:
        self._node = node
        self._subs: dict[str, tuple[Any, Any]] = {}  # topic -> (rcl subscription handle, message type)

    def add(self, topic: str, msg_type: Any, qos: QoSProfile) -> None:
        """Subscribe to ``topic`` (resolved in the node's namespace) with ``qos``; messages wait for ``drain``."""
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy  # noqa: PLC0415

        check_for_type_support(msg_type)  # loads the type support the rcl subscription needs
        with self._node.handle:
            handle = _rclpy.Subscription(self._node.handle, msg_type, topic, qos.get_c_qos_profile())
        self._subs[topic] = (handle, msg_type)

    @property
    def topics(self) -> list[str]:
        """The subscribed topics, in the order they were added."""
        return list(self._subs)

    def take(self, topic: str, limit: int = 100_000) -> list[RawMessage]:
        """Everything queued on ``topic`` (at most ``limit``), oldest first."""
        handle, msg_type = self._subs[topic]
        out: list[RawMessage] = []
        while len(out) < limit:
            got = handle.take_message(msg_type, True)
            if got is None:
                break
            data, info = got
            out.append((data, int(info["received_timestamp"])))
        return out

    def drain(self, handler: Callable[[dict[str, list[RawMessage]]], None]) -> int:
        """Take every topic's queue and hand them to ``handler`` together; returns the number of messages."""
        batch = {topic: self.take(topic) for topic in self._subs}
        n = sum(len(v) for v in batch.values())
        if n:
            handler(batch)
        return n

    def destroy(self) -> None:
        """Destroy every subscription (what is still queued is dropped)."""
        for handle, _ in self._subs.values():
            handle.destroy_when_not_in_use()
        self._subs.clear()
