"""``Ranking``: what the next-poke ranking returns (``ranking.rank``), and what the stopping rule reads of it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Ranking:
    """Candidates (K) best first, and whether to stop.

    Points and approach directions in the tool arm's EE frame (m, unit), expected information (nats), the weighted
    fraction of particles the line meets, the stopping decision with its one-line reason, and the objective's score.
    """

    points_ee: Array
    approaches_ee: Array
    information: Array
    hit_fraction: Array
    stop: bool
    reason: str
    score: Array  # what the objective ranks by: ``information`` (nats) or a pose variance reduction (m^2)


def with_shifted_lines(
    points_ee: Array, approaches_ee: Array, offsets_m: tuple[float, ...], first: int
) -> tuple[Array, Array, Array]:
    """The ranking's lines with each of the first ``first`` followed by itself shifted by ``offsets_m`` (m).

    A shift is across the approach in the tool's plane (the EE x-z plane): where a line misses, a cell retries it
    beside itself before the next line, as a guarded move that found nothing is retried, so the recommended
    direction is kept where the estimate is a few cm off. Returns points (m), approaches (unit) and, for each row,
    the index of the ranking's line it came from.
    """
    points, approaches, source = [], [], []
    for k, (point, approach) in enumerate(zip(points_ee, approaches_ee, strict=True)):
        across = np.cross(np.asarray(approach, dtype=np.float64), [0.0, 1.0, 0.0])
        norm = float(np.linalg.norm(across))
        offsets = (0.0, *offsets_m) if k < first and norm > 1e-6 else (0.0,)
        for offset in offsets:
            points.append(np.asarray(point, dtype=np.float64) + (offset / norm if offset else 0.0) * across)
            approaches.append(np.asarray(approach, dtype=np.float64))
            source.append(k)
    return np.asarray(points).reshape(-1, 3), np.asarray(approaches).reshape(-1, 3), np.asarray(source, dtype=np.int64)
