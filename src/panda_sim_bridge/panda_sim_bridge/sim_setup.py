"""``sim_node``'s set-up: its parameters read into the simulator's settings, and the cell's latched description.

The latched description is what the Franka drivers and robot_state_publisher latch for a real cell: each arm's
``robot_description`` and base pose, its fixed joints and mounting on ``/tf_static``; plus the simulator's own
ground truth (``/sim/ground_truth/{tool,probe}``, the in-hand poses in the holding arm's EE frame).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from scipy.spatial.transform import Rotation
from std_msgs.msg import String

from multiscope_estimator.node.boundary import to_time
from multiscope_estimator.node.tf import create_tf_publishers, tf_message, transform_msg
from panda_sim_bridge.core.config import ArmConfig
from panda_sim_bridge.core.sim import PandaSim
from panda_sim_bridge.core.tf_tree import ArmTree
from panda_sim_bridge.core.urdf import prefixed_urdf

LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def arm_config(name: str, base: list[float], home: list[float]) -> ArmConfig:
    """An arm's settings from its parameters: ``base`` [x, y, z, yaw] (m, rad; or an upright [x, y, z, 0, 0, yaw])."""
    if len(base) == 6 and base[3] == base[4] == 0.0:  # [x, y, z, roll, pitch, yaw] of an upright arm
        base = [*base[:3], base[5]]
    if len(base) != 4 or len(home) != 7:
        raise ValueError(
            f"arm {name}: base needs [x, y, z, yaw] (or [x, y, z, 0, 0, yaw]: the simulator mounts arms upright) "
            "and home 7 joint positions"
        )
    return ArmConfig(name, (float(base[0]), float(base[1]), float(base[2])), float(base[3]), tuple(home))


def parse_named(text: str) -> dict[str, list[float]]:
    """``named_actions``: JSON mapping names to [x, y, z, nx, ny, nz] (tool frame, m); ``ValueError`` otherwise."""
    try:
        named = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"named_actions is not JSON: {err}") from err
    if not isinstance(named, dict) or not all(
        isinstance(v, list) and len(v) == 6 and all(isinstance(x, int | float) for x in v) for v in named.values()
    ):
        raise ValueError("named_actions must map names to [x, y, z, nx, ny, nz]")
    return {str(k): [float(x) for x in v] for k, v in named.items()}


def pose_stamped(t_ns: int, frame: str, pose: Any) -> PoseStamped:
    """A (4, 4) pose in ``frame`` at ``t_ns`` as a PoseStamped."""
    msg = PoseStamped()
    msg.header.stamp = to_time(t_ns)
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in pose[:3, 3])
    q = Rotation.from_matrix(pose[:3, :3]).as_quat()
    msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z, msg.pose.orientation.w = (
        float(v) for v in q
    )
    return msg


def publish_cell(
    node: Node, sim: PandaSim, arms: list[str], frames: list[str], trees: list[ArmTree], told_bases: list[Any]
) -> tuple[Any, list[Any]]:
    """Publish the cell's latched description (the module docstring), with the arms' bases as the cell is told.

    ``told_bases`` (4, 4) each: what a calibration says (the simulated base less the fidelity's residual).

    Returns the ``/tf`` publisher and the latched publishers, which must live as long as the node.
    """
    pub_tf, pub_static = create_tf_publishers(node)
    statics = []
    for i, tree in enumerate(trees):
        statics.append(transform_msg(told_bases[i], to_time(0), "world", tree.root))
        statics += [
            transform_msg(m, to_time(0), e.parent, e.child)
            for e, m in tree.transforms(np.zeros(len(tree.joint_names)), moving=False)
        ]
    pub_static.publish(tf_message(statics))
    latched = [pub_static]
    for i, a in enumerate(arms):
        desc = node.create_publisher(String, f"/{a}/robot_description", LATCHED_QOS)
        desc.publish(String(data=prefixed_urdf(a)))
        base = node.create_publisher(PoseStamped, f"/{a}/base_pose", LATCHED_QOS)
        base.publish(pose_stamped(0, "world", told_bases[i]))
        gt = node.create_publisher(PoseStamped, f"/sim/ground_truth/{('tool', 'probe')[i]}", LATCHED_QOS)
        x, z, th = sim.in_hand[i]
        gt_pose = np.eye(4)
        gt_pose[:3, :3] = Rotation.from_rotvec([0.0, th, 0.0]).as_matrix()
        gt_pose[:3, 3] = [x, 0.0, z]
        gt.publish(pose_stamped(0, frames[i], gt_pose))
        latched += [desc, base, gt]
    return pub_tf, latched
