"""PandaSim: the F/T chain against statics, FK against pybullet, ground truth, reproducibility, validation."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from panda_sim_bridge.core.actions import plan_actions, run_pokes
from panda_sim_bridge.core.config import SimConfig
from panda_sim_bridge.core.records import ArmSample
from panda_sim_bridge.core.sim import PandaSim
from panda_sim_bridge.core.urdf import ee_frame, joint_names, prefixed_urdf

Log = list[tuple[int, list[ArmSample]]]


@pytest.fixture(scope="module")
def poked() -> Iterator[tuple[PandaSim, Log]]:
    sim = PandaSim(SimConfig(tool_pose=(0.004, -0.006, 0.08)), np.random.default_rng(3))
    sim.settle(0.5)
    actions = plan_actions(sim, 3, np.random.default_rng(4))
    log: Log = []
    run_pokes(sim, actions, lambda s: log.append((s.time_ns, [s.sample(0), s.sample(1)])))
    yield sim, log
    sim.close()


def test_zeroed_wrench_matches_statics(poked: tuple[PandaSim, Log]) -> None:
    sim, log = poked
    assert len(sim.pokes) == 3
    for p in sim.pokes:
        pre = [s for t, s in log if p.contact_start_ns - 400_000_000 < t < p.contact_start_ns]
        con = [s for t, s in log if p.contact_start_ns + 20_000_000 < t < p.contact_end_ns]
        for arm in (0, 1):
            zeroed = np.mean([s[arm].wrench_franka for s in con], 0) - np.mean([s[arm].wrench_franka for s in pre], 0)
            w_T_ee = con[-1][arm].w_T_ee
            r = np.linalg.solve(w_T_ee, np.append(p.point_w, 1.0))[:3]
            f_ext = w_T_ee[:3, :3].T @ (-sim.config.force * p.normal_w * (1 if arm == 0 else -1))
            expected = -np.concatenate([f_ext, np.cross(r, f_ext)])  # libfranka: robot on environment positive
            np.testing.assert_allclose(zeroed[:3], expected[:3], atol=0.02)
            np.testing.assert_allclose(zeroed[3:], expected[3:], atol=0.002)


def test_probe_tip_reaches_the_contact_point(poked: tuple[PandaSim, Log]) -> None:
    sim, log = poked
    for p in sim.pokes:
        con = [s for t, s in log if p.contact_start_ns < t < p.contact_end_ns]
        w_T_probe = con[-1][1].w_T_ee @ se2_to_matrix(np.array(sim.config.probe_pose))
        tip = w_T_probe[:3, :3] @ PROBE_TIP_OBJ + w_T_probe[:3, 3]
        assert np.linalg.norm(tip - p.point_w) < 5e-4


def test_weight_is_in_the_signal(poked: tuple[PandaSim, Log]) -> None:
    sim, _ = poked
    w = sim.true_wrench_franka(0)
    world_force = sim.ee_pose(0)[:3, :3] @ w[:3]
    # the robot holds the object up: robot-on-environment force points up with the object's weight
    np.testing.assert_allclose(world_force, [0, 0, sim.config.object_mass * 9.81], atol=0.01)


def test_fk_from_joint_states_reproduces_pybullet(poked: tuple[PandaSim, Log]) -> None:
    sim, _ = poked
    for i, arm in enumerate(sim.config.arms):
        kin = ArmKinematics(prefixed_urdf(arm.name), ee_frame(arm.name), sim.world_T_base(i))
        assert kin.joint_names == joint_names(arm.name)[:7]  # the fingers cannot move the EE: not in its chain
        got = kin.fk(sim.sample(i).position[:7])
        np.testing.assert_allclose(got, sim.ee_pose(i), atol=1e-6)


def test_ground_truth_is_the_configured_in_hand_pose(poked: tuple[PandaSim, Log]) -> None:
    sim, _ = poked
    ee_T_obj = np.linalg.inv(sim.ee_pose(0)) @ sim.object_pose(0)
    x, z, th = sim.config.tool_pose
    np.testing.assert_allclose(ee_T_obj[[0, 2], 3], [x, z], atol=2e-5)
    np.testing.assert_allclose(np.arctan2(ee_T_obj[0, 2], ee_T_obj[0, 0]), th, atol=1e-3)
    assert abs(ee_T_obj[1, 3]) < 2e-5


def test_seeded_run_is_reproducible() -> None:
    runs = []
    for _ in range(2):
        sim = PandaSim(SimConfig(), np.random.default_rng(7))
        sim.settle(0.2)
        actions = plan_actions(sim, 1, np.random.default_rng(8))
        samples: list[np.ndarray] = []
        run_pokes(sim, actions, lambda s, out=samples: out.append(s.sample(1).wrench_franka))
        runs.append(np.array(samples))
        sim.close()
    assert np.array_equal(runs[0], runs[1])


def test_rates_are_checked() -> None:
    with pytest.raises(ValueError, match="not a divisor"):
        SimConfig(physics_rate=1000, control_rate=300)


def test_named_action_pokes_the_given_point() -> None:
    from panda_sim_bridge.core.actions import ActionError, plan_named_action  # noqa: PLC0415

    sim = PandaSim(SimConfig(), np.random.default_rng(5))
    sim.settle(0.3)
    # on the head's arc, 37 deg from the tool axis towards the probe arm
    normal = np.array([0.6, 0.0, 0.8])
    point = np.array([0.0, 0.0, 0.075]) + 0.015 * normal
    action = plan_named_action(sim, point, normal)
    run_pokes(sim, [action])
    w_T_tool = sim.object_pose(0)
    np.testing.assert_allclose(sim.pokes[0].point_w, w_T_tool[:3, :3] @ point + w_T_tool[:3, 3], atol=1e-9)
    with pytest.raises(ActionError, match="unreachable"):
        plan_named_action(sim, np.array([-0.007, 0.0, 0.04]), np.array([-1.0, 0.0, 0.0]))  # faces away from the probe
    sim.close()


def test_flank_pokes_touch_with_the_flank_and_do_not_pierce_the_tool() -> None:
    sim = PandaSim(SimConfig(tool="pawl"), np.random.default_rng(5))
    try:
        sim.settle(0.2)
        actions = plan_actions(sim, 2, np.random.default_rng(6), flank_every=2)
        tip, flank = actions
        np.testing.assert_allclose(tip.probe_point, PROBE_TIP_OBJ, atol=1e-12)
        assert flank.probe_point is not None and flank.probe_point[2] < PROBE_TIP_OBJ[2] - 5e-3
        w_T_tool = sim.object_pose(0)
        point_w = w_T_tool[:3, :3] @ flank.point_obj + w_T_tool[:3, 3]
        pts, nrm = sim.probe_flank(50)
        k = int(np.argmin(np.linalg.norm(pts - flank.probe_point, axis=1)))
        for roll in (0.0, 1.0):
            target = sim.probe_target(flank.point_obj, flank.normal_obj, roll, (pts[k], nrm[k]))
            w_T_probe = target @ se2_to_matrix(np.array(sim.config.probe_pose))
            np.testing.assert_allclose(w_T_probe[:3, :3] @ pts[k] + w_T_probe[:3, 3], point_w, atol=1e-9)
            # the probe's outward normal at the contact opposes the tool's
            assert (w_T_probe[:3, :3] @ nrm[k]) @ (w_T_tool[:3, :3] @ flank.normal_obj) == pytest.approx(-1.0)
        # a pose that buries the probe 1 cm into the tool is refused by the planner's check
        deep = sim.probe_target(flank.point_obj - 0.01 * flank.normal_obj, flank.normal_obj, 0.0)
        assert sim.probe_penetration(deep, flank.point_obj) > 5e-4
    finally:
        sim.close()
