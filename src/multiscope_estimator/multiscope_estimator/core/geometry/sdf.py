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

from multiscope_estimator.core.common.errors import ModelError
from multiscope_estimator.core.common.jit import contiguous, kernel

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


@kernel("Tuple((int64, float64, float64))(float64, float64, float64, int64)")
def _axis(p: float, origin: float, resolution: float, n: int) -> tuple[int, float, float]:
    """One axis of a lookup: the lower voxel index, the fraction towards the next, and the distance beyond the grid.

    The coordinate is held to the grid (``mode="nearest"`` of scipy.ndimage: the edge value beyond it).
    """
    upper = origin + resolution * (n - 1)
    x = min(max((p - origin) / resolution, 0.0), n - 1.0)
    base = min(int(np.floor(x)), max(n - 2, 0))
    return base, x - base, p - min(max(p, origin), upper)


@kernel("float64(float64[:, :, ::1], int64, int64, int64, float64, float64, float64)")
def _interpolate(values: Array, x0: int, y0: int, z0: int, fx: float, fy: float, fz: float) -> float:
    """Trilinear ``values`` in the cell of lower corner (x0, y0, z0) at fractions (fx, fy, fz) towards the next."""
    nx, ny, nz = values.shape
    x1, y1, z1 = min(x0 + 1, nx - 1), min(y0 + 1, ny - 1), min(z0 + 1, nz - 1)
    c00 = values[x0, y0, z0] * (1.0 - fz) + values[x0, y0, z1] * fz
    c01 = values[x0, y1, z0] * (1.0 - fz) + values[x0, y1, z1] * fz
    c10 = values[x1, y0, z0] * (1.0 - fz) + values[x1, y0, z1] * fz
    c11 = values[x1, y1, z0] * (1.0 - fz) + values[x1, y1, z1] * fz
    c0 = c00 * (1.0 - fy) + c01 * fy
    c1 = c10 * (1.0 - fy) + c11 * fy
    return float(c0 * (1.0 - fx) + c1 * fx)


@kernel("void(float64[:, :, ::1], float64[::1], float64, float64[:, ::1], float64[::1], boolean)")
def _trilinear(values: Array, origin: Array, resolution: float, points: Array, out: Array, outside: bool) -> None:
    """Trilinear ``values`` at ``points`` (N, 3) into ``out`` (N,), the grid's edge values held beyond it.

    As ``scipy.ndimage.map_coordinates(values, (points - origin).T / resolution, order=1, mode="nearest")``; with
    ``outside``, plus the distance from each point to the grid's box. A compiled loop: map_coordinates' general
    spline machinery was most of an SDF lookup, and the filter makes thousands of lookups of a few hundred points
    per poke. A non-finite point gives NaN.
    """
    nx, ny, nz = values.shape
    for i in range(points.shape[0]):
        px, py, pz = points[i, 0], points[i, 1], points[i, 2]
        if not (np.isfinite(px) and np.isfinite(py) and np.isfinite(pz)):
            out[i] = np.nan
            continue
        x0, fx, gx = _axis(px, origin[0], resolution, nx)
        y0, fy, gy = _axis(py, origin[1], resolution, ny)
        z0, fz, gz = _axis(pz, origin[2], resolution, nz)
        value = _interpolate(values, x0, y0, z0, fx, fy, fz)
        out[i] = value + np.sqrt(gx * gx + gy * gy + gz * gz) if outside else value


@kernel(
    "Tuple((float64, float64, float64, float64))(float64[:, :, ::1], float64[:, :, ::1], float64[:, :, ::1], "
    "float64[:, :, ::1], float64[::1], float64, float64, float64, float64)"
)
def value_and_normal(
    values: Array, gx: Array, gy: Array, gz: Array, origin: Array, resolution: float, px: float, py: float, pz: float
) -> tuple[float, float, float, float]:
    """One point's signed distance (``SdfGrid.__call__``) and unit outward normal (``SdfGrid.gradient``), for kernels.

    ``values`` and the gradient grids ``gx, gy, gz`` as ``SdfGrid.kernel_grids`` gives them; the cell is found once
    for all four. NaN for a non-finite point.
    """
    if not (np.isfinite(px) and np.isfinite(py) and np.isfinite(pz)):
        return np.nan, np.nan, np.nan, np.nan
    nx, ny, nz = values.shape
    x0, fx, ox = _axis(px, origin[0], resolution, nx)
    y0, fy, oy = _axis(py, origin[1], resolution, ny)
    z0, fz, oz = _axis(pz, origin[2], resolution, nz)
    d = _interpolate(values, x0, y0, z0, fx, fy, fz) + np.sqrt(ox * ox + oy * oy + oz * oz)
    a = _interpolate(gx, x0, y0, z0, fx, fy, fz)
    b = _interpolate(gy, x0, y0, z0, fx, fy, fz)
    c = _interpolate(gz, x0, y0, z0, fx, fy, fz)
    norm = max(np.sqrt(a * a + b * b + c * c), 1e-12)
    return d, a / norm, b / norm, c / norm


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
        pts = contiguous(points)
        out = np.empty(pts.shape[:-1])
        _trilinear(self._values, self._origin, self.resolution, pts.reshape(-1, 3), out.reshape(-1), True)
        return out

    @cached_property
    def _values(self) -> Array:
        """``values`` as the lookup kernel takes them (``jit.contiguous``)."""
        return contiguous(self.values)

    @cached_property
    def _origin(self) -> Array:
        """``origin`` as the lookup kernel takes it."""
        return contiguous(self.origin)

    @cached_property
    def _gradient_grids(self) -> tuple[Array, ...]:
        """The central-difference gradient of ``values`` per axis, computed once (a grid's worth per call before)."""
        return tuple(contiguous(g) for g in np.gradient(self._values, self.resolution))

    def kernel_grids(self) -> tuple[Array, Array, Array, Array, Array]:
        """``values``, the gradient grids per axis and ``origin`` as kernels take them (``value_and_normal``)."""
        gx, gy, gz = self._gradient_grids
        return self._values, gx, gy, gz, self._origin

    def gradient(self, points: Array) -> Array:
        """Unit SDF gradient (outward normal) at ``points`` (..., 3), trilinear over central differences."""
        pts = contiguous(points)
        flat = pts.reshape(-1, 3)
        by_axis = np.empty((3, len(flat)))  # one contiguous row per gradient grid, written by the kernel
        for axis, grid in enumerate(self._gradient_grids):
            _trilinear(grid, self._origin, self.resolution, flat, by_axis[axis], False)
        g = by_axis.T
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
