"""Analytic pokes (``core/sensing/synthetic.py``): only pokes a probe can make."""

from __future__ import annotations

import igl
import numpy as np
import pytest

from multiscope_estimator.core.geometry.objects import load_object
from multiscope_estimator.core.geometry.se3 import rot_y
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.sensing.synthetic import in_plane_angle, poke_points, probe_clear


def _probe_inside_tool(points: np.ndarray, normals: np.ndarray, back_m: float) -> np.ndarray:
    """Whether any probe surface sample (all of them) lies inside the tool mesh, (n,).

    The probe is held in the plane with its tip's end ``back_m`` out along the outward normal from each point;
    libigl's winding number on the tool's mesh itself, not the SDF grid ``probe_clear`` reads.
    """
    tool = load_object("wrench").mesh
    verts, faces = np.asarray(tool.vertices, dtype=np.float64), np.asarray(tool.faces, dtype=np.int64)
    local = load_object("probe").surface_points - PROBE_TIP_OBJ
    out = []
    for angle, point, normal in zip(in_plane_angle(normals), points, normals, strict=True):
        placed = local @ rot_y(angle).T + point + back_m * normal
        out.append(bool((igl.fast_winding_number(verts, faces, np.ascontiguousarray(placed)) > 0.5).any()))
    return np.array(out)


def test_probe_clear_keeps_the_points_a_probe_can_touch() -> None:
    """Among 300 side points of the wrench, ``probe_clear`` rejects those where the probe's body would pass through
    the wrench (about one in six: inside the jaw, across it) and keeps the rest, as libigl's winding number on the
    meshes says with the probe 0.5 mm back from touching; ``poke_points`` with the probe draws only kept ones."""
    tool, probe = load_object("wrench"), load_object("probe")
    rng = np.random.default_rng(5)
    outward = -tool.surface_normals
    side = np.flatnonzero((np.abs(outward[:, 1]) < 0.3) & (tool.surface_points[:, 2] > 0.01))
    idx = rng.choice(side, size=300, replace=False)
    points, normals = tool.surface_points[idx], outward[idx]
    clear = probe_clear(tool, probe, points, normals, PROBE_TIP_OBJ)
    inside = _probe_inside_tool(points, normals, 5e-4)
    assert 0.05 < 1.0 - clear.mean() < 0.4  # some points cannot be touched, most can
    assert np.mean(clear == ~inside) >= 0.95
    pts, nrm = poke_points(tool, 5, np.random.default_rng(0), probe=(probe, PROBE_TIP_OBJ))
    assert probe_clear(tool, probe, pts, nrm, PROBE_TIP_OBJ).all()
    assert not _probe_inside_tool(pts, nrm, 5e-4).any()
    with pytest.raises(ValueError, match=r"401 poke points asked of a tool with \d+ side points a probe can touch"):
        poke_points(tool, 401, np.random.default_rng(0), probe=(probe, PROBE_TIP_OBJ))
