"""A 1 kHz two-arm publisher for the load benchmark: the wrench fixture's motion and pokes, looped and restamped.

Publishes ``/<arm>/joint_states`` and the external-wrench topic of both arms (best effort, KEEP_LAST 100, like the
Franka state broadcaster) at ``rate_hz`` with a deadline loop (an rclpy timer cannot hold 1 kHz, see
RCLPY_LOAD.md); each 100 Hz fixture sample is held for ``rate_hz / 100`` ticks. Stamps are wall time. Writes the
counts it published to ``--counts`` (JSON) when done.

Run: ``python3 -m multiscope_evaluation.reliability.load_publisher --duration 60 --counts sent.json``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from multiscope_estimator.node.boundary import stamp_ns, to_time
from multiscope_evaluation.reliability.streams import ARMS, JS, W, load_stream

BAG = Path(__file__).resolve().parents[4] / "bags" / "wrench_5pokes"
# a tick this late (s) is counted: the loop then publishes back to back until it is on schedule again, a burst that
# a subscriber's queue (KEEP_LAST) must hold; a stall of the whole machine shows here first
LATE_S = 0.01


def _tables(bag: Path) -> tuple[list[list[str]], np.ndarray, np.ndarray, list[str]]:
    """Names per arm, joint positions (ticks, 2, n), wrenches (ticks, 2, 6), frames: one row per fixture stamp."""
    by_stamp: dict[int, dict[str, object]] = {}
    names: list[list[str]] = [[], []]
    frames = ["", ""]
    for topic, msg in load_stream(bag):
        row = by_stamp.setdefault(stamp_ns(msg), {})
        row[topic] = msg
    q_rows, w_rows = [], []
    for t in sorted(by_stamp):
        row = by_stamp[t]
        if len(row) < 4:
            continue
        q_rows.append([np.asarray(row[JS[a]].position, dtype=np.float64) for a in ARMS])  # type: ignore[attr-defined]
        ws = []
        for i, a in enumerate(ARMS):
            m = row[W[a]]
            f, tq = m.wrench.force, m.wrench.torque  # type: ignore[attr-defined]
            ws.append([f.x, f.y, f.z, tq.x, tq.y, tq.z])
            frames[i] = m.header.frame_id  # type: ignore[attr-defined]
            names[i] = list(row[JS[a]].name)  # type: ignore[attr-defined]
        w_rows.append(ws)
    return names, np.array(q_rows), np.array(w_rows), frames


def main() -> None:
    """Publish until ``--duration`` has passed; write the counts."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--rate-hz", type=float, default=1000.0)
    parser.add_argument("--counts", type=Path, required=True)
    parser.add_argument("--start-delay", type=float, default=2.0, help="discovery time before the first sample")
    parser.add_argument("--settle", type=float, default=1.0, help="after every subscriber matched, before the first")
    parser.add_argument(
        "--subscribers", type=int, default=2, help="start once every topic has this many (the estimator, the recorder)"
    )
    args = parser.parse_args()
    import rclpy  # noqa: PLC0415
    from geometry_msgs.msg import WrenchStamped  # noqa: PLC0415
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415

    names, q, w, frames = _tables(BAG)
    hold = max(1, round(args.rate_hz / 100.0))
    rclpy.init()
    node = rclpy.create_node("load_publisher")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
    pubs_js = [node.create_publisher(JointState, JS[a], qos) for a in ARMS]
    pubs_w = [node.create_publisher(WrenchStamped, W[a], qos) for a in ARMS]
    time.sleep(args.start_delay)
    # a fixed delay alone was not enough: on a cold first run the recorder discovered the topics 0.7 s after the
    # first sample (a loss at the start, counted against the recorder); wait for every subscriber (at most 30 s)
    deadline = time.monotonic() + 30.0
    pubs = (*pubs_js, *pubs_w)
    while time.monotonic() < deadline and min(p.get_subscription_count() for p in pubs) < args.subscribers:
        time.sleep(0.05)
    # the count is the writer's side of the match; a best-effort reader drops samples of a writer it has not matched
    # yet itself. At 44197c8 one run of three lost 139-141 messages on each of the estimator's four topics alike
    # (the recorder none), as a start-up race would; the estimator's longest pause between input drains, logged
    # since, tells such a loss from a queue overflow (a pause beyond input_queue_depth / rate)
    time.sleep(args.settle)
    period = 1.0 / args.rate_hz
    n = int(args.duration * args.rate_hz)
    counts = {t: 0 for t in (*JS.values(), *W.values())}
    t0 = time.monotonic()
    stamp0 = time.time_ns()
    zeros = [0.0] * len(names[0])
    max_late, late_ticks = 0.0, 0  # how far behind its schedule the loop fell (it catches up in a burst)
    for k in range(n):
        target = t0 + k * period
        delay = target - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        elif -delay > LATE_S:
            late_ticks += 1
            max_late = max(max_late, -delay)
        tick = (k // hold) % len(q)
        t_ns = stamp0 + int(k * period * 1e9)
        for i, arm in enumerate(ARMS):
            js = JointState()
            js.header.stamp = to_time(t_ns)
            js.name = names[i]
            js.position = q[tick, i].tolist()
            js.velocity = zeros
            js.effort = zeros
            pubs_js[i].publish(js)
            ws = WrenchStamped()
            ws.header.stamp = js.header.stamp
            ws.header.frame_id = frames[i]
            f, tq = ws.wrench.force, ws.wrench.torque
            f.x, f.y, f.z, tq.x, tq.y, tq.z = (float(v) for v in w[tick, i])
            pubs_w[i].publish(ws)
            counts[JS[arm]] += 1
            counts[W[arm]] += 1
    wall = time.monotonic() - t0
    doc = {"sent": counts, "wall_s": wall, "rate_hz": args.rate_hz, "max_late_s": max_late, "late_ticks": late_ticks}
    args.counts.write_text(json.dumps(doc), encoding="utf-8")
    time.sleep(1.0)  # let the last samples drain before the subscribers are stopped
    node.destroy_node()
    rclpy.utilities.try_shutdown()


if __name__ == "__main__":
    main()
