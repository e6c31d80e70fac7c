"""Signed-distance grid of a mesh with trilinear lookups and gradient normals.

Sign convention: **negative inside, positive outside** (robotics convention; trimesh's own is the opposite).

Construction (why not ``trimesh.proximity.signed_distance``: it costs 100-180 us per point, about 20 s for a 1 mm
grid of a 12 cm tool):
- unsigned distance: nearest neighbour in a scipy cKDTree over a dense even sampling of the surface (spacing
  ``resolution / 4``). Its error is at most about half the sample spacing at the surface and shrinks quadratically
  away from it; against trimesh's exact distance tests bound it against the exact distance of a box.
- inside test: ``mesh.contains`` (ray parity) for watertight meshes; for meshes that are not watertight, a majority
  vote of ray parity along three skewed directions, which tolerates small holes that flip a single ray's parity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.ndimage import map_coordinates
from scipy.spatial import cKDTree

Array = NDArray[np.float64]

_VOTE_DIRECTIONS = np.array([[0.5773, 0.5774, 0.5773], [-0.6, 0.64, 0.48], [0.36, -0.48, 0.8]])


def inside_by_ray_vote(mesh: trimesh.Trimesh, points: Array) -> NDArray[np.bool_]:
    """Inside test robust to small holes: majority of ray-parity votes along three fixed skewed directions."""
    votes = np.zeros(len(points), dtype=np.int64)
    for direction in _VOTE_DIRECTIONS:
        d = direction / np.linalg.norm(direction)
        dirs = np.broadcast_to(d, points.shape)
        _, ray_idx = mesh.ray.intersects_id(points, dirs, multiple_hits=True, return_locations=False)[:2]
        hits = np.bincount(np.asarray(ray_idx, dtype=np.int64), minlength=len(points))
        votes += hits % 2
    return np.asarray(votes >= 2)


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
        outside = np.linalg.norm(flat - clamped, axis=1)
        return np.asarray((vals + outside).reshape(pts.shape[:-1]), dtype=np.float64)

    def gradient(self, points: Array) -> Array:
        """Unit SDF gradient (outward normal) at ``points`` (..., 3), trilinear over central differences."""
        pts = np.asarray(points, dtype=np.float64)
        idx = ((pts.reshape(-1, 3) - self.origin) / self.resolution).T
        grads = np.gradient(self.values, self.resolution)
        g = np.stack([map_coordinates(gc, idx, order=1, mode="nearest") for gc in grads], axis=-1)
        norm = np.linalg.norm(g, axis=-1, keepdims=True)
        return np.asarray((g / np.maximum(norm, 1e-12)).reshape(pts.shape), dtype=np.float64)


def build_sdf_grid(
    mesh: trimesh.Trimesh,
    resolution: float,
    padding: float,
    rng: np.random.Generator,
) -> SdfGrid:
    """Sample the signed distance of ``mesh`` on a grid of ``resolution`` covering its bounds plus ``padding`` (m)."""
    lo = mesh.bounds[0] - padding
    hi = mesh.bounds[1] + padding
    shape = np.ceil((hi - lo) / resolution).astype(int) + 1
    axes = [lo[i] + resolution * np.arange(shape[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    spacing = resolution / 4.0
    n_samples = int(min(2_000_000, max(20_000, mesh.area / spacing**2)))
    samples, _ = trimesh.sample.sample_surface(mesh, n_samples, seed=int(rng.integers(2**31)))
    dist, _ = cKDTree(samples).query(grid, workers=-1)
    inside = mesh.contains(grid) if mesh.is_watertight else inside_by_ray_vote(mesh, grid)
    values = np.where(inside, -dist, dist).reshape(tuple(shape))
    return SdfGrid(origin=np.asarray(lo, dtype=np.float64), resolution=float(resolution), values=values)
