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
