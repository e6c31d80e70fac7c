"""The nodes' main loop: an EventsExecutor spun until SIGINT/SIGTERM (or the caller) asks it to stop.

rclpy's own signal handler shuts the context down from inside the signal, while the executor may still hold rcl
callbacks for the node's entities. The 7.1.5 EventsExecutor then tears those down against a dead context, and in
about one SIGINT in three (a lifecycle node, after ``configure``) some stay registered: its destructor prints
``Destroying callback manager with callbacks remaining`` and aborts the process (SIGABRT, exit -6, seen in CI).
So the processes start rclpy without its signal handlers (:func:`init`), the signal only sets a flag, and the
executor is shut down while the context is still alive; the caller then destroys the node and shuts rclpy down.
"""

from __future__ import annotations

import signal
import threading
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import ok


def init(args: list[str] | None = None) -> None:
    """``rclpy.init`` for a node process whose main loop is :func:`spin_until_shutdown` (it handles the signals)."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)


def spin_until_shutdown(node: Any, stop: threading.Event | None = None) -> None:
    """Spin ``node`` on an EventsExecutor until SIGINT, SIGTERM, ``stop`` is set or the context is shut down.

    ``spin_once`` in a loop rather than ``spin()``: the 7.1.5 EventsExecutor's ``spin()`` neither returns when the
    signal handler shuts the context down nor stays idle (measured: a full core); the 0.1 s timeout is also how
    soon a signal is noticed. Signals are taken only when called from the main thread (Python's rule).
    """
    from rclpy.experimental.events_executor import EventsExecutor  # noqa: PLC0415

    stop = stop if stop is not None else threading.Event()
    previous: dict[signal.Signals, Any] = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, lambda *_: stop.set())
    executor = EventsExecutor(context=node.context)
    executor.add_node(node)
    try:
        while not stop.is_set() and ok(context=node.context):
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown(timeout_sec=5.0)  # removes the node's rcl callbacks while the context still lives
        for signum, handler in previous.items():
            signal.signal(signum, handler)
