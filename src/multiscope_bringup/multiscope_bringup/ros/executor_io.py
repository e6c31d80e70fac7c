"""The poke executor node's message helpers: trajectory goals, the planned line's marker, waiting on futures."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from geometry_msgs.msg import Point, PoseWithCovarianceStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker

from multiscope_bringup.executor.config import ExecutorConfig
from multiscope_bringup.executor.motions import Motion
from multiscope_bringup.executor.plan import PokePlan
from multiscope_estimator.core.sensing.kinematics import ArmKinematics

# the executor's declared parameters (ExecutorConfig's fields): unit and the range a descriptor states, so a tool
# (rqt, ros2 param) shows them and an out-of-range value is refused when it is set
RANGES: dict[str, tuple[str, float, float]] = {
    "standoff_m": ("m", 0.001, 0.2), "min_standoff_m": ("m", 0.001, 0.2), "travel_m": ("m", 0.001, 0.3),
    "approach_speed_m_s": ("m/s", 1e-4, 0.1), "backoff_m": ("m", 1e-4, 0.05), "slow_speed_m_s": ("m/s", 1e-5, 0.01),
    "slow_travel_m": ("m", 1e-4, 0.05), "joint_speed_rad_s": ("rad/s", 0.01, 2.0),
    "force_threshold_n": ("N", 0.1, 50.0), "force_limit_n": ("N", 0.2, 100.0), "hold_s": ("s", 0.01, 30.0),
    "settle_s": ("s", 0.0, 30.0), "clearance_m": ("m", 0.0, 0.05), "max_goal_s": ("s", 0.1, 60.0),
}  # fmt: skip


def declare_config(node: Any) -> ExecutorConfig:
    """Declare the executor's settings on ``node`` with descriptors (unit, range) and return them."""
    defaults = ExecutorConfig()
    values: dict[str, Any] = {}
    for name, (unit, low, high) in RANGES.items():
        descriptor = ParameterDescriptor(
            description=f"{name} ({unit}): multiscope_bringup/executor/config.py ExecutorConfig",
            floating_point_range=[FloatingPointRange(from_value=low, to_value=high, step=0.0)],
        )
        values[name] = float(node.declare_parameter(name, float(getattr(defaults, name)), descriptor).value)
    return ExecutorConfig(**values)  # and the relations between them (a one-line ValueError)


class PokeError(RuntimeError):
    """A poke that cannot go on (a goal refused or timed out, the force limit): the message says which."""


def se2_of(msg: PoseWithCovarianceStamped) -> np.ndarray:
    """The in-hand pose (x m, z m, theta rad about y) of an estimate message."""
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    return np.array([p.x, p.z, 2.0 * np.arctan2(o.y, o.w)])


def wait_future(future: Any, timeout_s: float, what: str) -> Any:
    """The future's result; ``PokeError(what)`` after ``timeout_s`` of wall time (a controller that stopped)."""
    end = time.monotonic() + timeout_s
    while not future.done():
        if time.monotonic() > end:
            raise PokeError(what)
        time.sleep(0.002)
    return future.result()


def trajectory_msg(joint_names: list[str], motion: Motion) -> JointTrajectory:
    """The JointTrajectory of ``motion`` (positions only: the controller interpolates)."""
    traj = JointTrajectory()
    traj.joint_names = list(joint_names)
    for t, q in zip(motion.times_s, motion.positions, strict=True):
        point = JointTrajectoryPoint()
        point.positions = [float(v) for v in q]
        point.time_from_start.sec = int(t)
        point.time_from_start.nanosec = int((float(t) - int(t)) * 1e9)
        traj.points.append(point)
    return traj


def line_marker(plan: PokePlan, probe_kin: ArmKinematics, stamp: Any) -> Marker:
    """The probe EE's path along the planned guarded line, a LINE_STRIP in ``world``."""
    marker = Marker()
    marker.header.frame_id, marker.header.stamp = "world", stamp
    marker.ns, marker.type, marker.action = "poke_executor", Marker.LINE_STRIP, Marker.ADD
    marker.scale.x, marker.color.r, marker.color.a = 0.002, 1.0, 1.0
    marker.pose.orientation.w = 1.0
    for q in plan.line_q[:: max(1, len(plan.line_q) // 20)]:
        x, y, z = (float(v) for v in probe_kin.fk(q)[:3, 3])
        marker.points.append(Point(x=x, y=y, z=z))
    return marker
