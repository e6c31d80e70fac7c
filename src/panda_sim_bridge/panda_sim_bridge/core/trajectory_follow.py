"""A joint trajectory followed as ros2_control's JointTrajectoryController follows it: the semantics a client sees.

What ``sim_node`` serves at ``<arm>/fr3_arm_controller/follow_joint_trajectory`` (franka_ros2's controller, MoveIt's
interface), kept ROS-free: a goal names the controller's joints (any order, all of them) and has points with strictly
increasing ``time_from_start`` (s), each with one position per joint; anything else is rejected at once, with the
reason. An accepted goal starts from where the arm is commanded now (the controller's hold position) and is
interpolated linearly in joint space between its points (the controller's spline with positions only). A new goal
replaces the running one; a cancel holds the arm where it is commanded at that moment. While it runs, the actual
position must stay within the path tolerances of the desired one (0: unchecked); at the end, within the goal
tolerances by ``goal_time_tolerance_s`` after the last point. The outcome codes are FollowJointTrajectory's.

Written by hand: the controller is C++ inside ros2_control, and a simulator that steps its own physics needs the
desired position at its own sim time, not a controller manager.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

# FollowJointTrajectory.Result.error_code
SUCCESSFUL = 0
INVALID_GOAL = -1
INVALID_JOINTS = -2
PATH_TOLERANCE_VIOLATED = -4
GOAL_TOLERANCE_VIOLATED = -5
DEFAULT_GOAL_TIME_TOLERANCE_S = 0.5  # where the goal names none: the controller's default allows 0 (none at all)


class GoalRejectedError(ValueError):
    """A goal the controller refuses before it moves; ``code`` is the FollowJointTrajectory error code."""

    def __init__(self, code: int, message: str) -> None:
        super().__init__(message)
        self.code = code


@dataclass(frozen=True)
class Outcome:
    """How a goal ended: its error code and a one-line message."""

    code: int
    message: str


@dataclass(frozen=True)
class ActiveTrajectory:
    """An accepted goal in the controller's joint order: knots (s from its start, rad), when it started, tolerances."""

    times_s: Array  # (k + 1,), 0 first: the hold position it started from
    positions: Array  # (k + 1, n)
    start_s: float
    path_tolerance: Array  # (n,) rad; 0: unchecked
    goal_tolerance: Array  # (n,) rad; 0: unchecked
    goal_time_tolerance_s: float

    @property
    def duration_s(self) -> float:
        """From its start to its last point (s)."""
        return float(self.times_s[-1])

    def desired(self, now_s: float) -> Array:
        """The commanded joint positions at ``now_s`` (rad): the last point after the end."""
        t = now_s - self.start_s
        return np.array([np.interp(t, self.times_s, self.positions[:, j]) for j in range(self.positions.shape[1])])


def accept(
    joints: list[str],
    names: list[str],
    times_s: list[float],
    positions: list[list[float]],
    hold_q: Array,
    now_s: float,
    tolerances: tuple[dict[str, float], dict[str, float], float] = ({}, {}, 0.0),
) -> ActiveTrajectory:
    """The goal as the controller runs it, or ``GoalRejectedError``.

    ``joints``: the controller's joints in its order; ``names``, ``times_s``, ``positions``: the goal's; ``hold_q``:
    where the arm is commanded now; ``tolerances``: path and goal position tolerances by joint name (rad) and the
    goal time tolerance (s; 0: the default).
    """
    if not times_s:
        raise GoalRejectedError(INVALID_GOAL, "the trajectory has no points")
    if sorted(names) != sorted(joints) or len(set(names)) != len(names):
        raise GoalRejectedError(INVALID_JOINTS, f"the goal's joints {names} are not the controller's {joints}")
    t = np.asarray(times_s, dtype=np.float64)
    if not np.all(np.isfinite(t)) or t[0] < 0 or np.any(np.diff(t) <= 0):
        raise GoalRejectedError(INVALID_GOAL, "time_from_start must be >= 0 and strictly increasing")
    if any(len(p) != len(names) for p in positions):
        raise GoalRejectedError(INVALID_GOAL, "every point needs one position per joint")
    q = np.asarray(positions, dtype=np.float64)
    if not np.all(np.isfinite(q)):
        raise GoalRejectedError(INVALID_GOAL, "a position is not finite")
    order = [names.index(j) for j in joints]
    q = q[:, order]
    if t[0] > 0:
        t, q = np.r_[0.0, t], np.vstack([hold_q, q])
    else:
        q[0] = hold_q  # a first point at 0 s is where the arm is
    path, goal, goal_time = tolerances
    unknown = sorted((set(path) | set(goal)) - set(joints))
    if unknown:
        raise GoalRejectedError(INVALID_JOINTS, f"tolerances for joints the controller does not have: {unknown}")
    return ActiveTrajectory(
        t,
        q,
        now_s,
        np.array([abs(path.get(j, 0.0)) for j in joints]),
        np.array([abs(goal.get(j, 0.0)) for j in joints]),
        goal_time if goal_time > 0 else DEFAULT_GOAL_TIME_TOLERANCE_S,
    )


def check(traj: ActiveTrajectory, now_s: float, actual_q: Array) -> Outcome | None:
    """The goal's outcome at ``now_s`` with the arm at ``actual_q``; None while it runs."""
    error = np.abs(np.asarray(actual_q, dtype=np.float64) - traj.desired(now_s))
    t = now_s - traj.start_s
    if t <= traj.duration_s:
        over = (traj.path_tolerance > 0) & (error > traj.path_tolerance)
        if over.any():
            return Outcome(PATH_TOLERANCE_VIOLATED, f"joint {int(np.argmax(over)) + 1} left its path tolerance")
        return None
    within = (traj.goal_tolerance <= 0) | (error <= traj.goal_tolerance)
    if within.all():
        return Outcome(SUCCESSFUL, "")
    if t > traj.duration_s + traj.goal_time_tolerance_s:
        return Outcome(GOAL_TOLERANCE_VIOLATED, f"joint {int(np.argmin(within)) + 1} missed its goal tolerance")
    return None
