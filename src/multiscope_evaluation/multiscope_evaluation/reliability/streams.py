"""Input streams of a bag as (topic, message) in log order, and the faults injected into them.

Every fault returns a new stream and the number of messages it corrupted. "Copy" faults insert a corrupted copy
right after a genuine message (which the node accepts), so that a node that rejects every corrupted copy produces
estimates bit-identical to the clean stream's; the other faults change the stream itself.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader

from multiscope_bringup.bag import typestore
from multiscope_estimator.node.boundary import stamp_ns
from panda_sim_bridge.core.urdf import WRENCH_TOPIC

Stream = list[tuple[str, Any]]
ARMS = ("panda_1", "panda_2")
JS = {a: f"/{a}/joint_states" for a in ARMS}
W = {a: WRENCH_TOPIC.format(arm=a) for a in ARMS}


def load_stream(bag: Path) -> Stream:
    """The joint-state and wrench messages of both arms, in log order (rosbags message objects)."""
    wanted = set(JS.values()) | set(W.values())
    out: Stream = []
    with AnyReader([bag], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, _, raw in reader.messages(connections=conns):
            out.append((conn.topic, reader.deserialize(raw, conn.msgtype)))
    return out


def set_stamp(msg: Any, t_ns: int) -> Any:
    """A copy of ``msg`` stamped ``t_ns``."""
    out = copy.deepcopy(msg)
    out.header.stamp.sec, out.header.stamp.nanosec = t_ns // 1_000_000_000, t_ns % 1_000_000_000
    return out


def _with_copies(stream: Stream, topic: str, every: int, corrupt: Callable[[Any], Any]) -> tuple[Stream, int]:
    out: Stream = []
    seen = inserted = 0
    for t, msg in stream:
        out.append((t, msg))
        if t == topic:
            seen += 1
            if seen % every == 0:
                out.append((t, corrupt(copy.deepcopy(msg))))
                inserted += 1
    return out, inserted


def _wrench_value(field: str, axis: str, value: float) -> Callable[[Any], Any]:
    def corrupt(msg: Any) -> Any:
        setattr(getattr(msg.wrench, field), axis, value)
        return msg

    return corrupt


def _nan_joint(msg: Any) -> Any:
    msg.position = msg.position.copy()
    msg.position[3] = float("nan")
    return msg


def _drop_joint(msg: Any) -> Any:
    msg.name, msg.position = list(msg.name)[1:], msg.position[1:].copy()
    return msg


def _short_positions(msg: Any) -> Any:
    msg.position = msg.position[:-1].copy()
    return msg


def _frame(msg: Any) -> Any:
    msg.header.frame_id = "world"
    return msg


def _backwards(msg: Any) -> Any:
    return set_stamp(msg, stamp_ns(msg) - 500_000_000)  # under the 1 s that counts as a source restart


# kind -> (topic, corruption, the rejection reason the node must count)
COPY_FAULTS: dict[str, tuple[str, Callable[[Any], Any], str]] = {
    "NaN force in a wrench": (W["panda_1"], _wrench_value("force", "x", float("nan")), "wrench_force_not_finite"),
    "Inf torque in a wrench": (W["panda_2"], _wrench_value("torque", "y", float("inf")), "wrench_torque_not_finite"),
    "1,000 N spike": (W["panda_1"], _wrench_value("force", "z", 1000.0), "wrench_spike"),
    "wrench in an unexpected frame_id": (W["panda_2"], _frame, "wrench_frame_mismatch"),
    "NaN joint position": (JS["panda_1"], _nan_joint, "joint_state_not_finite"),
    "a joint name missing": (JS["panda_2"], _drop_joint, "joint_names_missing"),
    "fewer positions than names": (JS["panda_1"], _short_positions, "joint_state_malformed"),
    "repeated stamp (exact duplicate)": (W["panda_2"], lambda m: m, "w1_stamp_not_increasing"),
    "stamp 0.5 s backwards": (JS["panda_2"], _backwards, "js1_stamp_not_increasing"),
}


def inject_copies(stream: Stream, every: int = 97) -> tuple[Stream, dict[str, int]]:
    """Every copy fault at once, each on every ``every``-th message of its topic; returns counts per kind."""
    counts = {}
    for kind, (topic, corrupt, _) in COPY_FAULTS.items():
        stream, counts[kind] = _with_copies(stream, topic, every, corrupt)
    return stream, counts


def reorder_and_extend_joints(stream: Stream) -> Stream:
    """Every joint state with its joints reversed and an extra (unknown) joint appended: valid, must be accepted."""
    import numpy as np  # noqa: PLC0415

    out: Stream = []
    for t, msg in stream:
        if t in JS.values():
            m = copy.deepcopy(msg)
            m.name = [*reversed(list(msg.name)), "extra_joint"]
            m.position = np.concatenate([msg.position[::-1], [0.5]])
            m.velocity = np.concatenate([msg.velocity[::-1], [0.0]])
            m.effort = np.concatenate([msg.effort[::-1], [0.0]])
            out.append((t, m))
        else:
            out.append((t, msg))
    return out


def contact_intervals(bag: Path) -> list[tuple[int, int]]:
    """The simulator's own contact intervals (ns) of each poke, from the bag's ``/sim/poke`` (start, end)."""
    out = []
    with AnyReader([bag], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == "/sim/poke"]
        for conn, _, raw in reader.messages(connections=conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            out.append((_time(msg.start), _time(msg.end)))
    return out


def _time(t: Any) -> int:
    return int(t.sec) * 1_000_000_000 + int(t.nanosec)


def silence_arm(stream: Stream, arm: str, start_ns: int, duration_ns: int) -> Stream:
    """Drop every message of ``arm`` stamped in [start, start + duration)."""
    topics = {JS[arm], W[arm]}
    return [(t, m) for t, m in stream if not (t in topics and start_ns <= stamp_ns(m) < start_ns + duration_ns)]


def never_release(stream: Stream, during_ns: int, extra_s: float = 12.0) -> Stream:
    """The stream cut at ``during_ns`` (inside a contact), then its last messages repeated for ``extra_s``.

    Both arms hold still in contact and the force never goes away: the detector's ``max_contact_s`` must end it.
    """
    out = [(t, m) for t, m in stream if stamp_ns(m) < during_ns]
    last = {t: m for t, m in out}
    period = 10_000_000
    t_end = max(stamp_ns(m) for _, m in out)
    for k in range(1, int(extra_s * 1e9 / period)):
        for topic in (*JS.values(), *W.values()):
            out.append((topic, set_stamp(last[topic], t_end + k * period)))
    return out


def restart_clock(stream: Stream, cut_ns: int) -> Stream:
    """The stream up to ``cut_ns``, then the whole stream again from its first stamp (a simulator restart)."""
    return [(t, m) for t, m in stream if stamp_ns(m) < cut_ns] + list(stream)
