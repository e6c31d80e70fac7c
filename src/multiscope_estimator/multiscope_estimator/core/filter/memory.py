"""The filter's memory of earlier pokes (L_M's contact clouds, Eq. 8) and the capped greedy pair selection."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass
class Memory:
    """Contact clouds per object (EE frame) per past action, and which actions were dropped."""

    clouds: list[tuple[Array, Array, Array, Array]] = field(default_factory=list)  # (tool pts, w, probe pts, w)
    dropped: list[bool] = field(default_factory=list)

    def cloud(self, obj: int, summed: bool) -> tuple[Array, Array]:
        """Points and weights of the kept actions; each action's weights sum to 1 (``summed``, Eq. 8) or to 1 / k."""
        kept = [c for c, d in zip(self.clouds, self.dropped, strict=True) if not d]
        if not kept:
            return np.zeros((0, 3)), np.zeros(0)
        pts = np.concatenate([c[2 * obj] for c in kept])
        w = np.concatenate([c[2 * obj + 1] for c in kept]) / (1 if summed else len(kept))
        return pts, w


def capped(
    ranked: NDArray[np.intp], tool_rows: NDArray[np.intp], probe_rows: NDArray[np.intp], cap: int, n: int
) -> NDArray[np.intp]:
    """The first ``n`` of ``ranked`` in which no tool or probe row occurs more than ``cap`` times, taken greedily.

    ``ranked``: positions, best first. A sequential rule, so a short loop (over at most a few times n positions).
    """
    used_t: dict[int, int] = {}
    used_p: dict[int, int] = {}
    taken = []
    for k in ranked:
        t, p = int(tool_rows[k]), int(probe_rows[k])
        if used_t.get(t, 0) < cap and used_p.get(p, 0) < cap:
            used_t[t] = used_t.get(t, 0) + 1
            used_p[p] = used_p.get(p, 0) + 1
            taken.append(k)
            if len(taken) == n:
                break
    return np.asarray(taken, dtype=np.intp)
