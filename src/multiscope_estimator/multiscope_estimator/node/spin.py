"""The nodes' main loop: EventsExecutor spun until SIGINT/SIGTERM shut the context down."""

from __future__ import annotations

from typing import Any

from rclpy.executors import ExternalShutdownException
from rclpy.utilities import ok


def spin_until_shutdown(node: Any) -> None:
    """Spin ``node`` on an EventsExecutor until its context is shut down (SIGINT, SIGTERM) or Ctrl-C.

    ``spin_once`` in a loop rather than ``spin()``: the 7.1.6 EventsExecutor's ``spin()`` neither returns when the
    signal handler shuts the context down nor stays idle (measured: a full core).
    """
    from rclpy.experimental.events_executor import EventsExecutor  # noqa: PLC0415

    executor = EventsExecutor(context=node.context)
    executor.add_node(node)
    try:
        while ok(context=node.context):
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
