"""Standard-type views of an estimate, drawn by RViz and Foxglove without plugins.

- ``geometry_msgs/PoseArray`` of the pose particles (beside the custom ``ParticleCloud`` with its weights);
- ``visualization_msgs/MarkerArray``: each object as a TRIANGLE_LIST that carries its own geometry (no mesh file on
  the estimator's disk), drawn in the object's TF frame at identity and ``frame_locked`` so it follows TF; the
  contact particles as arrows (point, and its force at ``ARROW_M_PER_N``) in the EE frame; ``DELETEALL`` on reset;
- ``diagnostic_msgs/DiagnosticArray`` with the estimator's state and every input counter.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseArray, Vector3
from numpy.typing import NDArray
from visualization_msgs.msg import Marker, MarkerArray

from multiscope_estimator.node.boundary import se2_pose

Array = NDArray[np.float64]
ARROW_M_PER_N = 0.01  # arrow length per newton of contact force
MAX_ARROWS = 20  # the heaviest contact particles drawn per object
MAX_MARKER_TRIANGLES = 20_000  # meshes above are drawn by their convex hull (a marker message stays small)
COLOURS = {"tool": (0.9, 0.5, 0.1, 0.8), "probe": (0.2, 0.4, 0.9, 0.8)}


def point_list(rows: Array) -> list[Point]:
    """geometry_msgs/Point of each row (n, 3), m: the points of markers and of the custom outputs."""
    return [Point(x=float(a), y=float(b), z=float(c)) for a, b, c in rows]


def vector_list(rows: Array) -> list[Vector3]:
    """geometry_msgs/Vector3 of each row (n, 3)."""
    return [Vector3(x=float(a), y=float(b), z=float(c)) for a, b, c in rows]


def pose_array(header: Any, poses: Array) -> PoseArray:
    """PoseArray of in-hand SE(2) poses (x, z, theta) in ``header.frame_id``."""
    msg = PoseArray()
    msg.header = header
    msg.poses = [se2_pose(Pose(), p) for p in poses]
    return msg


def mesh_marker(header: Any, ns: str, marker_id: int, vertices: Array, faces: Any, colour: tuple[float, ...]) -> Marker:
    """A frame-locked TRIANGLE_LIST of a mesh, at identity in ``header.frame_id``."""
    m = Marker()
    m.header, m.ns, m.id = header, ns, marker_id
    m.type, m.action, m.frame_locked = Marker.TRIANGLE_LIST, Marker.ADD, True
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = m.scale.z = 1.0
    m.color.r, m.color.g, m.color.b, m.color.a = colour
    tri = np.asarray(vertices, dtype=np.float64)[np.asarray(faces).reshape(-1)]
    m.points = point_list(tri)
    return m


def marker_geometry(mesh: Any) -> tuple[Array, Any]:
    """Vertices and faces to draw: the mesh, or its convex hull above ``MAX_MARKER_TRIANGLES``."""
    if len(mesh.faces) > MAX_MARKER_TRIANGLES:
        mesh = mesh.convex_hull
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def contact_arrows(header: Any, ns: str, points: Array, forces: Array, weights: Array) -> list[Marker]:
    """ARROW markers of the heaviest contact particles: from the point along its force (EE frame)."""
    out = []
    for k, i in enumerate(np.argsort(-np.asarray(weights))[:MAX_ARROWS]):
        m = Marker()
        m.header, m.ns, m.id = header, ns, k
        m.type, m.action, m.frame_locked = Marker.ARROW, Marker.ADD, True
        m.pose.orientation.w = 1.0
        tail = points[i]
        head = tail + ARROW_M_PER_N * forces[i]
        m.points = point_list(np.stack([tail, head]))
        m.scale.x, m.scale.y, m.scale.z = 0.001, 0.002, 0.003  # shaft and head diameters, head length (m)
        m.color.r, m.color.g, m.color.b, m.color.a = 0.1, 0.8, 0.2, float(0.3 + 0.7 * weights[i] / max(weights))
        out.append(m)
    return out


def delete_all() -> MarkerArray:
    """A MarkerArray that clears every marker of the publisher (sent on reset)."""
    m = Marker()
    m.action = Marker.DELETEALL
    return MarkerArray(markers=[m])


def diagnostics(
    stamp: Any, name: str, state: str, error: str, values: dict[str, Any], rejected: int, hardware_id: str
) -> DiagnosticArray:
    """One DiagnosticStatus: ERROR with ``error``, WARN when inputs were rejected, else OK; counters as values."""
    st = DiagnosticStatus()
    st.name, st.hardware_id = name, hardware_id
    if error:
        st.level, st.message = DiagnosticStatus.ERROR, error
    elif rejected:
        st.level, st.message = DiagnosticStatus.WARN, f"{state}; {rejected} input(s) rejected"
    else:
        st.level, st.message = DiagnosticStatus.OK, state
    st.values = [KeyValue(key=str(k), value=str(v)) for k, v in values.items()]
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = [st]
    return msg
