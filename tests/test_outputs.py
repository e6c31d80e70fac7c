"""The estimator's message builders (``node/outputs.py``) against hand-made inputs: signs, frames, stamps, order."""

from __future__ import annotations

import numpy as np

from multiscope_estimator.core.policy.ranked import Ranking
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.poke_detector import DetectedPoke
from multiscope_estimator.node.outputs import next_poke, poke_event


def _poke() -> DetectedPoke:
    wrench = np.array([[1.0, -2.0, 3.0, 0.1, -0.2, 0.3], [-4.0, 5.0, -6.0, -0.4, 0.5, -0.6]])
    cov = np.stack([np.arange(36.0).reshape(6, 6), 100.0 + np.arange(36.0).reshape(6, 6)])
    poke = Poke(np.stack([np.eye(4), np.eye(4)]), wrench, cov, stamp_ns=2_500_000_000)
    return DetectedPoke(poke, start_ns=1_250_000_000, end_ns=2_500_000_000, contact_samples=10, static_samples=50)


def test_poke_event_carries_the_drivers_sign_the_window_and_sigma_m_row_major() -> None:
    ev = poke_event(_poke(), 3, ("panda_left_EE", "panda_right_EE"))
    assert ev.index == 3 and (ev.tool_frame_id, ev.probe_frame_id) == ("panda_left_EE", "panda_right_EE")
    assert (ev.start.sec, ev.start.nanosec, ev.end.sec, ev.end.nanosec) == (1, 250_000_000, 2, 500_000_000)
    assert (ev.header.stamp.sec, ev.header.stamp.nanosec) == (2, 500_000_000)  # the measurement's stamp: the end
    # the core holds the environment's wrench on the object; the drivers (libfranka) publish its negative
    tool = [ev.tool_wrench.force.x, ev.tool_wrench.force.y, ev.tool_wrench.force.z, ev.tool_wrench.torque.x]
    assert tool == [-1.0, 2.0, -3.0, -0.1]
    assert ev.probe_wrench.torque.z == 0.6
    assert list(ev.tool_wrench_covariance)[:7] == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]  # row 0, then row 1
    assert ev.probe_wrench_covariance[35] == 135.0


def test_next_poke_is_the_rankings_first_line_and_keeps_the_whole_ranking() -> None:
    ranking = Ranking(
        points_ee=np.array([[0.1, 0.0, 0.2], [0.3, 0.0, 0.4]]),
        approaches_ee=np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0]]),
        information=np.array([2.5, 1.0]),
        hit_fraction=np.array([0.9, 0.6]),
        stop=False,
        reason="ignored: the caller's decision is published",
        score=np.array([3.0, 2.0]),
    )
    msg = next_poke(ranking, 7_000_000_001, "panda_left_EE", np.array([0.0, 0.0, 1.0]), (True, "settled"))
    assert msg.header.frame_id == "panda_left_EE" and (msg.header.stamp.sec, msg.header.stamp.nanosec) == (7, 1)
    assert (msg.point.x, msg.point.z, msg.approach.z) == (0.1, 0.2, -1.0)
    assert (msg.expected_information, msg.hit_fraction) == (2.5, 0.9)
    assert (msg.probe_lead.x, msg.probe_lead.z) == (0.0, 1.0)
    assert (msg.stop, msg.stop_reason) == (True, "settled")
    assert [p.x for p in msg.ranked_points] == [0.1, 0.3] and [a.x for a in msg.ranked_approaches] == [0.0, 1.0]
    assert list(msg.ranked_information) == [2.5, 1.0]


def test_an_empty_ranking_and_no_lead_leave_the_best_line_at_zero() -> None:
    none = np.zeros((0, 3))
    ranking = Ranking(none, none, np.zeros(0), np.zeros(0), True, "no candidate", np.zeros(0))
    msg = next_poke(ranking, 0, "panda_left_EE", None, (True, "no candidate poke faces the probe arm"))
    assert (msg.point.x, msg.approach.z, msg.expected_information, msg.probe_lead.z) == (0.0, 0.0, 0.0, 0.0)
    assert msg.stop and msg.stop_reason == "no candidate poke faces the probe arm" and not msg.ranked_points
