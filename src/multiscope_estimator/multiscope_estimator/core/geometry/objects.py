"""Object models: a mesh in the object's own frame, its SDF grid, and dense surface samples with inward normals.

``load_object(name_or_path)`` accepts a built-in name (see ``shapes.BUILTIN_OBJECTS``) or any STL/OBJ/PLY path.
Derived data (the SDF grid) is cached on disk as ``.npz`` (never pickles) keyed by the SHA-256 of the mesh's
vertices and faces and the grid settings, under ``$MULTISCOPE_CACHE`` or ``~/.cache/multiscope``.
"""

from __future__ import annotations

import hashlib
import logging
import os
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from multiscope_estimator.core.common.errors import ModelError
from multiscope_estimator.core.geometry.sdf import SdfGrid, build_sdf_grid
from multiscope_estimator.core.geometry.shapes import BUILTIN_OBJECTS
from multiscope_estimator.core.geometry.snap import SnapTable, build_snap_table

Array = NDArray[np.float64]
LOG = logging.getLogger(__name__)
MESH_SUFFIXES = (".stl", ".obj", ".ply")
# Limits on a user's mesh, checked before and right after parsing so a huge file is refused in one line instead of
# filling memory: a binary STL of 10^6 triangles is 50 MB (ASCII about 250 MB); building the model of a
# 2 x 10^5-triangle mesh takes a few seconds and well under 1 GB (``multiscope benchmark mesh``).
MAX_MESH_FILE_BYTES = 300_000_000
MAX_TRIANGLES = 1_000_000
# The CPF's snapping table (``snap.py``): voxel edge about the samples' spacing, margin past the largest CLP step.
SNAP_SPACING = 0.5e-3
SNAP_PADDING = 6e-3


@dataclass(frozen=True)
class ObjectModel:
    """A rigid object model in its own frame (m).

    Attributes:
        name: built-in name or mesh file stem.
        mesh: the triangle mesh.
        sdf: signed-distance grid (negative inside).
        surface_points: (M, 3) dense even-ish surface samples, m.
        surface_normals: (M, 3) inward unit normals at those samples.
        watertight: whether the mesh is watertight (the SDF's sign is less certain where it is not).

    """

    name: str
    mesh: trimesh.Trimesh
    sdf: SdfGrid
    surface_points: Array
    surface_normals: Array
    watertight: bool
    _tree: cKDTree

    def nearest_surface(self, points: Array) -> tuple[Array, Array]:
        """Snap ``points`` (..., 3) to the nearest surface sample; returns (points, inward normals) of that shape."""
        pts = np.asarray(points, dtype=np.float64)
        _, idx = self._tree.query(pts.reshape(-1, 3))
        return self._samples(idx, pts.shape)

    def snap_surface(self, points: Array) -> tuple[Array, Array]:
        """``nearest_surface`` to within half a voxel diagonal (``snap.SnapTable``, about 100x faster); same shapes."""
        pts = np.asarray(points, dtype=np.float64)
        table = self._snap_table
        flat = pts.reshape(-1, 3)
        idx = self._tree.query(flat)[1] if table is None else table.lookup(flat, self._tree)
        return self._samples(idx, pts.shape)

    def thinned_surface_points(self, cell_m: float) -> Array:
        """The surface samples thinned to the first of each cube of edge ``cell_m`` (m) they fall in, in order.

        Cached per edge. A cube grid rather than a stride: every 2nd sample leaves holes of 1.2 mm on the probe,
        cubes of 0.8 mm keep every sample within 0.95 mm of a kept one at 0.38x the count.
        """
        if cell_m not in self._thinned:
            cells = np.floor(self.surface_points / cell_m).astype(np.int64)
            first = np.unique(cells, axis=0, return_index=True)[1]
            self._thinned[cell_m] = self.surface_points[np.sort(first)]
        return self._thinned[cell_m]

    @cached_property
    def _thinned(self) -> dict[float, Array]:
        return {}

    def _samples(self, idx: NDArray[np.intp], shape: tuple[int, ...]) -> tuple[Array, Array]:
        return self.surface_points[idx].reshape(shape), self.surface_normals[idx].reshape(shape)

    @cached_property
    def _snap_table(self) -> SnapTable | None:
        """Built on first use (a second or two), cached on disk keyed by the samples (``_cache_dir``)."""
        h = hashlib.sha256(np.ascontiguousarray(self.surface_points).tobytes())
        h.update(np.array([SNAP_SPACING, SNAP_PADDING]).tobytes())
        cache_file = _cache_dir() / f"snap-{h.hexdigest()[:32]}.npz"
        if cache_file.is_file():
            try:
                with np.load(cache_file, allow_pickle=False) as data:
                    return SnapTable(data["origin"], float(data["spacing"]), data["index"])
            except (OSError, ValueError, KeyError):
                LOG.warning("ignoring unreadable snap cache %s", cache_file)
        table = build_snap_table(self.surface_points, self._tree, SNAP_SPACING, SNAP_PADDING)
        if table is not None:
            _write_npz(cache_file, origin=table.origin, spacing=table.spacing, index=table.index)
        return table


def _cache_dir() -> Path:
    return Path(os.environ.get("MULTISCOPE_CACHE", Path.home() / ".cache" / "multiscope"))


