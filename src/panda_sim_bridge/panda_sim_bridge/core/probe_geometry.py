"""The probe's planning geometry, pure functions of the meshes and poses.

Where its EE must be to touch a tool point, its support point along a direction, how deep its body would pass into
the tool, and its flank samples.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from multiscope_estimator.core.geometry.sdf import signed_distance

Array = NDArray[np.float64]


def frame_on(z: Array) -> Array:
    """A rotation (3, 3) whose third column is the unit vector ``z`` (the first column as level as possible)."""
    z = z / np.linalg.norm(z)
    ref = np.array([0.0, 0.0, -1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = ref - (ref @ z) * z
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def probe_ee_target(
    w_T_tool: Array,
    point_obj: Array,
    normal_out_obj: Array,
    roll: float,
    tip_obj: Array,
    ee_T_probe: Array,
    probe_contact: tuple[Array, Array] | None = None,
) -> Array:
    """World pose (4, 4) of the probe arm's EE that puts the probe on the tool point ``point_obj`` (tool frame).

    Without ``probe_contact`` the probe touches with its tip ``tip_obj``, its axis along the tool's inward normal.
    With ``probe_contact = (point, outward normal)`` on the probe (probe frame, e.g. a point on its flank) the probe
    is turned so that its outward normal there opposes the tool's; ``roll`` turns it about the contact normal.
    ``w_T_tool``: the tool's world pose; ``ee_T_probe``: the probe's in-hand pose (4, 4).
    """
    point_w = w_T_tool[:3, :3] @ point_obj + w_T_tool[:3, 3]
    into_tool = -(w_T_tool[:3, :3] @ normal_out_obj)
    into_tool /= np.linalg.norm(into_tool)
    if probe_contact is None:
        local_point, local_dir = tip_obj, np.array([0.0, 0.0, 1.0])  # the tip, pushed along +z
    else:
        local_point, local_dir = np.asarray(probe_contact[0]), np.asarray(probe_contact[1], dtype=np.float64)
        local_dir = local_dir / np.linalg.norm(local_dir)
    # a rotation taking local_dir onto into_tool: a frame built on each, then the roll about into_tool
    rot = frame_on(into_tool) @ Rotation.from_euler("z", roll).as_matrix() @ frame_on(local_dir).T
    w_T_probe = np.eye(4)
    w_T_probe[:3, :3] = rot
    w_T_probe[:3, 3] = point_w - rot @ local_point
    return np.asarray(w_T_probe @ np.linalg.inv(ee_T_probe), dtype=np.float64)


def support_point(probe: trimesh.Trimesh, tip_obj: Array, outward: Array) -> Array:
    """The probe's point (probe frame) furthest along ``outward``: it touches a face whose normal opposes that."""
    verts = np.asarray(probe.vertices, dtype=np.float64)
    point = verts[int(np.argmax(verts @ np.asarray(outward, dtype=np.float64)))].copy()
    point[1] = tip_obj[1]  # on the probe's mid-plane, as its tip is (the mesh is extruded along y)
    return np.asarray(point, dtype=np.float64)


def penetration_depth(
    tool: trimesh.Trimesh, probe_samples: Array, tool_T_probe: NDArray[np.floating[Any]], point_obj: Array
) -> float:
    """Deepest penetration (m) of the probe's samples into the tool at ``tool_T_probe``, 3 mm round the contact ignored.

    ``probe_samples`` (n, 3) probe frame; ``point_obj`` the contact (tool frame).
    """
    pts = probe_samples @ tool_T_probe[:3, :3].T + tool_T_probe[:3, 3]
    far = np.linalg.norm(pts - point_obj, axis=1) > 3e-3
    if not far.any():
        return 0.0
    depth = -signed_distance(tool, pts[far])
    return float(max(0.0, depth.max()))


def flank_samples(probe: trimesh.Trimesh, tip_obj: Array, n: int, seed: int) -> tuple[Array, Array]:
    """Up to ``n`` probe surface points and outward normals (probe frame) for flank contacts.

    On the rim (|normal y| <= 0.3, not the flat sides), clear of the fingers (z > 0.035 m) and at least 5 mm short
    of the tip (a touch there is a tip touch).
    """
    pts, face = trimesh.sample.sample_surface(probe, 20 * n, seed=seed)
    nrm = np.asarray(probe.face_normals[face], dtype=np.float64)
    pts = np.asarray(pts, dtype=np.float64)
    rim = np.abs(nrm[:, 1]) <= 0.3
    ok = np.flatnonzero(rim & (pts[:, 2] > 0.035) & (pts[:, 2] < tip_obj[2] - 5e-3))[:n]
    return pts[ok], nrm[ok]
