"""Small pose helpers of the simulator (quaternions in pybullet's x, y, z, w order)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

Array = NDArray[np.float64]


def pose_matrix(position: Sequence[float], quat_xyzw: Sequence[float]) -> Array:
    """(4, 4) from a position and an (x, y, z, w) quaternion."""
    out = np.eye(4)
    out[:3, :3] = Rotation.from_quat(np.asarray(quat_xyzw, dtype=np.float64)).as_matrix()
    out[:3, 3] = position
    return out


def quat_from_matrix(rot: NDArray[np.floating[Any]]) -> list[float]:
    """(x, y, z, w) quaternion of a rotation matrix."""
    return [float(v) for v in Rotation.from_matrix(rot).as_quat()]


def along_path(path: Array, fraction: float) -> Array:
    """The point a ``fraction`` (0-1) of the way along a joint path (k, 7), by joint-space length."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = float(seg.sum())
    if total == 0.0:
        return np.asarray(path[-1], dtype=np.float64)
    at = np.concatenate([[0.0], np.cumsum(seg)]) / total
    return np.array([np.interp(fraction, at, path[:, j]) for j in range(path.shape[1])])
