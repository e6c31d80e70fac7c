"""Where one update's estimates go out: poses and TF first, then particles, contacts and markers.

Topics relative to the node's namespace (``multiscope/{tool,probe}/...``, ``multiscope/markers``). The in-hand poses
go out on ``/tf_static`` (reliable, transient local, as tf2_ros's static broadcaster): the object is rigid in its
hand until the next poke replaces the transform, so a listener resolves ``<EE frame> -> multiscope_tool`` at any
time, and one that starts later (RViz, MoveIt) still receives it; on ``/tf`` it went out once per poke and tf2
dropped it from a listener's 10 s buffer although it still held. Every message carries the poke's measurement stamp
(the end of contact).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from multiscope_estimator.node.boundary import to_time
from multiscope_estimator.node.outputs import contact_particles, estimate_pose, particle_cloud
from multiscope_estimator.node.tf import TF_STATIC_QOS, tf_message, transform_msg
from multiscope_estimator.node.visual import (
    COLOURS,
    contact_arrows,
    delete_all,
    marker_geometry,
    mesh_marker,
    pose_array,
)
from multiscope_msgs.msg import ContactParticles, ParticleCloud
from tf2_msgs.msg import TFMessage

CLOUD_QOS = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
POSE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
EVENT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
OBJECTS = ("tool", "probe")


class ResultOutputs:
    """The estimate's publishers, made by ``publisher(type, topic, qos)`` (the node's lifecycle publishers)."""

    def __init__(
        self,
        publisher: Callable[[Any, str, QoSProfile], Any],
        frames: Sequence[str],
        child_frames: Sequence[str],
        models: Sequence[ObjectModel],
    ) -> None:
        self.frames, self.child_frames = tuple(frames), tuple(child_frames)
        self.mesh_markers = [  # each object in its own TF frame, at identity
            mesh_marker(Header(frame_id=child), obj, 0, *marker_geometry(m.mesh), COLOURS[obj])
            for child, obj, m in zip(self.child_frames, OBJECTS, models, strict=True)
        ]
        pub = publisher
        self.cloud = {o: pub(ParticleCloud, f"multiscope/{o}/particles", CLOUD_QOS) for o in OBJECTS}
        self.pose_array = {o: pub(PoseArray, f"multiscope/{o}/particle_poses", CLOUD_QOS) for o in OBJECTS}
        self.pose = {o: pub(PoseWithCovarianceStamped, f"multiscope/{o}/pose", POSE_QOS) for o in OBJECTS}
        self.contacts = {o: pub(ContactParticles, f"multiscope/{o}/contacts", CLOUD_QOS) for o in OBJECTS}
        self.markers = pub(MarkerArray, "multiscope/markers", EVENT_QOS)
        self.tf = pub(TFMessage, "/tf_static", TF_STATIC_QOS)  # both objects in each message: it is latched whole

    def publish(self, res: ActionResult) -> None:
        """Poses and TF first (what an operator or a planner waits for), then particles, contacts and markers."""
        stamp = to_time(res.stamp_ns)
        estimates = (("tool", res.tool), ("probe", res.probe))
        transforms = []
        for k, (obj, est) in enumerate(estimates):
            self.pose[obj].publish(estimate_pose(est, stamp, self.frames[k]))
            transforms.append(transform_msg(se2_to_matrix(est.mean), stamp, self.frames[k], self.child_frames[k]))
        self.tf.publish(tf_message(transforms))
        markers = MarkerArray()
        for k, (obj, est) in enumerate(estimates):
            frame = self.frames[k]
            cloud = particle_cloud(est, stamp, frame, obj)
            self.cloud[obj].publish(cloud)
            self.pose_array[obj].publish(pose_array(cloud.header, est.poses))
            contacts = contact_particles(est, stamp, frame, obj)
            self.contacts[obj].publish(contacts)
            mesh = self.mesh_markers[k]  # built once at configure (thousands of points): only its stamp changes
            mesh.header.stamp = stamp
            markers.markers.append(mesh)
            if len(est.contacts.weights):
                arrows = contact_arrows(
                    contacts.header,
                    f"{obj}_contacts",
                    est.contacts.points_ee,
                    est.contacts.forces_ee,
                    est.contacts.weights,
                )
                markers.markers += arrows
        self.markers.publish(markers)

    def clear_markers(self) -> None:
        """Delete every marker drawn so far (a new estimation)."""
        self.markers.publish(delete_all())
