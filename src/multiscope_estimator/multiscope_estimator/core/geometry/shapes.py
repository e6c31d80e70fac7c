"""Built-in objects, generated procedurally (no downloads): 2-D outlines in the object x-z plane, extruded along y.

Every object frame has its origin at the nominal grasp point (the centre of the gripped region), +z pointing out of
the gripper along the object's long axis, and y along the finger-closing axis (the extrusion/thickness direction).
Dimensions (m):

- ``wrench``: open-end wrench like the paper's 3D-printed one. Handle 14 mm wide from z=-0.035 to z=0.06, head a
  disc of radius 15 mm centred at z=0.075 with a 12.7 mm wide, 16 mm deep jaw opening along +z; 10 mm thick;
  overall length about 125 mm.
- ``hex_key``: L-shaped key, 6 mm bar, long arm 90 mm along z (z=-0.03..0.06), short arm 30 mm along -x at the top;
  6 mm thick.
- ``pawl``: ratchet pawl, a 12 mm lever z=-0.03..0.05 ending in a hooked tooth 14 mm to +x; 8 mm thick.
- ``gear``: spur gear of 12 teeth (root radius 17 mm, tip radius 21 mm) centred at z=0.04, on a 12 mm wide stem
  from z=-0.025; 8 mm thick.
- ``probe``: graspable probe, 16 mm wide body from z=-0.03 to z=0.03, tapering to a 1 mm radius tip at z=0.075;
  8 mm thick.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import shapely
import trimesh
from shapely.geometry import Point, Polygon, box

MM = 1e-3


def extrude_xz(outline: shapely.Polygon, thickness: float) -> trimesh.Trimesh:
    """Extrude a 2-D outline given in the object (x, z) plane (m) to ``thickness`` (m) centred on y = 0."""
    mesh = trimesh.creation.extrude_polygon(outline, thickness)
    # extrude_polygon builds (X, Y) x [0, h]; rotate +90 deg about x so that X->x, Y->z, Z->-y, then centre on y.
    x_to_x_y_to_z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
    mesh.apply_transform(x_to_x_y_to_z)
    mesh.apply_translation([0.0, thickness / 2.0, 0.0])
    mesh.merge_vertices()
    mesh.fix_normals()
    return mesh


def wrench() -> trimesh.Trimesh:
    """Open-end wrench, 12.7 mm opening, about 125 mm long, 10 mm thick."""
    handle = box(-7 * MM, -35 * MM, 7 * MM, 62 * MM)
    head = Point(0.0, 75 * MM).buffer(15 * MM, quad_segs=16)
    slot = box(-6.35 * MM, 75 * MM - 1 * MM, 6.35 * MM, 100 * MM)
    outline = shapely.difference(shapely.union(handle, head), slot)
    return extrude_xz(outline, 10 * MM)


def hex_key() -> trimesh.Trimesh:
    """L-shaped hex key, 6 mm bar."""
    long_arm = box(-3 * MM, -30 * MM, 3 * MM, 60 * MM)
    short_arm = box(-30 * MM, 54 * MM, 3 * MM, 60 * MM)
    return extrude_xz(shapely.union(long_arm, short_arm), 6 * MM)


def pawl() -> trimesh.Trimesh:
    """Ratchet pawl: a lever with a hooked tooth."""
    lever = box(-6 * MM, -30 * MM, 6 * MM, 50 * MM)
    tooth = Polygon([(6 * MM, 38 * MM), (20 * MM, 44 * MM), (20 * MM, 50 * MM), (6 * MM, 50 * MM)])
    return extrude_xz(shapely.union(lever, tooth), 8 * MM)


def gear(n_teeth: int = 12) -> trimesh.Trimesh:
    """Spur gear on a stem."""
    centre = np.array([0.0, 40 * MM])
    r_root, r_tip = 17 * MM, 21 * MM
    pts = []
    for k in range(n_teeth):
        a0 = 2 * np.pi * k / n_teeth
        step = 2 * np.pi / n_teeth
        for frac, r in ((0.0, r_root), (0.2, r_tip), (0.5, r_tip), (0.7, r_root)):
            a = a0 + frac * step
            pts.append(centre + r * np.array([np.cos(a), np.sin(a)]))
    wheel = Polygon(pts)
    stem = box(-6 * MM, -25 * MM, 6 * MM, 30 * MM)
    return extrude_xz(shapely.union(wheel, stem), 8 * MM)


def probe() -> trimesh.Trimesh:
    """Graspable probe with a rounded tip at z = 0.075 m."""
    body = box(-8 * MM, -30 * MM, 8 * MM, 30 * MM)
    taper = Polygon([(-8 * MM, 30 * MM), (8 * MM, 30 * MM), (1 * MM, 74 * MM), (-1 * MM, 74 * MM)])
    tip = Point(0.0, 74 * MM).buffer(1 * MM, quad_segs=8)
    return extrude_xz(shapely.union_all([body, taper, tip]), 8 * MM)


PROBE_TIP_OBJ = np.array([0.0, 0.0, 75 * MM])
"""The probe's tip in its object frame, m."""

BUILTIN_OBJECTS: dict[str, Callable[[], trimesh.Trimesh]] = {
    "wrench": wrench,
    "hex_key": hex_key,
    "pawl": pawl,
    "gear": gear,
    "probe": probe,
}
