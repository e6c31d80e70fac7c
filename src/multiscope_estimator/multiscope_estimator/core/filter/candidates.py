"""The scored tool/probe OPP pairs of one SCOPE step, held as per-object OPP rows and a row index per pair.

A step scores all ``n x n`` cross pairs of ``n`` tool and ``n`` probe OPPs, but everything except the pair losses
belongs to one OPP: CLPs, their measurement (``(n, n_clp, ...)`` arrays), eps_Gamma and the object's world pose.
Those are kept once per OPP (``OppRows``) and the pairs only index them, so building, selecting and carrying the
candidates copies O(n) rows instead of O(n^2) (the copies were a tenth of an update at 30 OPPs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.cpf import ClpMeasurement, ClpSet

Array = NDArray[np.float64]
Index = NDArray[np.intp]


@dataclass(frozen=True)
class OppRows:
    """One object's OPPs: poses (m, 3), CLPs and their measurement (m rows), eps_Gamma (m,), w_T_obj (m, 4, 4).

    ``past_clps``: the OPPs' CLPs at each earlier poke (``MultiScopeConfig.past_pokes``; empty otherwise).
    """

    poses: Array
    clps: ClpSet
    meas: ClpMeasurement
    eps: Array
    w_T_obj: Array
    past_clps: tuple[ClpSet, ...] = ()

    def take(self, idx: Index) -> OppRows:
        """The rows ``idx``."""
        past = tuple(c.take(idx) for c in self.past_clps)
        return OppRows(
            self.poses[idx], self.clps.take(idx), self.meas.take(idx), self.eps[idx], self.w_T_obj[idx], past
        )

    @staticmethod
    def concat(a: OppRows, b: OppRows) -> OppRows:
        """The rows of ``a`` followed by those of ``b``."""
        return OppRows(
            poses=np.concatenate([a.poses, b.poses]),
            clps=ClpSet.concat(a.clps, b.clps),
            meas=ClpMeasurement.concat(a.meas, b.meas),
            eps=np.concatenate([a.eps, b.eps]),
            w_T_obj=np.concatenate([a.w_T_obj, b.w_T_obj]),
            past_clps=tuple(ClpSet.concat(x, y) for x, y in zip(a.past_clps, b.past_clps, strict=True)),
        )


@dataclass
class Candidates:
    """K pairs: pair k is (tool row ``rows[0][k]``, probe row ``rows[1][k]``) of ``objects``.

    ``l_c``, ``l_f``, ``l_p`` (K,) are NaN until computed (``PairScores.top`` computes them where they matter);
    ``lb_c``, ``lb_f`` (K,) are their lower bounds (``losses.contact_and_alignment_bounds``); ``l_past`` (K,) the
    weighted terms of the earlier pokes (``MultiScopeConfig.past_pokes``, zero otherwise); ``w_T_ee`` (2, 4, 4)
    the poke's EE poses (every pair of one update shares them).
    """

    objects: tuple[OppRows, OppRows]
    rows: tuple[Index, Index]
    l_c: Array
    l_f: Array
    l_p: Array
    lb_c: Array
    lb_f: Array
    l_past: Array
    w_T_ee: Array

    def __len__(self) -> int:
        return len(self.l_c)

    def poses(self, obj: int) -> Array:
        """(K, 3) the pairs' poses of object ``obj``."""
        return self.objects[obj].poses[self.rows[obj]]

    def eps(self, obj: int) -> Array:
        """(K,) the pairs' eps_Gamma of object ``obj``."""
        return self.objects[obj].eps[self.rows[obj]]

    def clps(self, obj: int) -> ClpSet:
        """The pairs' CLP sets of object ``obj`` (K rows)."""
        return self.objects[obj].clps.take(self.rows[obj])

    def past_clps(self, obj: int) -> list[ClpSet]:
        """The pairs' CLP sets of object ``obj`` at every earlier poke (K rows each)."""
        return [c.take(self.rows[obj]) for c in self.objects[obj].past_clps]

    def take(self, idx: Index) -> Candidates:
        """The pairs ``idx``, keeping only the OPP rows they use."""
        objects, rows = [], []
        for side, r in zip(self.objects, self.rows, strict=True):
            used, inverse = np.unique(r[idx], return_inverse=True)
            objects.append(side.take(used))
            rows.append(inverse.reshape(-1))
        return Candidates(
            objects=(objects[0], objects[1]),
            rows=(rows[0], rows[1]),
            l_c=self.l_c[idx],
            l_f=self.l_f[idx],
            l_p=self.l_p[idx],
            lb_c=self.lb_c[idx],
            lb_f=self.lb_f[idx],
            l_past=self.l_past[idx],
            w_T_ee=self.w_T_ee,
        )

    @staticmethod
    def concat(a: Candidates, b: Candidates) -> Candidates:
        """The pairs of ``a`` followed by those of ``b`` (same poke)."""

        def cat(x: Array, y: Array) -> Array:
            return np.concatenate([x, y])

        offsets = [len(side.poses) for side in a.objects]
        return Candidates(
            objects=(OppRows.concat(a.objects[0], b.objects[0]), OppRows.concat(a.objects[1], b.objects[1])),
            rows=(
                np.concatenate([a.rows[0], b.rows[0] + offsets[0]]),
                np.concatenate([a.rows[1], b.rows[1] + offsets[1]]),
            ),
            l_c=cat(a.l_c, b.l_c),
            l_f=cat(a.l_f, b.l_f),
            l_p=cat(a.l_p, b.l_p),
            lb_c=cat(a.lb_c, b.lb_c),
            lb_f=cat(a.lb_f, b.lb_f),
            l_past=cat(a.l_past, b.l_past),
            w_T_ee=a.w_T_ee,
        )
