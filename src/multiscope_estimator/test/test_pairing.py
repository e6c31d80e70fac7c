"""Stream pairing: nearest partners within tolerance, order independence, counted rejections."""

from __future__ import annotations

import numpy as np

from multiscope_estimator.core.sensing.pairing import StreamPairer


def feed(order: list[tuple[str, int]]) -> tuple[list[tuple[int, float]], dict[str, int]]:
    p = StreamPairer(tolerance_ns=3_000_000)
    out = []
    for stream, t in order:
        out += p.add(stream, t, np.array([t / 1e6]))
    return [(s.stamp_ns, float(s.wrench_franka[1][0])) for s in out], p.rejected


def test_nearest_partner_and_order_independence() -> None:
    events = []
    for k in range(30):
        t = k * 10_000_000
        events += [("js0", t + 1_000_000), ("js1", t - 1_000_000), ("w1", t + 2_000_000), ("w0", t)]
    a, rej_a = feed(events)
    b, rej_b = feed(sorted(events, key=lambda e: (e[1], e[0])))
    assert a == b
    assert not rej_a
    assert not rej_b
    assert a[5] == (50_000_000, 52.0)  # the probe wrench 2 ms later is the nearest partner


def test_partner_outside_tolerance_and_backwards_stamps_are_counted() -> None:
    events = []
    for k in range(30):
        t = k * 10_000_000
        events += [("js0", t), ("js1", t), ("w1", t + (6_000_000 if k == 10 else 0)), ("w0", t)]
    events.append(("js0", 5))  # a stamp going backwards
    out, rejected = feed(events)
    assert len(out) == 29
    assert rejected == {"no_partner_within_tolerance": 1, "js0_stamp_not_increasing": 1}
