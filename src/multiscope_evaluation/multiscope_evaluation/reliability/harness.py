"""Feed a stream through a real ``EstimatorNode`` (configured and active) by calling its subscription callbacks.

No DDS traffic: the messages reach the very callbacks rclpy would call, in order, on the calling thread, while the
node's worker runs the MultiSCOPE updates as it does live. What comes out is what the node would publish: its
estimates, and the counters of its ``EstimatorStatus``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from multiscope_evaluation.reliability.streams import Stream

Array = NDArray[np.float64]


@dataclass
class Outcome:
    """Per-poke estimates (tool, probe means), rejection counters by reason, received counts per input."""

    estimates: list[tuple[Array, Array]] = field(default_factory=list)
    reasons: dict[str, int] = field(default_factory=dict)
    received: dict[str, int] = field(default_factory=dict)
    rejected: dict[str, int] = field(default_factory=dict)
    warnings: int = 0

    def same_estimates(self, other: Outcome) -> bool:
        """Bit-identical per-poke estimates."""
        return len(self.estimates) == len(other.estimates) and all(
            np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
            for a, b in zip(self.estimates, other.estimates, strict=True)
        )


def new_node(context: Any, params: dict[str, Any] | None = None) -> Any:
    """An unconfigured ``EstimatorNode`` of the simulated cell, ``params`` (name -> value) overriding its defaults."""
    import tempfile  # noqa: PLC0415
    from pathlib import Path  # noqa: PLC0415

    import rclpy  # noqa: PLC0415

    from multiscope_estimator.node.estimator_node import EstimatorNode  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import urdf_parameters  # noqa: PLC0415

    cell = urdf_parameters(Path(tempfile.mkdtemp(prefix="multiscope-urdf-")))
    overrides = [rclpy.parameter.Parameter(k, value=v) for k, v in {**cell, **(params or {})}.items()]
    return EstimatorNode(context=context, parameter_overrides=overrides)


def make_node(context: Any, params: dict[str, Any] | None = None) -> Any:
    """A configured, active ``EstimatorNode`` (parameters as name -> value)."""
    from rclpy.lifecycle import TransitionCallbackReturn  # noqa: PLC0415

    node = new_node(context, params)
    if node.trigger_configure() != TransitionCallbackReturn.SUCCESS:
        node.destroy_node()
        raise RuntimeError("estimator_node failed to configure")
    node.trigger_activate()
    return node


def feed(node: Any, stream: Stream) -> None:
    """Deliver every message to the node's callback for its topic."""
    callbacks = node.input_callbacks
    for topic, msg in stream:
        callbacks[topic](msg)


def feed_payloads(node: Any, stream: Stream, chunk: int = 40) -> None:
    """Deliver the messages as CDR payloads, ``chunk`` at a time: the live input path, without DDS.

    Each chunk is grouped by topic, as a drain of the node's subscriptions takes it (``EstimatorNode.ingest``).
    """
    from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415

    store = get_typestore(Stores.ROS2_JAZZY)
    for start in range(0, len(stream), chunk):
        batch: dict[str, list[tuple[bytes, int]]] = {}
        for topic, msg in stream[start : start + chunk]:
            batch.setdefault(topic, []).append((bytes(store.serialize_cdr(msg, msg.__msgtype__)), 0))
        node.ingest(batch)


def outcome(node: Any) -> Outcome:
    """Wait for the node's updates, then read what it would publish."""
    assert node.wait_idle(300.0)
    pipe = node.pipeline
    return Outcome(
        estimates=[(r.tool.mean.copy(), r.probe.mean.copy()) for r in pipe.results],
        reasons={**node.reasons, **pipe.rejected},
        received=dict(node.received),
        rejected=dict(node.rejected_inputs),
        warnings=len(node._warned),
    )


def run_stream(context: Any, stream: Stream, params: dict[str, Any] | None = None) -> Outcome:
    """A fresh node fed ``stream``; its outcome."""
    node = make_node(context, params)
    try:
        feed(node, stream)
        return outcome(node)
    finally:
        node.destroy_node()
