"""TF without tf2_ros: ``tf2_msgs/TFMessage`` on ``/tf`` and ``/tf_static`` with tf2's QoS, from (4, 4) matrices.

The PyPI wheels ship neither tf2_ros nor tf2_msgs (the workspace builds ``src/tf2_msgs`` there); a broadcaster is a
publisher of ``TFMessage`` with the QoS tf2_ros uses, which is all tf2_ros's broadcasters are.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import TransformStamped
from numpy.typing import NDArray
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from scipy.spatial.transform import Rotation

from tf2_msgs.msg import TFMessage

Array = NDArray[np.float64]
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
TF_STATIC_QOS = QoSProfile(
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)


def transform_msg(matrix: Array, stamp: Any, frame: str, child: str) -> TransformStamped:
    """TransformStamped of a (4, 4) ``frame_T_child``."""
    msg = TransformStamped()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, frame, child
    t, q = msg.transform.translation, msg.transform.rotation
    t.x, t.y, t.z = (float(v) for v in matrix[:3, 3])
    q.x, q.y, q.z, q.w = (float(v) for v in Rotation.from_matrix(np.asarray(matrix)[:3, :3]).as_quat())
    return msg


def create_tf_publishers(node: Any) -> tuple[Any, Any]:
    """Publishers of ``/tf`` and ``/tf_static`` (absolute: TF is one tree per ROS graph, as tf2_ros names it)."""
    return node.create_publisher(TFMessage, "/tf", TF_QOS), node.create_publisher(
        TFMessage, "/tf_static", TF_STATIC_QOS
    )


def tf_message(transforms: list[TransformStamped]) -> TFMessage:
    """A TFMessage of ``transforms``."""
    return TFMessage(transforms=transforms)
