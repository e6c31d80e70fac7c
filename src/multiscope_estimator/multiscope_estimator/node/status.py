"""The estimator's health as messages: ``EstimatorStatus`` and its ``/diagnostics`` view, from the node's counters.

``/diagnostics`` carries one status for the estimation and one per input topic: its rate over the last second, the
stamp of its last message, and WARN naming the topic while nothing arrived for ``stale_s`` (or never, once the node
is active); it clears when the input recovers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.node.visual import diagnostics
from multiscope_msgs.msg import EstimatorStatus

STATE_NAMES = {
    EstimatorStatus.STATE_UNCONFIGURED: "unconfigured",
    EstimatorStatus.STATE_WAITING: "waiting for a poke",
    EstimatorStatus.STATE_IN_CONTACT: "in contact",
    EstimatorStatus.STATE_UPDATING: "updating",
    EstimatorStatus.STATE_ERROR: "error",
}


def status_messages(
    stamp: Any,
    name: str,
    arms: Sequence[str],
    state: int,
    results: Sequence[ActionResult],
    last_duration_s: float,
    received: dict[str, int],
    rejected: dict[str, int],
    reasons: dict[str, int],
    last_error: str,
) -> tuple[EstimatorStatus, DiagnosticArray]:
    """The status and its diagnostics: pokes processed, the last update, input counters, the last polish.

    ``received`` / ``rejected``: per input, messages received and rejected; ``reasons``: rejections per reason (the
    node's and the pipeline's together); ``last_error`` is reported only in the error state.
    """
    st = EstimatorStatus()
    st.header.stamp = stamp
    st.state = state
    st.pokes_processed = len(results)
    st.last_update_duration_s = float(last_duration_s)
    st.memory_dropped = [bool(r.memory_dropped) for r in results]
    keys = sorted(set(received) | set(rejected))
    st.input_names = keys
    st.received = [received.get(k, 0) for k in keys]
    st.rejected = [rejected.get(k, 0) for k in keys]
    st.rejection_reasons = sorted(reasons)
    st.rejection_counts = [reasons[r] for r in st.rejection_reasons]
    values: dict[str, Any] = {"pokes processed": st.pokes_processed, "last update (s)": f"{last_duration_s:.3f}"}
    values.update({f"received {k}": n for k, n in zip(keys, st.received, strict=True)})
    values.update({f"rejected: {r}": reasons[r] for r in st.rejection_reasons})
    polish = results[-1].refinement if results else {}
    if "pokes" in polish:  # the last polish: is the published pose it, how well it explains the pokes
        values["polish applied"] = polish["applied"] == 1.0
        values["polish cost per poke"] = f"{polish['cost'] / max(polish['pokes'], 1.0):.2f}"
        values["wrench offset read (share of |F|, |T|)"] = f"{polish.get('wrench_offset_rel', 0.0):.3f}"
        values["polish cost per poke the offset explains"] = (
            f"{polish.get('noise_cost', 0.0) / max(polish['pokes'], 1.0):.2f}"
        )
    error = last_error if state == EstimatorStatus.STATE_ERROR else ""
    diag = diagnostics(
        stamp,
        f"{name}: estimation",
        STATE_NAMES.get(state, "unknown"),
        error,
        values,
        sum(reasons.values()),
        "/".join(arms),
    )
    return st, diag


@dataclass(frozen=True)
class InputHealth:
    """What the node knows of one input at a status tick (times monotonic, s; stamps ns)."""

    topic: str
    received: int  # messages so far
    rate_hz: float  # messages per second, over the node's last rate window
    age_s: float | None  # since its last message; None: none yet
    active_s: float | None  # since the node was activated; None: inactive
    last_stamp_ns: int | None


def input_status(key: str, health: InputHealth, stale_s: float, hardware_id: str) -> DiagnosticStatus:
    """One input's DiagnosticStatus: OK with its rate, WARN naming the topic while it is silent past ``stale_s``."""
    st = DiagnosticStatus()
    st.name, st.hardware_id = f"multiscope_estimator: input {health.topic}", hardware_id
    rate = health.rate_hz
    silent = health.age_s if health.age_s is not None else health.active_s
    if health.active_s is not None and silent is not None and silent > stale_s:
        st.level = DiagnosticStatus.WARN
        st.message = (
            f"no message on {health.topic} for {silent:.1f} s"
            if health.age_s is not None
            else f"no message on {health.topic} since activation {silent:.1f} s ago"
        )
    else:
        st.level, st.message = DiagnosticStatus.OK, f"{rate:.0f} Hz"
    stamp = "-" if health.last_stamp_ns is None else f"{health.last_stamp_ns / 1e9:.3f}"
    age = "-" if health.age_s is None else f"{health.age_s:.2f}"
    st.values = [
        KeyValue(key="input", value=key),
        KeyValue(key="rate (Hz)", value=f"{rate:.1f}"),
        KeyValue(key="received", value=str(health.received)),
        KeyValue(key="last stamp (s)", value=stamp),
        KeyValue(key="since last message (s)", value=age),
    ]
    return st
