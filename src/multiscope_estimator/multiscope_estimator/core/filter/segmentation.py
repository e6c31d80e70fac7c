"""Tool segmentation (paper Algorithm 1) and CLP initialisation.

K-Means over the unique surface normals groups normals into ``n_clusters`` directions; every surface sample is
assigned to its nearest centroid; DBSCAN (``eps``, ``min_samples``) then splits each normal group into spatially
separate faces (e.g. the two jaw faces of a wrench that share a normal). CLP initialisation samples ``n_per_face``
points on every face, so small faces are represented, or (the paper's baseline) uniformly over the surface.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray
from sklearn.cluster import DBSCAN, KMeans

from multiscope_estimator.core.geometry.objects import ObjectModel

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SegmentationConfig:
    """Algorithm 1 parameters: K-Means clusters, DBSCAN eps (m) and min_samples, normal rounding (decimals)."""

    n_clusters: int = 12
    eps: float = 3e-3
    min_samples: int = 5
    normal_decimals: int = 3
    max_points: int = 20_000

    def __post_init__(self) -> None:
        if self.n_clusters < 1 or self.eps <= 0 or self.min_samples < 1 or self.max_points < 100:
            raise ValueError("segmentation needs n_clusters >= 1, eps > 0, min_samples >= 1, max_points >= 100")


@dataclass(frozen=True)
class Segmentation:
    """Faces of an object: ``labels[i]`` is the face of ``points[i]`` (-1: DBSCAN noise, belongs to no face)."""

    points: Array
    normals: Array
    labels: NDArray[np.intp]

    @property
    def n_faces(self) -> int:
        """Number of faces found."""
        return len(self.face_members)

    @cached_property
    def face_members(self) -> tuple[NDArray[np.intp], ...]:
        """The sample indices of each face, in sample order (looked up per CLP draw: found once)."""
        n_faces = int(self.labels.max(initial=-1)) + 1
        return tuple(np.flatnonzero(self.labels == face) for face in range(n_faces))


def segment_tool(model: ObjectModel, config: SegmentationConfig, rng: np.random.Generator) -> Segmentation:
    """Segment ``model``'s surface samples into faces (paper Algorithm 1)."""
    n = len(model.surface_points)
    take = np.sort(rng.choice(n, size=min(n, config.max_points), replace=False))
    points, normals = model.surface_points[take], model.surface_normals[take]
    unique = np.unique(np.round(normals, config.normal_decimals), axis=0)
    k = min(config.n_clusters, len(unique))
    kmeans = KMeans(n_clusters=k, n_init=4, random_state=int(rng.integers(2**31))).fit(unique)
    groups = kmeans.predict(np.round(normals, config.normal_decimals))
    labels = np.full(len(points), -1, dtype=np.intp)
    next_label = 0
    for g in range(k):
        members = np.flatnonzero(groups == g)
        if len(members) == 0:
            continue
        sub = DBSCAN(eps=config.eps, min_samples=config.min_samples).fit_predict(points[members])
        for s in range(sub.max(initial=-1) + 1):
            labels[members[sub == s]] = next_label
            next_label += 1
    return Segmentation(points=points, normals=normals, labels=labels)


def init_clps_by_face(seg: Segmentation, n_per_face: int, n_min: int, rng: np.random.Generator) -> tuple[Array, Array]:
    """CLP seeds: ``n_per_face`` samples on every face, topped up uniformly to at least ``n_min``.

    Returns (points, inward normals), each (max(n_faces * n_per_face, n_min), 3).
    """
    points, normals = init_clp_sets_by_face(seg, n_per_face, n_min, 1, rng)
    return points[0], normals[0]


def init_clp_sets_by_face(
    seg: Segmentation, n_per_face: int, n_min: int, n_sets: int, rng: np.random.Generator
) -> tuple[Array, Array]:
    """``n_sets`` independent seed sets of ``init_clps_by_face`` (one per OPP), drawn set after set.

    Returns (points, inward normals), each (n_sets, max(n_faces * n_per_face, n_min), 3).
    """
    n_faces = seg.n_faces
    extra = max(0, n_min - n_faces * n_per_face)
    if n_per_face == 1:
        # one uniform index per face, then the top-up, for every set in one call: row by row, the draws of a
        # choice of one sample per face (the loop below) in the same order, without its ~15 us per call
        sizes = np.array([len(m) for m in seg.face_members], dtype=np.int64)
        high = np.concatenate([sizes, np.full(extra, len(seg.points), dtype=np.int64)])
        idx = rng.integers(0, np.broadcast_to(high, (n_sets, len(high))))
        if n_faces:
            starts = np.cumsum(sizes) - sizes
            idx[:, :n_faces] = np.concatenate(seg.face_members)[starts + idx[:, :n_faces]]
    else:
        rows = []
        for _ in range(n_sets):
            picks = [rng.choice(m, size=n_per_face, replace=len(m) < n_per_face) for m in seg.face_members]
            top_up = [rng.choice(len(seg.points), size=extra)] if extra else []
            rows.append(np.concatenate([*picks, *top_up]) if picks or top_up else np.zeros(0, dtype=np.intp))
        idx = np.array(rows, dtype=np.intp).reshape(n_sets, -1)
    return seg.points[idx], seg.normals[idx]


def init_clps_uniform(model: ObjectModel, n: int, rng: np.random.Generator) -> tuple[Array, Array]:
    """CLP seeds drawn uniformly over the surface (the original CPFGrasp initialisation)."""
    idx = rng.choice(len(model.surface_points), size=n)
    return model.surface_points[idx], model.surface_normals[idx]
