"""How SCOPE scores its candidate pairs: S_C and S_OPP (Eqs. 6-7), the exact top-n selection, the weights.

The top-n selection is exact by lower bounds (``PairScores.top``); the pairs' importance weights are a Boltzmann
weighting of the scores at ``score_temperature``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter import losses
from multiscope_estimator.core.filter.candidates import Candidates
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.memory import Memory, capped
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import se2_to_matrix

Array = NDArray[np.float64]


class PairScores:
    """The scores of a step's candidate pairs, for the filter's models, settings, probe points and memory."""

    def __init__(
        self,
        models: tuple[ObjectModel, ObjectModel],
        config: MultiScopeConfig,
        probe_points_obj: Array,
        memory: Memory,
    ) -> None:
        self.models = models
        self.config = config
        self.probe_points_obj = probe_points_obj  # (P, 3) probe surface points for L_P, probe frame, m
        self.memory = memory

    def score(self, cand: Candidates, eps_min: list[float], with_memory: bool) -> Array:
        """S_C or S_OPP (Eqs. 6-7) of every pair; computes the pair losses where they are still unknown."""
        self.fill_pair_losses(cand, np.arange(len(cand.l_c)))
        return self.score_per_object(cand, eps_min, with_memory) + self.pair_terms(cand, exact=True)

    def pair_terms(self, cand: Candidates, exact: bool) -> Array:
        """eta_C L_C + eta_F L_F + eta_P L_P per pair; ``exact=False``: a lower bound where a loss is unknown."""
        lw = self.config.losses
        s = np.zeros(len(cand.l_c))
        for use, eta, value, bound in (
            (lw.use_c, lw.eta_c, cand.l_c, cand.lb_c),
            (lw.use_f, lw.eta_f, cand.l_f, cand.lb_f),
            (lw.use_p, lw.eta_p, cand.l_p, np.zeros(len(cand.l_p))),  # L_P >= 0
        ):
            if use:
                s += eta * (value if exact else np.where(np.isnan(value), bound, value))
        return s

    def fill_pair_losses(self, cand: Candidates, idx: NDArray[np.intp]) -> None:
        """L_C, L_F and L_P of the pairs ``idx`` where they are not known yet (in place)."""
        todo = idx[np.isnan(cand.l_c[idx])]
        if len(todo):
            rows = [cand.rows[o][todo] for o in range(2)]
            meas = [cand.objects[o].meas for o in range(2)]
            world = [
                losses.to_world(cand.w_T_ee[o], meas[o].points_ee[rows[o]], meas[o].forces_ee[rows[o]])
                for o in range(2)
            ]
            w = [meas[o].weights[rows[o]] for o in range(2)]
            cand.l_c[todo], cand.l_f[todo] = losses.contact_and_alignment(
                w[0], world[0][0], world[0][1], w[1], world[1][0], world[1][1]
            )
        todo = idx[np.isnan(cand.l_p[idx])]
        if len(todo):  # also when L_P is not scored (ablations): it is reported with the selection
            cfg = self.config
            cand.l_p[todo] = losses.penetration_pairs(
                self.models[0],
                cand.objects[0].w_T_obj[cand.rows[0][todo]],
                self.probe_points_obj,
                cand.objects[1].w_T_obj[cand.rows[1][todo]],
                cfg.pen_depth_tolerance,
                cfg.pen_threshold,
            )

    def top(self, cand: Candidates, eps_min: list[float], with_memory: bool, n: int) -> tuple[NDArray[np.intp], Array]:
        """The ``n`` best pairs by score and their scores, computing the costly pair losses only where needed.

        Exact, by bounds (pruning, not an approximation): L_P >= 0, and L_C, L_F are at least the distances of the
        CLPs' weighted sums (``losses.contact_and_alignment_bounds``), so every pair's score has a cheap lower bound.
        Pairs are taken in order of that bound and their exact losses computed for the first m of them; once the
        n-th best exact score among those is no higher than the bound of the next pair, no other pair can enter the
        top n (else m doubles). The pair count grows as n_opp^2 while exact losses are needed for a few times n_opp,
        so a step costs close to linear in n_opp. Ties are broken by pair index, as a stable sort would.

        With ``max_pairs_per_opp`` c > 0 the n pairs are taken greedily in score order, skipping a pair whose tool
        or probe OPP is already in c taken pairs; the same stopping rule stays exact, since a pair not evaluated
        scores no better than the n-th taken one and so comes after it in the greedy order.
        """
        per_object = self.score_per_object(cand, eps_min, with_memory)
        lower = per_object + self.pair_terms(cand, exact=False)
        order = np.argsort(lower, kind="stable")
        cap = self.config.max_pairs_per_opp
        m = min(len(order), 2 * n)
        while True:
            head = order[:m]
            self.fill_pair_losses(cand, head)
            full = per_object[head] + self.pair_terms(cand, exact=True)[head]
            ranked = np.lexsort((head, full))
            best = ranked[:n] if cap <= 0 else capped(ranked, cand.rows[0][head], cand.rows[1][head], cap, n)
            if m == len(order) or (len(best) == n and full[best[-1]] <= lower[order[m]]):
                return head[best], full[best]
            m = min(len(order), 2 * m)

    def score_per_object(self, cand: Candidates, eps_min: list[float], with_memory: bool) -> Array:
        """The score terms that depend on each object's OPP alone: eta_Gamma L_Gamma and L_M (S_OPP only)."""
        lw = self.config.losses
        s = np.zeros(len(cand.l_c))
        if lw.use_gamma:
            s += lw.eta_gamma * (cand.eps(0) - eps_min[0] + cand.eps(1) - eps_min[1])
        if with_memory and lw.use_m:
            s += cand.l_past if self.config.past_pokes else lw.eta_m * self.memory_loss(cand)
        return s

    def memory_loss(self, cand: Candidates) -> Array:
        """L_M (Eq. 8) per pair: both objects' weighted contact-cloud distances to their surfaces, m.

        Each object's term depends on its own pose only, so it is evaluated once per OPP row (n of them for the
        n x n pairs) and spread over the pairs.
        """
        total = np.zeros(len(cand.l_c))
        for obj in range(2):
            pts, w = self.memory.cloud(obj, self.config.memory_summed)
            if len(pts) == 0:
                continue
            side = cand.objects[obj]
            total += losses.memory(self.models[obj], se2_to_matrix(side.poses), pts, w)[cand.rows[obj]]
        return total

    def pair_weights(self, scores: Array) -> Array:
        """Importance weights (K,), summing to 1, of pairs with ``scores`` (K,)."""
        w = np.exp(-0.5 * (scores - scores.min()) / self.config.score_temperature)
        return np.asarray(w / w.sum(), dtype=np.float64)
