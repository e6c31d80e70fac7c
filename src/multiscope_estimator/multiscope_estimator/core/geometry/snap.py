"""Snapping points to the nearest surface sample through a voxel lookup table (the CPF motion model's hot path).

A k-d tree query costs about 1.5 us per point here (``scipy.spatial.cKDTree``, 27k samples), and the CLP motion
model snaps 600 points per object per CPF step: a fifth of an update went into it. The table stores, for every
voxel of edge ``spacing`` around the samples, the index of the sample nearest to the voxel's centre, so a lookup is
one rounding and one gather (about 100x faster). It is approximate by at most the voxel's half-diagonal
(0.43 mm at the default 0.5 mm, about the samples' own spacing): a point is snapped to the sample nearest its
voxel's centre rather than to itself. Points outside the table fall back to the exact tree query. No library
offers a nearest-neighbour lookup table over a fixed point set (k-d trees and ball trees are exact searches).
Built once per object and cached on disk beside the SDF grid (``objects.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

Array = NDArray[np.float64]
# Largest table built (voxels, int32: 32 MB); a larger object keeps the exact tree query alone.
MAX_SNAP_VOXELS = 8_000_000


@dataclass(frozen=True)
class SnapTable:
    """Nearest-sample indices on a voxel grid: ``index[i, j, k]`` for the centre ``origin + spacing * (i, j, k)``."""

    origin: Array
    spacing: float
    index: NDArray[np.int32]

    def lookup(self, points: Array, tree: cKDTree) -> NDArray[np.intp]:
        """Index of the sample nearest each point (N, 3) to within the voxel (exact by ``tree`` outside the table)."""
        ijk = np.rint((points - self.origin) / self.spacing).astype(np.intp)
        shape = np.array(self.index.shape)
        inside = ((ijk >= 0) & (ijk < shape)).all(axis=1)
        out = np.empty(len(points), dtype=np.intp)
        i = ijk[inside]
        out[inside] = self.index[i[:, 0], i[:, 1], i[:, 2]]
        if not inside.all():
            out[~inside] = tree.query(points[~inside])[1]
        return out


def table_shape(samples: Array, spacing: float, padding: float) -> tuple[Array, tuple[int, int, int]]:
    """Origin (3,) and shape of the table covering ``samples`` with ``padding`` m on every side."""
    lo = samples.min(axis=0) - padding
    n = np.ceil((samples.max(axis=0) + padding - lo) / spacing).astype(int) + 1
    return lo, (int(n[0]), int(n[1]), int(n[2]))


def build_snap_table(samples: Array, tree: cKDTree, spacing: float, padding: float) -> SnapTable | None:
    """The table for ``samples`` (N, 3) (``tree`` is their k-d tree); None if it would exceed ``MAX_SNAP_VOXELS``."""
    origin, shape = table_shape(samples, spacing, padding)
    if int(np.prod(shape)) > MAX_SNAP_VOXELS:
        return None
    index = np.empty(shape, dtype=np.int32)
    axes = [origin[a] + spacing * np.arange(shape[a]) for a in range(3)]
    yz = np.stack(np.meshgrid(axes[1], axes[2], indexing="ij"), axis=-1).reshape(-1, 2)
    for i, x in enumerate(axes[0]):  # one x slab at a time: bounded temporaries
        centres = np.column_stack([np.full(len(yz), x), yz])
        index[i] = tree.query(centres, workers=-1)[1].reshape(shape[1], shape[2])
    return SnapTable(origin, spacing, index)
