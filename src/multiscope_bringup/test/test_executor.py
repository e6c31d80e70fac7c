"""The poke executor's core: its IK against forward kinematics, its plans against the geometry they must meet."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from multiscope_bringup.executor.config import ExecutorConfig
from multiscope_bringup.executor.ik import solve_ik
from multiscope_bringup.executor.plan import CellView, PlanError, plan_poke
from multiscope_estimator.core.geometry.objects import load_object, tip_point
from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from panda_sim_bridge.core.config import SimConfig
from panda_sim_bridge.core.coupled import base_matrix
from panda_sim_bridge.core.urdf import ee_frame, prefixed_urdf

ARMS = SimConfig().arms
HOME = np.array(ARMS[1].home)
# a line onto the wrench's handle from the probe arm's side (tool EE frame): the estimate's surface at x = 8 mm
POINT = np.array([0.008, 0.0, 0.03])
APPROACH = np.array([-1.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def view() -> CellView:
    kin = [ArmKinematics(prefixed_urdf(a.name), ee_frame(a.name), base_matrix(a)) for a in ARMS]
    tool, probe = load_object("wrench"), load_object("probe")
    return CellView(
        kin[0], kin[1], tool, probe, np.zeros(3), np.array([0.002, 0.0, 0.1]), np.array(ARMS[0].home), HOME, HOME
    )


def test_ik_reaches_forward_kinematics_within_the_limits(view: CellView) -> None:
    kin = view.probe_kin
    lower, upper = kin.limits
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = HOME + rng.uniform(-0.4, 0.4, 7)
        q = np.clip(q, lower + 0.05, upper - 0.05)
        target = kin.fk(q)
        sol, pos_err, rot_err = solve_ik(kin, target, q + rng.uniform(-0.05, 0.05, 7))
        assert pos_err < 1e-7 and rot_err < 1e-6
        assert np.all(sol >= lower) and np.all(sol <= upper)
    far = kin.fk(HOME)
    far[:3, 3] += [3.0, 0.0, 0.0]  # 3 m out of reach
    assert solve_ik(kin, far, HOME)[1] > 1.0


def test_the_plan_puts_the_estimated_probe_on_the_line(view: CellView) -> None:
    """At the expected contact the estimated probe's tip is on the estimated surface point; the line is straight
    along the approach in the world, its waypoints evenly spaced, every one within the joint limits."""
    cfg = ExecutorConfig()
    plan = plan_poke(POINT[None], APPROACH[None], None, view, cfg)
    assert plan.rank == 0 and not plan.turned and not plan.lead
    w_T_tee = view.tool_kin.fk(plan.q_tool)
    surface_w = w_T_tee[:3, :3] @ POINT + w_T_tee[:3, 3]
    np.testing.assert_allclose(plan.direction_w, w_T_tee[:3, :3] @ APPROACH, atol=1e-12)
    tip = tip_point(view.probe.mesh)
    ee_T_probe = se2_to_matrix(view.probe_pose)

    def tip_w(q: np.ndarray) -> np.ndarray:
        w_T = view.probe_kin.fk(q) @ ee_T_probe
        return w_T[:3, :3] @ tip + w_T[:3, 3]

    np.testing.assert_allclose(tip_w(plan.q_at(plan.expected_s)), surface_w, atol=2e-4)
    np.testing.assert_allclose(tip_w(plan.line_q[0]), surface_w - cfg.standoff_m * plan.direction_w, atol=2e-4)
    for q, s in zip(plan.line_q, plan.line_s, strict=True):
        np.testing.assert_allclose(tip_w(q), plan.start_w + s * plan.direction_w, atol=1.2e-4)
        # the probe's axis (its +z) along the push
        np.testing.assert_allclose((view.probe_kin.fk(q) @ ee_T_probe)[:3, 2], plan.direction_w, atol=1e-3)
    lower, upper = view.probe_kin.limits
    assert np.all(plan.line_q >= lower) and np.all(plan.line_q <= upper)
    assert plan.line_s[-1] == pytest.approx(cfg.standoff_m + cfg.travel_m)


def test_a_line_on_the_far_side_turns_the_tool(view: CellView) -> None:
    """A push along +x of the tool EE frame comes from the tool arm's side: planned with the wrist turned."""
    plan = plan_poke(np.array([[-0.008, 0.0, 0.03]]), np.array([[1.0, 0.0, 0.0]]), None, view, ExecutorConfig())
    assert plan.turned
    assert abs(abs(plan.q_tool[6] - view.q_tool[6]) - np.pi) < 1e-12


def test_refusals_say_why(view: CellView) -> None:
    boxed = ExecutorConfig(workspace_min=(-0.5, -0.8, 1.0), workspace_max=(1.5, 0.8, 1.3))  # above every pose
    with pytest.raises(PlanError, match="outside the workspace box"):
        plan_poke(POINT[None], APPROACH[None], None, view, boxed)
    # the estimated tool right where the probe would start: a standoff inside it
    inside = dataclasses.replace(view, tool_pose=np.array([0.0, 0.0, 0.0]))
    with pytest.raises(PlanError, match="standoff"):
        plan_poke(
            np.array([[0.008 - 0.03, 0.0, 0.03]]),
            APPROACH[None],
            None,
            inside,
            ExecutorConfig(standoff_m=0.005, min_standoff_m=0.005),
        )
    with pytest.raises(ValueError, match="force_limit_n"):
        ExecutorConfig(force_threshold_n=5.0, force_limit_n=4.0)
