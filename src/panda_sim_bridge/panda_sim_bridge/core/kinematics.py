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
