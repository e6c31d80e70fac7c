"""Where the probe arm's EE must be for the probe to touch a point, and the probe's support point along a direction.

Pure functions of a mesh and poses, shared by the poke executor (``multiscope_bringup.executor``, which plans from
the estimates) and the simulator's own planners (``panda_sim_bridge``, which plan from the truth).
"""

from __future__ import annotations

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

Array = NDArray[np.float64]


def frame_on(z: Array) -> Array:
    """A rotation (3, 3) whose third column is the unit vector ``z`` (the first column as level as possible)."""
    z = z / np.linalg.norm(z)
    ref = np.array([0.0, 0.0, -1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = ref - (ref @ z) * z
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def probe_ee_along(
    point_w: Array,
    push_w: Array,
    roll: float,
    tip_obj: Array,
    ee_T_probe: Array,
    probe_contact: tuple[Array, Array] | None = None,
) -> Array:
    """World pose (4, 4) of the probe arm's EE that puts the probe's touching point on ``point_w`` (m, world).

    The probe pushes along ``push_w`` (world, any length). Without ``probe_contact`` it touches with its tip
    ``tip_obj`` (probe frame), its +z axis along the push; with ``probe_contact = (point, outward direction)`` (probe
    frame) it touches with that point, the outward direction turned onto the push. ``roll`` (rad) turns the probe
    about the push. ``ee_T_probe``: the probe's in-hand pose (4, 4).
    """
    push = np.asarray(push_w, dtype=np.float64)
    push = push / np.linalg.norm(push)
    if probe_contact is None:
        local_point, local_dir = np.asarray(tip_obj, dtype=np.float64), np.array([0.0, 0.0, 1.0])
    else:
        local_point, local_dir = np.asarray(probe_contact[0]), np.asarray(probe_contact[1], dtype=np.float64)
        local_dir = local_dir / np.linalg.norm(local_dir)
    # a rotation taking local_dir onto the push: a frame built on each, then the roll about the push
    rot = frame_on(push) @ Rotation.from_euler("z", roll).as_matrix() @ frame_on(local_dir).T
    w_T_probe = np.eye(4)
    w_T_probe[:3, :3] = rot
    w_T_probe[:3, 3] = np.asarray(point_w, dtype=np.float64) - rot @ local_point
    return np.asarray(w_T_probe @ np.linalg.inv(ee_T_probe), dtype=np.float64)


def probe_ee_target(
    w_T_tool: Array,
    point_obj: Array,
    normal_out_obj: Array,
    roll: float,
    tip_obj: Array,
    ee_T_probe: Array,
    probe_contact: tuple[Array, Array] | None = None,
) -> Array:
    """``probe_ee_along`` onto a tool point ``point_obj`` (tool frame), pushing along its inward normal.

    ``w_T_tool``: the tool's world pose; ``normal_out_obj``: the tool's outward normal there (tool frame).
    """
    point_w = w_T_tool[:3, :3] @ point_obj + w_T_tool[:3, 3]
    into_tool = -(w_T_tool[:3, :3] @ normal_out_obj)
    return probe_ee_along(point_w, into_tool, roll, tip_obj, ee_T_probe, probe_contact)


def support_point(probe: trimesh.Trimesh, tip_obj: Array, outward: Array) -> Array:
    """The probe's point (probe frame) furthest along ``outward``: it touches a face whose normal opposes that."""
    verts = np.asarray(probe.vertices, dtype=np.float64)
    point = verts[int(np.argmax(verts @ np.asarray(outward, dtype=np.float64)))].copy()
    point[1] = tip_obj[1]  # on the probe's mid-plane, as its tip is (the mesh is extruded along y)
    return np.asarray(point, dtype=np.float64)
