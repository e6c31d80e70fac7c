"""Tool segmentation (paper Algorithm 1) and CLP initialisation.

K-Means over the unique surface normals groups normals into ``n_clusters`` directions; every surface sample is
assigned to its nearest centroid; DBSCAN (``eps``, ``min_samples``) then splits each normal group into spatially
separate faces (e.g. the two jaw faces of a wrench that share a normal). CLP initialisation samples ``n_per_face``
points on every face, so small faces are represented, or (the paper's baseline) uniformly over the surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from sklearn.cluster import DBSCAN, KMeans

from multiscope_estimator.core.objects import ObjectModel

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
        return int(self.labels.max(initial=-1)) + 1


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
    picks: list[NDArray[np.intp]] = []
    for face in range(seg.n_faces):
        members = np.flatnonzero(seg.labels == face)
        picks.append(rng.choice(members, size=n_per_face, replace=len(members) < n_per_face))
    idx = np.concatenate(picks) if picks else np.zeros(0, dtype=np.intp)
    if len(idx) < n_min:
        idx = np.concatenate([idx, rng.choice(len(seg.points), size=n_min - len(idx))])
    return seg.points[idx], seg.normals[idx]


def init_clps_uniform(model: ObjectModel, n: int, rng: np.random.Generator) -> tuple[Array, Array]:
    """CLP seeds drawn uniformly over the surface (the original CPFGrasp initialisation)."""
    idx = rng.choice(len(model.surface_points), size=n)
    return model.surface_points[idx], model.surface_normals[idx]
