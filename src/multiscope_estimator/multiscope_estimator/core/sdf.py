"""Signed-distance grid of a mesh with trilinear lookups and gradient normals.

Sign convention: **negative inside, positive outside** (robotics convention; trimesh's own is the opposite).

Construction: libigl's ``signed_distance`` per grid point, in chunks: the exact distance to the nearest triangle
(AABB tree) with the sign of the generalised winding number (``fast_winding_number``, Barill et al. 2018), inside
where it exceeds 1/2. The winding number is exact for watertight meshes and degrades gracefully on open ones
(holes, missing caps, self-intersections: the usual CAD export). About 1 s for a 1 mm grid of a 12 cm tool, 2 s
at 5 x 10^4 triangles, in bounded memory. (What it replaces: ray parity flips on every hole, and a vote over
several rays kept every hit of every ray in memory, so an open 1.3k-triangle mesh grew past 24 GiB; trimesh's
``proximity.signed_distance`` costs 100-180 us per point, about 20 s per grid.)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import igl
import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.ndimage import map_coordinates

from multiscope_estimator.core.errors import ModelError
from multiscope_estimator.core.se3 import norm3

Array = NDArray[np.float64]
# Largest SDF grid built (voxels): 8 M float64 values are 64 MB; the construction's temporaries (grid points,
# distances, inside flags) stay under about 0.6 GB. A 1 mm grid of a 20 x 20 x 20 cm box is 8 M voxels.
MAX_VOXELS = 8_000_000

_CHUNK = 200_000  # grid points per libigl call (bounds its temporaries: closest points and faces per point)


def signed_distance(mesh: trimesh.Trimesh, points: Array) -> Array:
    """Exact distance to ``mesh`` at ``points`` (N, 3), negative inside by winding number (open meshes too), m."""
    verts = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
    faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    out = np.empty(len(pts))
    for s in range(0, len(pts), _CHUNK):
        chunk = np.ascontiguousarray(pts[s : s + _CHUNK])
        out[s : s + len(chunk)] = igl.signed_distance(
            chunk, verts, faces, igl.SIGNED_DISTANCE_TYPE_FAST_WINDING_NUMBER
        )[0]
    return out


@dataclass(frozen=True)
class SdfGrid:
    """A regular signed-distance grid.

    Attributes:
        origin: (3,) position of voxel (0, 0, 0) in the object frame, m.
        resolution: voxel edge, m.
        values: (nx, ny, nz) signed distance, m (negative inside).

    """

    origin: Array
    resolution: float
    values: Array

    @property
    def upper(self) -> Array:
        """(3,) position of the last voxel, m."""
        return np.asarray(self.origin + self.resolution * (np.array(self.values.shape) - 1), dtype=np.float64)

    def __call__(self, points: Array) -> Array:
        """Signed distance at ``points`` (..., 3) in the object frame, m, trilinear.

        Outside the grid the value at the nearest grid point plus the distance to the grid box is returned, a
        positive lower bound that keeps growing away from the object.
        """
        pts = np.asarray(points, dtype=np.float64)
        flat = pts.reshape(-1, 3)
        idx = (flat - self.origin) / self.resolution
        vals = map_coordinates(self.values, idx.T, order=1, mode="nearest")
        clamped = np.clip(flat, self.origin, self.upper)
        outside = norm3(flat - clamped)
        return np.asarray((vals + outside).reshape(pts.shape[:-1]), dtype=np.float64)

    @cached_property
    def _gradient_grids(self) -> tuple[Array, ...]:
        """The central-difference gradient of ``values`` per axis, computed once (a grid's worth per call before)."""
        return tuple(np.gradient(self.values, self.resolution))

    def gradient(self, points: Array) -> Array:
        """Unit SDF gradient (outward normal) at ``points`` (..., 3), trilinear over central differences."""
        pts = np.asarray(points, dtype=np.float64)
        idx = ((pts.reshape(-1, 3) - self.origin) / self.resolution).T
        g = np.stack([map_coordinates(gc, idx, order=1, mode="nearest") for gc in self._gradient_grids], axis=-1)
        norm = np.linalg.norm(g, axis=-1, keepdims=True)
        return np.asarray((g / np.maximum(norm, 1e-12)).reshape(pts.shape), dtype=np.float64)


def build_sdf_grid(mesh: trimesh.Trimesh, resolution: float, padding: float) -> SdfGrid:
    """Sample the signed distance of ``mesh`` on a grid of ``resolution`` covering its bounds plus ``padding`` (m).

    Raises ``ModelError`` before allocating anything when the grid would exceed ``MAX_VOXELS``.
    """
    lo = mesh.bounds[0] - padding
    hi = mesh.bounds[1] + padding
    shape = np.ceil((hi - lo) / resolution).astype(int) + 1
    n_voxels = int(np.prod(shape))
    if n_voxels > MAX_VOXELS:  # refuse before any grid memory is allocated
        size_cm = np.round((hi - lo) * 100, 1).tolist()
        msg = (
            f"object too large for a {resolution * 1e3:g} mm SDF grid: {size_cm} cm with padding is {n_voxels:,} "
            f"voxels (at most {MAX_VOXELS:,}); is the mesh in metres?"
        )
        raise ModelError(msg)
    axes = [lo[i] + resolution * np.arange(shape[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    values = signed_distance(mesh, grid).reshape(tuple(shape))
    return SdfGrid(origin=np.asarray(lo, dtype=np.float64), resolution=float(resolution), values=values)
