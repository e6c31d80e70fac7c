"""The one place for rigid-transform maths: SE(3) homogeneous matrices and the in-hand SE(2) pose.

Conventions: ``a_T_b`` is a (4, 4) float64 matrix that maps points in frame b to frame a (``p_a = a_T_b @ p_b``).
The in-hand pose of a parallel-jaw grasp is SE(2) in the end-effector x-z plane: ``(x, z, theta)`` with theta a
rotation about the EE y axis (the finger-closing axis), in m and rad. ``ee_T_obj = [R_y(theta), (x, 0, z)]``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

Array = NDArray[np.float64]


def rot_y(theta: Array | float) -> Array:
    """Rotation matrices about y. ``theta``: (...,) rad; returns (..., 3, 3)."""
    th = np.asarray(theta, dtype=np.float64)
    c, s = np.cos(th), np.sin(th)
    out = np.zeros((*th.shape, 3, 3))
    out[..., 0, 0] = c
    out[..., 0, 2] = s
    out[..., 1, 1] = 1.0
    out[..., 2, 0] = -s
    out[..., 2, 2] = c
    return out


def rot_y_xz(theta: Array | float) -> Array:
    """The x-z blocks (..., 2, 2) of ``rot_y(theta)``, acting on (x, z) vectors (entries as ``rot_y`` sets them).

    Filled directly: slicing the block out of ``rot_y``'s matrices costs twice the time on the 10^6 candidate
    poses of a noisy update's ``starts.ContactStarts``.
    """
    th = np.asarray(theta, dtype=np.float64)
    c, s = np.cos(th), np.sin(th)
    out = np.empty((*th.shape, 2, 2))
    out[..., 0, 0] = c
    out[..., 0, 1] = s
    out[..., 1, 0] = -s
    out[..., 1, 1] = c
    return out


def se2_to_matrix(pose: Array) -> Array:
    """In-hand poses ``(..., 3)`` as ``(x, z, theta)`` to ``ee_T_obj`` matrices ``(..., 4, 4)``."""
    pose = np.asarray(pose, dtype=np.float64)
    out = np.zeros((*pose.shape[:-1], 4, 4))
    out[..., :3, :3] = rot_y(pose[..., 2])
    out[..., 0, 3] = pose[..., 0]
    out[..., 2, 3] = pose[..., 1]
    out[..., 3, 3] = 1.0
    return out


def transform_points(a_T_b: Array, points_b: Array) -> Array:
    """Apply transforms ``(..., 4, 4)`` to points ``(..., N, 3)``; leading dims broadcast. Returns ``(..., N, 3)``."""
    return np.asarray(rotate_vectors(a_T_b, points_b) + a_T_b[..., None, :3, 3], dtype=np.float64)


def rotate_vectors(a_T_b: Array, vectors_b: Array) -> Array:
    """Rotate free vectors ``(..., N, 3)`` by the rotation part of ``a_T_b`` ``(..., 4, 4)``."""
    # matmul, not einsum: on the filter's (n_opp, n_clp, 3) batches it is 8-13x faster (a fifth of an update was here)
    return np.asarray(np.matmul(vectors_b, np.swapaxes(a_T_b[..., :3, :3], -1, -2)), dtype=np.float64)


def invert(a_T_b: Array) -> Array:
    """Inverse of rigid transforms ``(..., 4, 4)``: returns ``b_T_a``."""
    rot_t = np.swapaxes(a_T_b[..., :3, :3], -1, -2)
    out = np.zeros_like(a_T_b)
    out[..., :3, :3] = rot_t
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rot_t, a_T_b[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def from_rotation_translation(rot: Array, trans: Array) -> Array:
    """Build ``(..., 4, 4)`` from rotations ``(..., 3, 3)`` and translations ``(..., 3)``."""
    out = np.zeros((*rot.shape[:-2], 4, 4))
    out[..., :3, :3] = rot
    out[..., :3, 3] = trans
    out[..., 3, 3] = 1.0
    return out


def xyz_yaw_matrix(xyz_yaw: list[float] | tuple[float, ...] | Array) -> Array:
    """(4, 4) pose of ``[x, y, z, yaw]`` (m, rad about z): an arm base mounted upright."""
    x, y, z, yaw = (float(v) for v in xyz_yaw)
    out = np.eye(4)
    out[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    out[:3, 3] = [x, y, z]
    return out


def base_matrix(values: list[float] | tuple[float, ...] | Array) -> Array:
    """(4, 4) pose of the nodes' ``*_arm_base`` parameters.

    ``[x, y, z, roll, pitch, yaw]`` (m; rad about the fixed x, y, z axes, as tf2's ``setRPY`` and URDF's ``rpy``),
    or the upright short form ``[x, y, z, yaw]``.
    """
    v = [float(a) for a in values]
    if len(v) == 4:
        return xyz_yaw_matrix(v)
    if len(v) != 6 or not np.isfinite(v).all():
        raise ValueError(f"a base pose is [x, y, z, roll, pitch, yaw] (or [x, y, z, yaw]), got {v}")
    out = np.eye(4)
    out[:3, :3] = Rotation.from_euler("xyz", v[3:]).as_matrix()
    out[:3, 3] = v[:3]
    return out


def base_values(world_T_base: Array) -> list[float]:
    """``[x, y, z, roll, pitch, yaw]`` of a pose: the inverse of ``base_matrix``."""
    rpy = Rotation.from_matrix(np.asarray(world_T_base)[:3, :3]).as_euler("xyz")
    return [float(a) for a in world_T_base[:3, 3]] + [float(a) for a in rpy]


def skew(v: Array) -> Array:
    """Cross-product matrices ``(..., 3, 3)`` of vectors ``(..., 3)``: ``skew(a) @ b == cross(a, b)``."""
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


def cross(a: Array, b: Array) -> Array:
    """Cross products of (..., 3) arrays, broadcasting; component-wise (``np.cross`` costs ~50 us per call)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def norm3(v: Array) -> Array:
    """Euclidean norms (...,) of (..., 3) vectors.

    3-6x faster than ``np.linalg.norm(v, axis=-1)`` (a reduction over a length-3 axis) on the filter's pair batches,
    where those norms were a tenth of an update.
    """
    return np.asarray(np.sqrt(np.einsum("...i,...i->...", v, v)), dtype=np.float64)


