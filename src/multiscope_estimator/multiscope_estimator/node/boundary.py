"""The one place where messages become numpy: validation and conversion of the estimator's inputs and outputs."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


class InputRejectedError(ValueError):
    """An input message was rejected; ``reason`` is the counter key."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.reason = reason


def to_time(t_ns: int) -> Any:
    """builtin_interfaces/Time of int ns."""
    from builtin_interfaces.msg import Time  # noqa: PLC0415  (message types only at the boundary)

    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def stamp_ns(msg: Any) -> int:
    """Header stamp of a message in int ns."""
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def joint_order(names: list[str] | tuple[str, ...], n_positions: int, expected: list[str]) -> list[int]:
    """Indices into a JointState's positions of the ``expected`` joints (reordered by name; extra joints ignored)."""
    if len(names) != n_positions:
        raise InputRejectedError("joint_state_malformed", f"{len(names)} names but {n_positions} positions")
    index = {n: i for i, n in enumerate(names)}
    missing = [n for n in expected if n not in index]
    if missing:
        raise InputRejectedError("joint_names_missing", f"joint state lacks {missing[:3]}")
    return [index[n] for n in expected]


def joint_positions(msg: Any, expected: list[str]) -> Array:
    """Positions of a JointState in ``expected`` order (reordered by name; extra joints ignored)."""
    order = joint_order(list(msg.name), len(msg.position), expected)
    q = np.asarray(msg.position, dtype=np.float64)[order]
    if not np.isfinite(q).all():
        raise InputRejectedError("joint_state_not_finite", "NaN or Inf joint position")
    return q


def joint_rows(names: tuple[str, ...], positions: Array, expected: list[str]) -> tuple[Array, NDArray[np.bool_]]:
    """``joint_positions`` of many joint states sharing ``names``: (n, len(expected)) positions, and accepted rows.

    Raises ``InputRejectedError`` where ``joint_positions`` would reject every row (by their names).
    """
    q = positions[:, joint_order(names, positions.shape[1], expected)]
    return q, np.asarray(np.isfinite(q).all(axis=1), dtype=np.bool_)


def wrench_array(msg: Any, expected_frame: str, max_force: float) -> Array:
    """[F; T] of a WrenchStamped in ``expected_frame``; rejects NaN/Inf, other frames and forces above ``max_force``."""
    _check_frame(msg.header.frame_id, expected_frame)
    f, t = msg.wrench.force, msg.wrench.torque
    w = np.array([f.x, f.y, f.z, t.x, t.y, t.z], dtype=np.float64)
    for part, values in (("force", w[:3]), ("torque", w[3:])):
        if not np.isfinite(values).all():
            raise InputRejectedError(f"wrench_{part}_not_finite", f"NaN or Inf in the wrench's {part}")
    if np.linalg.norm(w[:3]) > max_force:
        raise InputRejectedError("wrench_spike", f"|F| = {np.linalg.norm(w[:3]):.1f} N above {max_force} N")
    return w


def wrench_rows(frame_id: str, wrenches: Array, expected_frame: str, max_force: float) -> NDArray[np.bool_]:
    """Which rows of (n, 6) wrenches in ``frame_id`` ``wrench_array`` surely accepts.

    A force within a relative 1e-9 of ``max_force`` is left to ``wrench_array`` (its norm may differ in the last
    bit). Raises ``InputRejectedError`` where ``wrench_array`` would reject every row (by their frame).
    """
    _check_frame(frame_id, expected_frame)
    force = np.linalg.norm(wrenches[:, :3], axis=1)
    return np.asarray(np.isfinite(wrenches).all(axis=1) & (force < max_force * (1.0 - 1e-9)), dtype=np.bool_)


def _check_frame(frame_id: str, expected_frame: str) -> None:
    if expected_frame and frame_id != expected_frame:
        raise InputRejectedError("wrench_frame_mismatch", f"wrench in {frame_id!r}, expected {expected_frame!r}")


def se2_pose(msg_pose: Any, pose: Array) -> Any:
    """Fill a geometry_msgs/Pose from an in-hand pose (x, z, theta about y); returns the message."""
    x, z, th = (float(v) for v in pose)
    msg_pose.position.x, msg_pose.position.y, msg_pose.position.z = x, 0.0, z
    o = msg_pose.orientation
    o.x, o.y, o.z, o.w = 0.0, float(np.sin(th / 2)), 0.0, float(np.cos(th / 2))
    return msg_pose


def pose_covariance(cov_xz_theta: Array) -> list[float]:
    """The 3x3 (x, z, theta) covariance as a row-major 6x6 over (x, y, z, rotX, rotY, rotZ), REP 103 order."""
    cov = np.zeros((6, 6))
    idx = [0, 2, 4]
    cov[np.ix_(idx, idx)] = cov_xz_theta
    cov[1, 1] = cov[3, 3] = cov[5, 5] = 1e-9  # held by the grasp; never report an exact 0 variance
    return [float(v) for v in cov.reshape(36)]
