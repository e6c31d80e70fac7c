"""Each simulated arm's ``fr3_arm_controller`` as franka_ros2 serves it: a ``FollowJointTrajectory`` action server.

``/<arm>/<controller>/follow_joint_trajectory`` (control_msgs/action/FollowJointTrajectory; ``<controller>`` the
``controller_name`` parameter, franka_ros2's ``fr3_arm_controller`` by default) with the JointTrajectoryController's
semantics a client relies on (``core.trajectory_follow``): a goal naming other joints or with bad times is
rejected, a new goal replaces the running one (the old one aborts), a cancel holds the arm where it is commanded,
path and goal tolerances abort with their codes, the result's ``error_code`` and ``error_string`` say why. Feedback
(desired, actual, error) at ``FEEDBACK_HZ``. The simulation thread calls ``step`` before each control step: the
desired positions of the running goals become the arms' targets, and the contact force comes from where the probe
meets the tool along its goal's path (``core.touch``). The tool stays where its arm holds it while the probe moves.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from rclpy.action.server import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node

from control_msgs.action import FollowJointTrajectory
from multiscope_estimator.node.boundary import to_time
from panda_sim_bridge.core.sim import PandaSim
from panda_sim_bridge.core.touch import Touch, touch_force, touch_on_path
from panda_sim_bridge.core.trajectory_follow import ActiveTrajectory, GoalRejectedError, Outcome, accept, check

FEEDBACK_HZ = 20.0
ARM_JOINTS = 7


@dataclass
class _Arm:
    joints: list[str]
    hold: np.ndarray
    active: ActiveTrajectory | None = None
    goal_id: bytes = b""
    pending: tuple[bytes, ActiveTrajectory] | None = None  # accepted, installed at the simulation's next step
    actual: np.ndarray | None = None  # the joints as the last step of a running goal left them (for feedback)
    outcome: dict[bytes, Outcome] = field(default_factory=dict)


def _duration_s(d: Any) -> float:
    return float(d.sec) + 1e-9 * float(d.nanosec)


class ArmControllers:
    """Both arms' trajectory controllers over one ``PandaSim``; ``step`` is called from the simulation thread."""

    def __init__(
        self, node: Node, sim: PandaSim, arms: list[str], joint_names: list[list[str]], name: str, stiffness: float
    ) -> None:
        self.sim, self.stiffness = sim, stiffness
        self.lock = threading.Lock()
        self.arms = [_Arm(names[:ARM_JOINTS], np.asarray(sim.config.arms[i].home, dtype=np.float64).copy())
                     for i, names in enumerate(joint_names)]  # fmt: skip
        self.touch: Touch | None = None
        group = ReentrantCallbackGroup()
        self.servers = [
            ActionServer(
                node,
                FollowJointTrajectory,
                f"/{arm}/{name}/follow_joint_trajectory",
                execute_callback=lambda gh, i=i: self._execute(i, gh),
                goal_callback=lambda goal, i=i: self._on_goal(i, goal),
                cancel_callback=lambda _gh: CancelResponse.ACCEPT,
                callback_group=group,
            )
            for i, arm in enumerate(arms)
        ]
        self.logger = node.get_logger()

    # ------------------------------------------------------------------ goals (executor threads)
    def _trajectory(self, i: int, goal: Any) -> ActiveTrajectory:
        traj = goal.trajectory
        tol = (
            {t.name: t.position for t in goal.path_tolerance},
            {t.name: t.position for t in goal.goal_tolerance},
            _duration_s(goal.goal_time_tolerance),
        )
        with self.lock:
            return accept(
                self.arms[i].joints,
                list(traj.joint_names),
                [_duration_s(p.time_from_start) for p in traj.points],
                [list(p.positions) for p in traj.points],
                self.arms[i].hold,
                self.sim.time_ns * 1e-9,
                tol,
            )

    def _on_goal(self, i: int, goal: Any) -> GoalResponse:
        try:
            self._trajectory(i, goal)
        except GoalRejectedError as err:
            self.logger.warning(f"{self.arms[i].joints[0].rsplit('_', 1)[0]}: goal rejected: {err}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _execute(self, i: int, gh: Any) -> Any:
        result = FollowJointTrajectory.Result()
        traj = self._trajectory(i, gh.request)  # accepted by _on_goal: the same checks pass (start and hold: install)
        arm = self.arms[i]
        gid = bytes(gh.goal_id.uuid)
        with self.lock:  # the simulation thread installs it at its next step (all pybullet calls stay there)
            if arm.pending is not None:
                arm.outcome[arm.pending[0]] = Outcome(-1, "replaced by a newer goal")
            arm.pending = (gid, traj)
        next_feedback = 0.0
        while True:
            with self.lock:
                outcome = arm.outcome.pop(gid, None)
            if outcome is not None:
                break
            if gh.is_cancel_requested:
                with self.lock:
                    if arm.goal_id == gid:
                        arm.active, arm.goal_id = None, b""  # hold where it is commanded now
                    if arm.pending is not None and arm.pending[0] == gid:
                        arm.pending = None
                result.error_string = "cancelled: holding"
                gh.canceled()
                return result
            if time.monotonic() >= next_feedback:
                next_feedback = time.monotonic() + 1.0 / FEEDBACK_HZ
                gh.publish_feedback(self._feedback(i))
            time.sleep(0.002)
        result.error_code, result.error_string = outcome.code, outcome.message
        if outcome.code == 0:
            gh.succeed()
        else:
            gh.abort()
        return result

    def _feedback(self, i: int) -> Any:
        fb = FollowJointTrajectory.Feedback()
        arm = self.arms[i]
        fb.header.stamp = to_time(self.sim.time_ns)
        fb.joint_names = arm.joints
        with self.lock:
            desired = arm.hold.copy()
            actual = desired if arm.actual is None else arm.actual.copy()
        fb.desired.positions, fb.actual.positions = desired.tolist(), actual.tolist()
        fb.error.positions = (desired - actual).tolist()
        return fb

    # ------------------------------------------------------------------ the simulation thread
    def step(self) -> None:
        """Command the arms for the next control step: the running goals' desired positions, the contact force."""
        now_s = self.sim.time_ns * 1e-9
        with self.lock:
            for i, arm in enumerate(self.arms):
                if arm.pending is not None:
                    self._install(i, arm, now_s)
                if arm.active is None:
                    continue  # holding: nothing to check, no feedback to give
                arm.actual = self.sim.joint_positions(i)
                arm.hold = arm.active.desired(now_s)
                outcome = check(arm.active, now_s, arm.actual)
                if outcome is not None:
                    arm.outcome[arm.goal_id] = outcome
                    arm.active, arm.goal_id = None, b""
            contact = (
                None if self.touch is None else touch_force(self.touch, self.sim, self.sim.cell.mu, self.stiffness)
            )
            self.sim.command((self.arms[0].hold, self.arms[1].hold), contact)

    def _install(self, i: int, arm: _Arm, now_s: float) -> None:
        """Start the pending goal now (the lock held); a probe goal's touch is where its path meets the tool."""
        assert arm.pending is not None
        gid, traj = arm.pending
        arm.pending = None
        if arm.active is not None and arm.goal_id:
            arm.outcome[arm.goal_id] = Outcome(-1, "replaced by a newer goal")
        positions = traj.positions.copy()
        positions[0] = arm.hold  # from where the arm is commanded now, not when the goal was checked
        traj = dataclasses.replace(traj, positions=positions, start_s=now_s)
        arm.active, arm.goal_id = traj, gid
        if i == 0:
            self.touch = None  # the tool moves: no touch carries over
        elif self.touch is None or touch_force(self.touch, self.sim, self.sim.cell.mu, self.stiffness) is None:
            self.touch = touch_on_path(self.sim, traj.positions)  # a probe in contact keeps its touch until released
