"""The two-arm cell's parameters, shared by every node that needs both arms' kinematics (estimator, calibration).

One parameter file configures all of them: the arm names, the joint-state topic and EE frame templates (``{arm}``
is replaced by each name), each arm's URDF (a path; empty: the pybullet Panda prefixed with the arm name) and base
pose ``[x, y, z, yaw]`` (m, rad) in the world.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.se3 import xyz_yaw_matrix

Array = NDArray[np.float64]
ROLES = ("tool", "probe")


def declare_cell_parameters(node: Any) -> None:
    """Declare the cell's parameters on ``node`` with their defaults (the simulated cell)."""
    d = node.declare_parameter
    d("tool_arm", "panda_1")
    d("probe_arm", "panda_2")
    d("joint_state_topic", "/{arm}/joint_states")
    d("ee_frame", "{arm}_grasptarget")
    d("tool_arm_urdf", "")  # path; empty: the pybullet Panda URDF prefixed with the arm name
    d("probe_arm_urdf", "")
    d("tool_arm_base", [0.0, 0.0, 0.0, 0.0])  # x, y, z (m), yaw (rad) in the world
    d("probe_arm_base", [1.0, 0.0, 0.0, float(np.pi)])


@dataclass(frozen=True)
class Cell:
    """Arm names (tool arm first), EE frames, URDF texts and world_T_base matrices (4, 4)."""

    arms: tuple[str, str]
    frames: tuple[str, str]
    urdfs: tuple[str, str]
    bases: tuple[Array, Array]


def read_cell(node: Any) -> Cell:
    """The cell as ``node``'s parameters give it; raises ``OSError`` for an unreadable URDF."""
    p = node.get_parameter
    arms = (str(p("tool_arm").value), str(p("probe_arm").value))
    urdfs = []
    for role, arm in zip(ROLES, arms, strict=True):
        path = str(p(f"{role}_arm_urdf").value)
        urdfs.append(Path(path).read_text(encoding="utf-8") if path else _panda_urdf(arm))
    frames = tuple(str(p("ee_frame").value).format(arm=a) for a in arms)
    bases = tuple(xyz_yaw_matrix(p(f"{role}_arm_base").value) for role in ROLES)
    return Cell(arms, (frames[0], frames[1]), (urdfs[0], urdfs[1]), (bases[0], bases[1]))


def _panda_urdf(arm: str) -> str:
    from panda_sim_bridge.core.urdf import prefixed_urdf  # noqa: PLC0415  (only for the default URDF)

    return prefixed_urdf(arm)