def wrap_angle(theta: Array | float) -> Array:
    """Wrap angles to [-pi, pi)."""
    return np.asarray((np.asarray(theta) + np.pi) % (2.0 * np.pi) - np.pi, dtype=np.float64)


def weighted_se2_mean(poses: Array, weights: Array) -> tuple[Array, Array]:
    """Weighted mean and covariance of SE(2) in-hand poses.

    Args:
        poses: (N, 3) ``(x, z, theta)``, m and rad.
        weights: (N,) non-negative, not all zero.

    Returns:
        mean (3,) with theta the circular mean ``atan2(sum w sin, sum w cos)``, and the (3, 3) weighted covariance
        of ``(x, z, theta)`` with angle residuals wrapped about that mean.

    """
    w = np.asarray(weights, dtype=np.float64)
    w = w / w.sum()
    mean = np.empty(3)
    mean[:2] = w @ poses[:, :2]
    mean[2] = np.arctan2(w @ np.sin(poses[:, 2]), w @ np.cos(poses[:, 2]))
    resid = poses - mean
    resid[:, 2] = wrap_angle(resid[:, 2])
    cov = (resid * w[:, None]).T @ resid
    return mean, cov


def moved_onto(poses: Array, weights: Array, target: Array) -> Array:
    """``poses`` (N, 3) moved by the one rigid motion (EE frame) that takes their weighted mean onto ``target`` (3,).

    The motion is ``target`` composed with the inverse of the mean (``weighted_se2_mean``); the spread's shape is
    kept, and the moved poses' weighted mean is ``target`` (the translation mean is affine, the circular mean
    turns with the rotation).
    """
    mean, _ = weighted_se2_mean(poses, weights)
    turn = float(wrap_angle(target[2] - mean[2]))
    rot = rot_y(turn)[[0, 2]][:, [0, 2]]  # the x-z block of the rotation about the EE y axis
    out = np.empty_like(np.asarray(poses, dtype=np.float64))
    out[:, :2] = (poses[:, :2] - mean[:2]) @ rot.T + np.asarray(target[:2], dtype=np.float64)
    out[:, 2] = wrap_angle(poses[:, 2] + turn)
    return out
