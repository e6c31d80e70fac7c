"""The two-arm cell's parameters, shared by every node that needs both arms' kinematics (estimator, calibration).

One parameter file configures all of them (its ``/**:`` section): the arm names, topic and frame templates
(``{arm}`` is replaced by each arm's name; a topic without a leading ``/`` resolves under the node's namespace),
each arm's URDF and its base pose in the world frame. Angles are radians, as everywhere in ROS parameters.

- ``tool_arm`` / ``probe_arm``: arm names (the drivers' namespaces on a real cell).
- ``joint_state_topic``, ``wrench_topic``: the inputs (franka_ros2: ``/{arm}/franka_robot_state_broadcaster/
  measured_joint_states``, 7 arm joints only, and ``.../external_wrench_in_stiffness_frame``).
- ``ee_frame``: the EE (stiffness) frame the wrenches are in and the in-hand poses are relative to.
- ``base_frame``, ``world_frame``: the arm's URDF root and the frame the bases are given in (TF names).
- ``tool_arm_urdf`` / ``probe_arm_urdf``: a URDF file; empty: the first message on ``robot_description_topic``
  (transient local, as robot_state_publisher latches it), waited for ``robot_description_timeout_s``.
- ``tool_arm_base`` / ``probe_arm_base``: ``world_frame -> base_frame`` as ``[x, y, z, roll, pitch, yaw]`` (m, rad;
  ``[x, y, z, yaw]`` also accepted).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.se3 import base_matrix

Array = NDArray[np.float64]
ROLES = ("tool", "probe")
JOINT_STATE_TOPIC = "{arm}/joint_states"
WRENCH_TOPIC = "{arm}/franka_robot_state_broadcaster/external_wrench_in_stiffness_frame"


def declare_cell_parameters(node: Any) -> None:
    """Declare the cell's parameters on ``node`` with their defaults (the simulated cell)."""
    d = node.declare_parameter
    d("tool_arm", "panda_1")
    d("probe_arm", "panda_2")
    d("joint_state_topic", JOINT_STATE_TOPIC)
    d("wrench_topic", WRENCH_TOPIC)
    d("ee_frame", "{arm}_grasptarget")
    d("base_frame", "{arm}_link0")
    d("world_frame", "world")
    d("robot_description_topic", "{arm}/robot_description")
    d("robot_description_timeout_s", 10.0)
    d("tool_arm_urdf", "")
    d("probe_arm_urdf", "")
    d("tool_arm_base", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    d("probe_arm_base", [1.0, 0.0, 0.0, 0.0, 0.0, float(np.pi)])


@dataclass(frozen=True)
class Cell:
    """Arm names (tool arm first), EE frames, URDF texts, world_T_base matrices (4, 4), templates and frames."""

    arms: tuple[str, str]
    frames: tuple[str, str]
    urdfs: tuple[str, str]
    bases: tuple[Array, Array]
    base_frames: tuple[str, str]
    world_frame: str
    joint_state_topic: str
    wrench_topic: str


def read_cell(node: Any) -> Cell:
    """The cell as ``node``'s parameters give it.

    Raises ``OSError`` for an unreadable URDF, ``TimeoutError`` when no robot description arrives, ``ValueError``
    for a malformed base pose.
    """
    p = node.get_parameter
    arms = (str(p("tool_arm").value), str(p("probe_arm").value))
    urdfs = []
    for role, arm in zip(ROLES, arms, strict=True):
        path = str(p(f"{role}_arm_urdf").value)
        if path:
            urdfs.append(Path(path).read_text(encoding="utf-8"))
        else:
            topic = str(node.resolve_topic_name(str(p("robot_description_topic").value).format(arm=arm)))
            urdfs.append(_wait_for_description(node, topic, float(p("robot_description_timeout_s").value)))
    frames = tuple(str(p("ee_frame").value).format(arm=a) for a in arms)
    base_frames = tuple(str(p("base_frame").value).format(arm=a) for a in arms)
    bases = tuple(base_matrix(p(f"{role}_arm_base").value) for role in ROLES)
    return Cell(
        arms,
        (frames[0], frames[1]),
        (urdfs[0], urdfs[1]),
        (bases[0], bases[1]),
        (base_frames[0], base_frames[1]),
        str(p("world_frame").value),
        str(p("joint_state_topic").value),
        str(p("wrench_topic").value),
    )


def _wait_for_description(node: Any, topic: str, timeout_s: float) -> str:
    """The URDF text on a latched ``std_msgs/String`` topic (robot_state_publisher's ``robot_description``)."""
    import rclpy  # noqa: PLC0415  (this module is the node layer; the import stays local to the one use)
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: PLC0415
    from rclpy.wait_for_message import wait_for_message  # noqa: PLC0415
    from std_msgs.msg import String  # noqa: PLC0415

    # a helper node that no executor spins, so that nothing else takes the message (a lifecycle manager may be
    # spinning ``node`` while it configures)
    helper = rclpy.create_node(
        f"{node.get_name()}_description_wait", namespace=node.get_namespace(), context=node.context
    )
    try:
        latched = QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
        )
        ok, msg = wait_for_message(String, helper, topic, qos_profile=latched, time_to_wait=timeout_s)
    finally:
        helper.destroy_node()
    if not ok or msg is None or not msg.data:
        raise TimeoutError(
            f"no robot description on {topic} within {timeout_s:.0f} s (set the arm's *_arm_urdf parameter to a file)"
        )
    return str(msg.data)