def _write_npz(path: Path, **arrays: object) -> None:
    """Write a cache file atomically (a temporary beside it, then a rename); a failure is logged, not raised."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, **arrays)  # type: ignore[arg-type]
        tmp.replace(path)
    except OSError:
        LOG.warning("cannot write cache %s", path)


def _mesh_key(mesh: trimesh.Trimesh, resolution: float, padding: float) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    h.update(np.array([resolution, padding, 3.0]).tobytes())  # 3.0: SDF construction version (libigl)
    return h.hexdigest()[:32]


def load_mesh(name_or_path: str) -> trimesh.Trimesh:
    """A built-in object by name or a mesh file; raises ``ModelError`` with a one-line reason."""
    if name_or_path in BUILTIN_OBJECTS:
        return BUILTIN_OBJECTS[name_or_path]()
    path = Path(name_or_path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        known = ", ".join(sorted(BUILTIN_OBJECTS))
        msg = f"unknown object {name_or_path!r}: not a built-in ({known}) nor a .stl/.obj/.ply path"
        raise ModelError(msg)
    if not path.is_file():
        raise ModelError(f"mesh file not found: {path}")
    size = path.stat().st_size
    if size > MAX_MESH_FILE_BYTES:
        raise ModelError(f"mesh file {path} is {size / 1e6:.0f} MB (at most {MAX_MESH_FILE_BYTES / 1e6:.0f} MB)")
    try:
        loaded = trimesh.load(path, force="mesh")
    except Exception as err:  # trimesh raises many types for bad files
        raise ModelError(f"cannot read mesh {path}: {err}") from err
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise ModelError(f"mesh {path} has no triangles")
    if len(loaded.faces) > MAX_TRIANGLES:
        raise ModelError(f"mesh {path} has {len(loaded.faces):,} triangles (at most {MAX_TRIANGLES:,}); decimate it")
    if not np.isfinite(loaded.vertices).all():
        raise ModelError(f"mesh {path} has NaN or infinite vertices")
    return loaded


def tip_point(mesh: trimesh.Trimesh, band: float = 0.5e-3) -> Array:
    """The object's tip in its frame (m): the centre of the vertices within ``band`` of its largest z.

    By the object convention (+z out of the gripper along the long axis) this is where a probe touches with its tip;
    for the built-in probe it is ``shapes.PROBE_TIP_OBJ``.
    """
    verts = np.asarray(mesh.vertices, dtype=np.float64)
    top = verts[verts[:, 2] >= verts[:, 2].max() - band]
    lo, hi = top.min(axis=0), top.max(axis=0)
    return np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, verts[:, 2].max()])


def build_object(
    mesh: trimesh.Trimesh,
    name: str,
    resolution: float = 1e-3,
    padding: float = 0.02,
    surface_spacing: float = 0.5e-3,
    seed: int = 0,
    use_cache: bool = True,
) -> ObjectModel:
    """Build an ``ObjectModel`` from a mesh (object frame, m).

    Args:
        mesh: the object's triangle mesh.
        name: a label for logs and outputs.
        resolution: SDF voxel edge, m.
        padding: SDF grid margin around the mesh bounds, m.
        surface_spacing: approximate spacing of the surface samples used for CLPs and snapping, m.
        seed: seed of the surface sampling (model construction is deterministic for a given seed).
        use_cache: read and write the SDF grid cache.

    """
    if resolution <= 0 or padding < 0 or surface_spacing <= 0:
        raise ModelError("resolution and surface_spacing must be > 0 and padding >= 0")
    if mesh.area <= 0:
        raise ModelError(f"mesh {name!r} has zero area")
    if not mesh.is_watertight:
        LOG.warning("mesh %r is not watertight: inside test by winding number, SDF sign is approximate at holes", name)
    rng = np.random.default_rng(seed)
    key = _mesh_key(mesh, resolution, padding)
    cache_file = _cache_dir() / f"sdf-{key}.npz"
    sdf: SdfGrid | None = None
    if use_cache and cache_file.is_file():
        try:
            with np.load(cache_file, allow_pickle=False) as data:
                sdf = SdfGrid(data["origin"], float(data["resolution"]), data["values"])
        except (OSError, ValueError, KeyError):
            LOG.warning("ignoring unreadable SDF cache %s", cache_file)
    if sdf is None:
        sdf = build_sdf_grid(mesh, resolution, padding)
        if use_cache:
            _write_npz(cache_file, origin=sdf.origin, resolution=sdf.resolution, values=sdf.values)
    n_surface = int(min(400_000, max(2_000, mesh.area / surface_spacing**2)))
    points, face_idx = trimesh.sample.sample_surface_even(mesh, n_surface, seed=int(rng.integers(2**31)))
    normals = -np.asarray(mesh.face_normals[face_idx], dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    return ObjectModel(
        name=name,
        mesh=mesh,
        sdf=sdf,
        surface_points=points,
        surface_normals=normals,
        watertight=bool(mesh.is_watertight),
        _tree=cKDTree(points),
    )


def load_object(name_or_path: str, resolution: float = 1e-3, use_cache: bool = True) -> ObjectModel:
    """Load a built-in object or a mesh file and build its model (see ``build_object``)."""
    mesh = load_mesh(name_or_path)
    name = name_or_path if name_or_path in BUILTIN_OBJECTS else Path(name_or_path).stem
    return build_object(mesh, name, resolution=resolution, use_cache=use_cache)
