"""Inverse kinematics of a Panda on a pybullet *shadow* body (never the live arm), within joint limits.

A null-space solve that respects the limits (about 1 mm residual) seeds re-seeded plain solves, which converge
locally to micrometres (``shared/SIM_FACTS.md`` Q3). A solution outside the limits or with an orientation error is
reported with an infinite residual.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from panda_sim_bridge.core.kinematics import pose_matrix, quat_from_matrix

Array = NDArray[np.float64]
EE_LINK_INDEX = 11  # panda_grasptarget
ARM_INDICES = list(range(7))


def joint_limits(client: Any, body: int) -> tuple[Array, Array]:
    """Lower and upper limits (7,) of the arm joints, rad."""
    limits = [client.getJointInfo(body, j)[8:10] for j in ARM_INDICES]
    return np.array([lo for lo, _ in limits]), np.array([hi for _, hi in limits])


def ee_jacobian(client: Any, body: int, position: Sequence[float] | Array) -> Array:
    """``body``'s geometric Jacobian (6, 7) at joint positions ``position`` (all movable joints), in the EE frame.

    Linear rows first, of the EE origin (pybullet takes the point in the link's inertial frame: shifted there).
    """
    st = client.getLinkState(body, EE_LINK_INDEX, computeForwardKinematics=True)
    w_T_com, w_T_ee = pose_matrix(st[0], st[1]), pose_matrix(st[4], st[5])
    local = w_T_com[:3, :3].T @ (w_T_ee[:3, 3] - w_T_com[:3, 3])
    zeros = [0.0] * len(position)
    lin, ang = client.calculateJacobian(body, EE_LINK_INDEX, local.tolist(), [float(v) for v in position], zeros, zeros)
    rot_t = w_T_ee[:3, :3].T
    return np.vstack([rot_t @ np.asarray(lin)[:, :7], rot_t @ np.asarray(ang)[:, :7]])


def solve_ik(client: Any, body: int, w_T_ee: Array, home: Sequence[float], seeds: int = 5) -> tuple[Array, float]:
    """Joint positions (7,) putting ``body``'s EE at ``w_T_ee``, and the residual position error (m, inf if none)."""
    lower7, upper7 = joint_limits(client, body)
    for j, qh in zip(ARM_INDICES, home, strict=True):
        client.resetJointState(body, j, qh)
    pos, orn = w_T_ee[:3, 3].tolist(), quat_from_matrix(w_T_ee[:3, :3])
    lower, upper = [*lower7.tolist(), 0.0, 0.0], [*upper7.tolist(), 0.04, 0.04]
    ranges = [hi - lo for lo, hi in zip(lower, upper, strict=True)]
    rest = [*home, 0.0, 0.0]
    q = np.array(home, dtype=np.float64)
    for k in range(seeds):
        if k == 0:
            sol = client.calculateInverseKinematics(
                body,
                EE_LINK_INDEX,
                pos,
                orn,
                lowerLimits=lower,
                upperLimits=upper,
                jointRanges=ranges,
                restPoses=rest,
                maxNumIterations=200,
            )
        else:
            sol = client.calculateInverseKinematics(
                body, EE_LINK_INDEX, pos, orn, maxNumIterations=200, residualThreshold=1e-7
            )
        q = np.array(sol[:7], dtype=np.float64)
        for j, qj in zip(ARM_INDICES, q, strict=True):
            client.resetJointState(body, j, qj)
    st = client.getLinkState(body, EE_LINK_INDEX, computeForwardKinematics=True)
    err = float(np.linalg.norm(np.array(st[4]) - w_T_ee[:3, 3]))
    rot_err = float(np.linalg.norm(pose_matrix(st[4], st[5])[:3, :3] - w_T_ee[:3, :3]))
    if np.any(q < lower7) or np.any(q > upper7) or rot_err > 1e-3:
        return q, float("inf")  # pybullet's IK ignores joint limits without null-space arguments
    return q, err
