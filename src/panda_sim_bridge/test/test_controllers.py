"""sim_node's trajectory controllers (``controllers: true``): FollowJointTrajectory as a JointTrajectoryController
answers it (reject, follow, cancel and hold), and the probe's touch along a commanded path (``core.touch``)."""

from __future__ import annotations

import os
import threading
import time
from typing import Any

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Duration
from rclpy.action import ActionClient
from rclpy.executors import MultiThreadedExecutor
from rclpy.parameter import Parameter
from trajectory_msgs.msg import JointTrajectoryPoint

from control_msgs.action import FollowJointTrajectory
from panda_sim_bridge.core.touch import Touch, touch_force
from panda_sim_bridge.core.trajectory_follow import INVALID_JOINTS, GoalRejectedError, accept, check
from panda_sim_bridge.sim_node import SimNode

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
JOINTS = [f"panda_2_joint{i}" for i in range(1, 8)]
HOME = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])


def test_goals_follow_the_controller_rules() -> None:
    """Joints in any order, times strictly increasing, linear between points from the hold position."""
    with pytest.raises(GoalRejectedError) as err:
        accept(JOINTS, JOINTS[:6], [1.0], [[0.0] * 6], HOME, 0.0)
    assert err.value.code == INVALID_JOINTS
    with pytest.raises(GoalRejectedError):
        accept(JOINTS, JOINTS, [1.0, 1.0], [list(HOME), list(HOME)], HOME, 0.0)
    target = HOME + 0.2
    reordered = accept(JOINTS, JOINTS[::-1], [2.0], [list(target[::-1])], HOME, 10.0)
    np.testing.assert_allclose(reordered.desired(11.0), HOME + 0.1)  # half way, in the controller's order
    np.testing.assert_allclose(reordered.desired(20.0), target)
    assert check(reordered, 11.0, HOME + 0.1) is None  # running
    done = check(reordered, 12.1, target)
    assert done is not None and done.code == 0
    strict = accept(JOINTS, JOINTS, [2.0], [list(target)], HOME, 0.0, ({}, {"panda_2_joint1": 0.01}, 0.1))
    late = check(strict, 2.2, target - 0.05)
    assert late is not None and late.code == -5  # GOAL_TOLERANCE_VIOLATED


class _Fake:
    """Two objects at the EE origins, the tool's surface facing +z at z = 0 (its outward normal)."""

    def __init__(self, probe_z: float) -> None:
        self.z = probe_z
        self.meshes: list[Any] = []
        self.in_hand = [np.zeros(3), np.zeros(3)]

    @property
    def probe_contact_points(self) -> np.ndarray:
        return np.zeros((1, 3))

    def probe_ee_at(self, q_probe: np.ndarray) -> np.ndarray:
        return np.eye(4)

    def ee_pose(self, i: int) -> np.ndarray:
        pose = np.eye(4)
        pose[2, 3] = self.z if i == 1 else 0.0
        return pose


def test_the_touch_pushes_in_proportion_to_how_far_the_probe_is_past_the_surface() -> None:
    touch = Touch(np.zeros(3), np.array([0.0, 0.0, 1.0]), np.zeros(3), np.array([0.0, 0.0, -1.0]))
    assert touch_force(touch, _Fake(0.001), mu=0.0) is None  # 1 mm above: no contact
    assert touch_force(touch, _Fake(-0.02), mu=0.0) is None  # 2 cm past the surface: not this touch
    hit = touch_force(touch, _Fake(-0.0005), mu=0.0, stiffness=4000.0)
    assert hit is not None
    np.testing.assert_allclose(hit[1], [0.0, 0.0, -2.0], atol=1e-12)  # 0.5 mm in at 4000 N/m, into the tool
    slanted = Touch(np.zeros(3), np.array([0.0, 0.0, 1.0]), np.zeros(3), np.array([0.6, 0.0, -0.8]))
    slide = touch_force(slanted, _Fake(-0.0005), mu=0.3, stiffness=4000.0)
    assert slide is not None
    f = slide[1]
    assert f[2] == pytest.approx(-2.0) and f[0] == pytest.approx(0.6)  # on the cone's edge: tangential mu x normal


@pytest.fixture
def cell(context: Any) -> Any:
    node = SimNode(
        context=context,
        parameter_overrides=[
            Parameter("actions", value=0),
            Parameter("controllers", value=True),
            Parameter("real_time_factor", value=2.0),
        ],
    )
    client_node = rclpy.create_node("client", context=context)
    executor = MultiThreadedExecutor(num_threads=4, context=context)
    executor.add_node(node)
    executor.add_node(client_node)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    client = ActionClient(client_node, FollowJointTrajectory, "/panda_2/fr3_arm_controller/follow_joint_trajectory")
    assert client.wait_for_server(timeout_sec=10.0)
    yield node, client
    executor.shutdown()
    node.destroy_node()
    client_node.destroy_node()


def _goal(names: list[str], q: np.ndarray, seconds: float) -> Any:
    goal = FollowJointTrajectory.Goal()
    goal.trajectory.joint_names = names
    point = JointTrajectoryPoint()
    point.positions = [float(v) for v in q]
    point.time_from_start = Duration(sec=int(seconds), nanosec=int((seconds % 1) * 1e9))
    goal.trajectory.points = [point]
    return goal


def _wait(future: Any, timeout: float = 20.0) -> Any:
    end = time.monotonic() + timeout
    while not future.done() and time.monotonic() < end:
        time.sleep(0.01)
    assert future.done(), "no answer from the controller"
    return future.result()


@pytest.mark.ros
def test_the_controller_rejects_follows_and_holds_on_cancel(cell: Any) -> None:
    node, client = cell
    wrong = _wait(client.send_goal_async(_goal(["joint_a"] * 7, HOME, 1.0)))
    assert not wrong.accepted
    target = HOME + np.r_[0.1, np.zeros(6)]
    handle = _wait(client.send_goal_async(_goal(JOINTS, target, 1.0)))
    assert handle.accepted
    result = _wait(handle.get_result_async())
    assert result.result.error_code == 0, result.result.error_string
    np.testing.assert_allclose(node.sim.joint_positions(1), target, atol=2e-3)
    far = target + np.r_[0.4, np.zeros(6)]
    handle = _wait(client.send_goal_async(_goal(JOINTS, far, 4.0)))
    end = time.monotonic() + 10.0
    while node.sim.joint_positions(1)[0] < target[0] + 0.05 and time.monotonic() < end:
        time.sleep(0.01)
    _wait(handle.cancel_goal_async())
    cancelled = _wait(handle.get_result_async())
    assert cancelled.status == 5  # GoalStatus.STATUS_CANCELED
    held = node.sim.joint_positions(1)
    time.sleep(0.5)
    np.testing.assert_allclose(node.sim.joint_positions(1), held, atol=2e-3)  # it holds where it was
    assert target[0] + 0.02 < held[0] < far[0] - 0.1  # stopped on its way
