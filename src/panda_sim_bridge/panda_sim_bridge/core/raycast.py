"""The first point where a line meets a mesh: what a probe moving along that line touches first.

One home for the planner's line pokes (``actions.plan_line_action``) and the observability model
(``observability``); trimesh's ray casts do the work.
"""

from __future__ import annotations

import numpy as np
import trimesh
from numpy.typing import NDArray

Array = NDArray[np.float64]


def first_hit(mesh: trimesh.Trimesh, origin: Array, direction: Array) -> tuple[Array, int] | None:
    """The first intersection of the ray ``origin + t direction`` (t > 0, mesh frame) and its face; None: a miss."""
    locations, _, faces = mesh.ray.intersects_location(origin[None], direction[None], multiple_hits=True)
    if len(locations) == 0:
        return None
    first = int(np.argmin((locations - origin) @ direction))
    return np.asarray(locations[first], dtype=np.float64), int(faces[first])


def facing_against(normal: Array, direction: Array) -> Array:
    """``normal`` turned to oppose ``direction``: the outward normal where a line moving along it enters."""
    return -normal if normal @ direction > 0 else normal
