"""The Panda URDF shipped with pybullet_data, and per-arm prefixed copies for ROS descriptions and kinematics.

pybullet's ``franka_panda/panda.urdf`` names links ``panda_link0..8``, ``panda_hand``, ``panda_grasptarget`` and
joints ``panda_joint1..7``, ``panda_finger_joint1/2``. For an arm named ``<arm>`` every ``panda_`` prefix becomes
``<arm>_`` (``panda_1_joint1``, ``panda_1_grasptarget``), and mesh paths become absolute ``file://`` paths.
"""

from __future__ import annotations

from pathlib import Path

import pybullet_data

from multiscope_estimator.node.cell import WRENCH_TOPIC as CELL_WRENCH_TOPIC

PANDA_URDF = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
ARM_JOINTS = 7
EE_LINK = "grasptarget"
"""The EE (stiffness) frame: pybullet's ``panda_grasptarget``, 0.105 m along the hand's z.

Franka's ``hand_tcp`` is 0.1034 m along the hand's z; set the real robot's EE frame parameter accordingly."""


WRENCH_TOPIC = "/" + CELL_WRENCH_TOPIC
"""franka_ros2's external-wrench topic of an arm (``str.format(arm=...)``), as the simulator publishes it."""


def joint_names(arm: str) -> list[str]:
    """The 9 movable joints of ``arm`` in pybullet's order: 7 arm joints, then the two fingers."""
    return [f"{arm}_joint{i}" for i in range(1, ARM_JOINTS + 1)] + [f"{arm}_finger_joint1", f"{arm}_finger_joint2"]


def ee_frame(arm: str) -> str:
    """Name of ``arm``'s EE frame (its prefixed grasp-target link)."""
    return f"{arm}_{EE_LINK}"


def prefixed_urdf(arm: str) -> str:
    """The Panda URDF text with every ``panda_`` name prefixed for ``arm`` and absolute mesh paths."""
    text = PANDA_URDF.read_text(encoding="utf-8")
    text = text.replace("package://meshes/", f"file://{PANDA_URDF.parent / 'meshes'}/")
    text = text.replace('name="panda_', f'name="{arm}_').replace('link="panda_', f'link="{arm}_')
    return text.replace('<robot name="panda"', f'<robot name="{arm}"')


def write_urdfs(directory: Path, arms: tuple[str, ...]) -> list[Path]:
    """Write each arm's prefixed URDF to ``directory/<arm>.urdf`` (the estimator's ``*_arm_urdf`` parameters)."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for arm in arms:
        path = directory / f"{arm}.urdf"
        path.write_text(prefixed_urdf(arm), encoding="utf-8")
        paths.append(path)
    return paths


def urdf_parameters(directory: Path, arms: tuple[str, str] = ("panda_1", "panda_2")) -> dict[str, str]:
    """``tool_arm_urdf`` / ``probe_arm_urdf`` parameters of the simulated cell, URDFs written into ``directory``."""
    tool, probe = write_urdfs(directory, arms)
    return {"tool_arm_urdf": str(tool), "probe_arm_urdf": str(probe)}
