"""Where a probe moving along a straight line first touches the tool: the true contact of a commanded poke.

Both objects are meshes; the probe translates (its orientation held, as the executor's guarded line holds it).
Under a translation two polyhedra first touch at a vertex of one on a face of the other, or edge on edge: every
vertex of each is cast along the motion onto the other (trimesh's ray casts), with the probe's dense surface samples
added to its vertices so that an edge-on-edge touch is missed by at most their spacing. Written here because
python-fcl's continuous collision of two meshes reports the time of contact but not the contact's point and normal
in a form the contact model needs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from panda_sim_bridge.core.raycast import facing_against

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SweptContact:
    """The first touch: ``distance_m`` along the motion, the point and the tool's outward normal (tool frame)."""

    distance_m: float
    point_tool: Array
    normal_tool: Array


def _first_hit(mesh: trimesh.Trimesh, origins: Array, direction: Array) -> tuple[float, int, Array, int] | None:
    """The nearest hit of the rays from ``origins`` along ``direction`` on ``mesh``: distance, ray, point, face."""
    if len(origins) == 0:
        return None
    dirs = np.ascontiguousarray(np.broadcast_to(direction, origins.shape))
    locs, rays, faces = mesh.ray.intersects_location(origins, dirs, multiple_hits=False)
    if len(rays) == 0:
        return None
    dist = (np.asarray(locs, dtype=np.float64) - origins[rays]) @ direction
    k = int(np.argmin(np.where(dist >= 0.0, dist, np.inf)))
    if not dist[k] >= 0.0:
        return None
    return float(dist[k]), int(rays[k]), np.asarray(locs[k], dtype=np.float64), int(faces[k])


def first_contact(
    tool: trimesh.Trimesh,
    probe: trimesh.Trimesh,
    probe_points: Array,
    tool_T_probe: Array,
    direction_tool: Array,
    max_m: float,
) -> SweptContact | None:
    """The first contact of the probe at ``tool_T_probe`` (4x4) moving along ``direction_tool`` up to ``max_m`` (m).

    ``probe_points`` (n, 3): the probe's vertices and surface samples (probe frame). None: no contact within
    ``max_m`` (a miss). A probe already inside the tool at the start touches at distance 0, at its deepest point.
    """
    d = np.asarray(direction_tool, dtype=np.float64)
    d = d / np.linalg.norm(d)
    rot, trans = tool_T_probe[:3, :3], tool_T_probe[:3, 3]
    pts = probe_points @ rot.T + trans
    inside = tool.contains(pts) if tool.is_watertight else np.zeros(len(pts), dtype=bool)
    if inside.any():
        closest, _, tri = trimesh.proximity.closest_point(tool, pts[inside])  # type: ignore[no-untyped-call]
        k = int(np.argmax(np.linalg.norm(closest - pts[inside], axis=1)))
        normal = facing_against(np.asarray(tool.face_normals[tri[k]], dtype=np.float64), d)
        return SweptContact(0.0, np.asarray(closest[k], dtype=np.float64), normal)
    best: SweptContact | None = None
    hit = _first_hit(tool, pts, d)  # the probe's points onto the tool's faces
    if hit is not None:
        normal = facing_against(np.asarray(tool.face_normals[hit[3]], dtype=np.float64), d)
        best = SweptContact(hit[0], hit[2], normal)
    # the tool's vertices onto the probe's faces, cast backwards in the probe's frame; only those within the probe's
    # reach across the motion (the rest cannot be met)
    verts = np.asarray(tool.vertices, dtype=np.float64)
    centre = pts.mean(axis=0)
    radius = float(np.max(np.linalg.norm((pts - centre) - np.outer((pts - centre) @ d, d), axis=1)))
    rel = verts - centre
    near = np.linalg.norm(rel - np.outer(rel @ d, d), axis=1) <= radius
    probe_T_tool = np.linalg.inv(tool_T_probe)
    origins = verts[near] @ probe_T_tool[:3, :3].T + probe_T_tool[:3, 3]
    back = _first_hit(probe, origins, -(probe_T_tool[:3, :3] @ d))
    if back is not None and (best is None or back[0] < best.distance_m):
        probe_normal = rot @ np.asarray(probe.face_normals[back[3]], dtype=np.float64)
        best = SweptContact(back[0], verts[near][back[1]], facing_against(-probe_normal, d))
    if best is None or best.distance_m > max_m:
        return None
    return best
