"""Joint-state samples of a coupled motion: collected per arm, paired by stamp, thinned for the fit.

The two arms' drivers stamp their joint states independently; a pair is arm 1's sample and arm 2's nearest one in
time when they are within ``tolerance_ns``. Samples taken while the arms move fast pair less well (the EEs move
between the two stamps), so a tight tolerance matters more than many samples; the fit needs tens of well-spread
pairs, so long sessions are thinned evenly to ``max_pairs``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass
class JointSampleLog:
    """Stamped joint positions of both arms, appended as they arrive (stamps must increase per arm)."""

    stamps: tuple[list[int], list[int]] = field(default_factory=lambda: ([], []))
    positions: tuple[list[Array], list[Array]] = field(default_factory=lambda: ([], []))
    rejected: dict[str, int] = field(default_factory=dict)

    def add(self, arm: int, stamp_ns: int, q: Array) -> bool:
        """Append one sample of ``arm`` (0 or 1); returns False (and counts why) when it is rejected."""
        q = np.asarray(q, dtype=np.float64)
        reason = None
        if not np.isfinite(q).all():
            reason = "joint_state_not_finite"
        elif self.stamps[arm] and stamp_ns <= self.stamps[arm][-1]:
            reason = "stamp_not_increasing"
        elif self.positions[arm] and q.shape != self.positions[arm][0].shape:
            reason = "joint_count_changed"
        if reason is not None:
            self.rejected[reason] = self.rejected.get(reason, 0) + 1
            return False
        self.stamps[arm].append(int(stamp_ns))
        self.positions[arm].append(q)
        return True

    def clear(self) -> None:
        """Forget every sample and counter."""
        for i in (0, 1):
            self.stamps[i].clear()
            self.positions[i].clear()
        self.rejected.clear()

    def counts(self) -> tuple[int, int]:
        """Samples held per arm."""
        return len(self.stamps[0]), len(self.stamps[1])

    def pairs(self, tolerance_ns: int, max_pairs: int) -> tuple[Array, Array, Array]:
        """Time-paired ``(stamps (N,), q1 (N, n), q2 (N, n))``, thinned evenly to at most ``max_pairs``."""
        if tolerance_ns <= 0 or max_pairs < 1:
            raise ValueError("tolerance_ns and max_pairs must be positive")
        if not self.stamps[0] or not self.stamps[1]:
            return np.zeros(0), np.zeros((0, 0)), np.zeros((0, 0))
        t1, t2 = np.asarray(self.stamps[0]), np.asarray(self.stamps[1])
        right = np.clip(np.searchsorted(t2, t1), 0, len(t2) - 1)
        left = np.clip(right - 1, 0, len(t2) - 1)
        nearest = np.where(np.abs(t2[left] - t1) <= np.abs(t2[right] - t1), left, right)
        ok = np.flatnonzero(np.abs(t2[nearest] - t1) <= tolerance_ns)
        if len(ok) > max_pairs:
            ok = ok[np.linspace(0, len(ok) - 1, max_pairs).round().astype(int)]
        q1 = np.stack([self.positions[0][i] for i in ok]) if len(ok) else np.zeros((0, 0))
        q2 = np.stack([self.positions[1][j] for j in nearest[ok]]) if len(ok) else np.zeros((0, 0))
        return t1[ok].astype(np.float64), q1, q2
