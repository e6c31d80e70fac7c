"""Tool presentations: the tool arm turns the tool so the probe reaches its far side (issue 13)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from multiscope_estimator.core.geometry.se3 import rot_y, se2_to_matrix
from panda_sim_bridge.core.actions import plan_action, plan_first_line_action, run_pokes
from panda_sim_bridge.core.config import SimConfig
from panda_sim_bridge.core.sim import PandaSim

# a line on the wrench's far side from the probe arm: onto the -x side of its head, pushing along +x (tool EE frame)
FAR_POINT = np.array([-0.007, 0.0, 0.08])
FAR_APPROACH = np.array([1.0, 0.0, 0.0])


@pytest.fixture
def sim() -> Iterator[PandaSim]:
    s = PandaSim(SimConfig(tool_pose=(0.003, -0.004, 0.1)), np.random.default_rng(2))
    s.settle(0.3)
    yield s
    s.close()


def test_the_turned_presentation_predicts_where_the_tool_goes(sim: PandaSim) -> None:
    home, turned = sim.tool_presentations()
    np.testing.assert_allclose(home, sim.config.arms[0].home)
    assert abs(abs(turned[6] - home[6]) - np.pi) < 1e-12 and np.array_equal(turned[:6], home[:6])
    predicted = sim.tool_pose_at(turned)
    action = plan_first_line_action(sim, FAR_POINT[None], FAR_APPROACH[None], turn_tool=True)
    assert action is not None and action.q_tool is not None and np.allclose(action.q_tool, turned)
    run_pokes(sim, [action])
    np.testing.assert_allclose(sim.tool_target, turned)
    np.testing.assert_allclose(sim.object_pose(0)[:3, 3], predicted[:3, 3], atol=2e-4)  # position control sags
    np.testing.assert_allclose(sim.object_pose(0)[:3, :3], predicted[:3, :3], atol=2e-3)
    # the contact is where the line meets the turned tool, on its far-side flank (outward normal along -x of the EE)
    poke = sim.pokes[-1]
    normal_ee = sim.ee_pose(0)[:3, :3].T @ poke.normal_w
    assert normal_ee[0] < -0.7


def test_a_far_side_line_is_unreachable_unless_the_tool_turns(sim: PandaSim) -> None:
    assert plan_first_line_action(sim, FAR_POINT[None], FAR_APPROACH[None], turn_tool=False) is None


def test_the_planner_pokes_both_sides_when_it_may_turn_the_tool(sim: PandaSim) -> None:
    rng = np.random.default_rng(3)
    turned = [plan_action(sim, rng).q_tool for _ in range(8)]
    kinds = {round(float(q[6]), 3) for q in turned if q is not None}
    assert len(kinds) == 2  # both presentations are used
    assert all(plan_action(sim, rng, turn_tool=False).q_tool is None for _ in range(3))


def test_a_line_that_misses_is_swept_across_its_approach_keeping_its_direction(sim: PandaSim) -> None:
    """A near-side line 3 cm above the wrench's head misses; swept down across its approach it touches the head's
    flank, pushed along the recommended direction (the flank's outward normal along +x of the EE)."""
    point, approach = np.array([0.007, 0.0, 0.11]), np.array([-1.0, 0.0, 0.0])
    assert plan_first_line_action(sim, point[None], approach[None]) is None
    assert plan_first_line_action(sim, point[None], approach[None], sweep_m=(0.01, 0.02, 0.03)) is None  # off
    action = plan_first_line_action(sim, point[None], approach[None], sweep_m=(0.01, 0.02, 0.03), sweep_first=1)
    assert action is not None
    run_pokes(sim, [action])
    normal_ee = sim.ee_pose(0)[:3, :3].T @ sim.pokes[-1].normal_w
    assert normal_ee[0] > 0.7


@pytest.fixture
def turned_probe_sim() -> Iterator[PandaSim]:
    s = PandaSim(SimConfig(tool_pose=(0.003, -0.004, 0.1), probe_pose=(0.002, -0.003, 0.3)), np.random.default_rng(2))
    s.settle(0.3)
    yield s
    s.close()


def test_a_recommended_lead_turns_the_point_of_the_tip_that_touches(turned_probe_sim: PandaSim) -> None:
    """A lead 30 deg from the probe's axis (probe EE frame; the probe held turned 17 deg): the planned probe touches
    the tool with its tip's point turned 30 deg, that point on the tool's contact and its outward normal against the
    tool's, so the push's line runs through the tip's centre 30 deg from the probe's axis. No lead: the tip's end."""
    sim = turned_probe_sim
    point, approach = np.array([0.007, 0.0, 0.08]), np.array([-1.0, 0.0, 0.0])  # onto the head's near flank
    turn = float(sim.in_hand[1][2])
    lead = rot_y(turn + np.deg2rad(30.0)) @ np.array([0.0, 0.0, 1.0])
    plain = plan_first_line_action(sim, point[None], approach[None])
    action = plan_first_line_action(sim, point[None], approach[None], lead_ee=lead)
    assert plain is not None and action is not None and action.probe_point is not None
    np.testing.assert_allclose(plain.probe_point, sim.probe_tip_obj)
    centre = sim.probe_tip_obj - np.array([0.0, 0.0, 1e-3])  # the built-in probe's 1 mm rounded tip
    offset = action.probe_point - centre
    assert abs(np.linalg.norm(offset) - 1e-3) < 1e-5 and offset[1] == 0.0
    assert abs(np.rad2deg(np.arctan2(offset[0], offset[2])) - 30.0) < 6.0  # the mesh's tip has 11.25 deg facets
    w_T_probe = sim.probe_ee_at(action.q_target) @ se2_to_matrix(sim.in_hand[1])
    w_T_tool = sim.tool_pose_at(sim.tool_target if action.q_tool is None else action.q_tool)
    touch_w = w_T_probe[:3, :3] @ action.probe_point + w_T_probe[:3, 3]
    contact_w = w_T_tool[:3, :3] @ action.point_obj + w_T_tool[:3, 3]
    assert np.linalg.norm(touch_w - contact_w) < 1e-3  # the IK's accuracy
    outward_w = w_T_probe[:3, :3] @ (offset / np.linalg.norm(offset))
    assert outward_w @ (w_T_tool[:3, :3] @ action.normal_obj) < np.cos(np.deg2rad(175.0))
