"""SCOPE (paper Algorithm 2) per action and MultiSCOPE (Algorithm 3) over a sequence of actions.

Objects are indexed 0 = tool, 1 = probe. OPPs are kept as ``n_opp`` tool/probe pairs; every SCOPE step runs
CPFGrasp for each OPP, scores all ``n_opp**2`` cross pairs, keeps the best ``n_opp`` among them and the previous
step's selection ("preventing divergence"), importance-resamples them and applies the shrinking noise model.
Memory: the contact clouds (one per object, in the holding arm's EE frame) get the contacts of action n at the first
step of action n+1, weighted by the consistency score S_C of the un-noised pairs (Eq. 9); if S_C0 > Delta_C S_C-1
the action's memory is dropped and the noise widened for the rest of the action.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core import losses
from multiscope_estimator.core.answers import competing_answers
from multiscope_estimator.core.candidates import Candidates, OppRows
from multiscope_estimator.core.config import MultiScopeConfig
from multiscope_estimator.core.contact_starts import ContactStarts
from multiscope_estimator.core.cpf import ClpMeasurement, ClpSet, run_cpf
from multiscope_estimator.core.grasp import pair_within, sample_valid_grasps, valid_grasps
from multiscope_estimator.core.objects import ObjectModel
from multiscope_estimator.core.polish_problem import PokeData
from multiscope_estimator.core.refine import Refined, refine_pair
from multiscope_estimator.core.resample import effective_sample_size, low_variance_resample
from multiscope_estimator.core.se3 import se2_to_matrix, weighted_se2_mean, wrap_angle
from multiscope_estimator.core.segmentation import (
    Segmentation,
    init_clp_sets_by_face,
    init_clps_uniform,
    segment_tool,
)
from multiscope_estimator.core.sensor import weight_matrix

Array = NDArray[np.float64]
OBJECTS = ("tool", "probe")


@dataclass(frozen=True)
class Poke:
    """One poke as the estimator sees it; index 0 is the tool arm, 1 the probe arm.

    Attributes:
        w_T_ee: (2, 4, 4) world from each arm's EE frame during contact (forward kinematics and base poses).
        wrench_ee: (2, 6) zeroed external wrench on each held object about its EE origin, EE axes, [N; N m].
        wrench_cov: (2, 6, 6) Sigma_m of each wrench (static pre-contact window).
        stamp_ns: measurement time of the poke (end of contact), int ns.

    """

    w_T_ee: Array
    wrench_ee: Array
    wrench_cov: Array
    stamp_ns: int = 0

    def __post_init__(self) -> None:
        if self.w_T_ee.shape != (2, 4, 4) or self.wrench_ee.shape != (2, 6) or self.wrench_cov.shape != (2, 6, 6):
            raise ValueError("Poke needs w_T_ee (2, 4, 4), wrench_ee (2, 6), wrench_cov (2, 6, 6)")
        if not (np.isfinite(self.w_T_ee).all() and np.isfinite(self.wrench_ee).all()):
            raise ValueError("Poke contains NaN or Inf")


@dataclass(frozen=True)
class ContactEstimate:
    """CLPs of one object for the best pair: EE-frame points (n, 3) m, forces (n, 3) N, weights (n,)."""

    points_ee: Array
    forces_ee: Array
    weights: Array


@dataclass(frozen=True)
class ObjectEstimate:
    """Weighted OPPs (n, 3) ``(x, z, theta)`` of one object, their point estimate (3,) and covariance (3, 3)."""

    poses: Array
    weights: Array
    mean: Array
    covariance: Array
    contacts: ContactEstimate


@dataclass(frozen=True)
class ActionResult:
    """Output of one MultiSCOPE update: per-object estimates, per-pair loss terms of the final selection."""

    action_index: int
    stamp_ns: int
    tool: ObjectEstimate
    probe: ObjectEstimate
    pair_losses: dict[str, Array]
    memory_dropped: bool
    duration_s: float
    # diversity of the selection per SCOPE step: "ess" (n_scope_steps,) the effective sample size 1 / sum w^2 of the
    # selected pairs' weights, "parents" (n_scope_steps - 1,) the distinct pairs the resampling kept
    selection: dict[str, Array] = field(default_factory=dict)
    # the polish of the point estimate (``refine.py``): "cost_start", "cost", "evaluations", "seconds", "applied"
    # (1.0 when the means are the polished pair), "retried" (1.0: wider starts were tried), "pokes" (the pokes it
    # fitted), "wrench_offset_rel" (the relative wrench offset its line tolerance allowed), "noise_cost" (the part of
    # "cost" that offset is expected to leave at the truth; 0 without one); empty when it did not run
    refinement: dict[str, float] = field(default_factory=dict)
    # the competing answers (``refine.answer_starts``): pose pairs (M, 6: tool x, z, theta, probe x, z, theta) that
    # explain the pokes (the polish's cost per poke at most its retry bound), the reported estimate first, and their
    # costs (M,); empty where not searched (the default)
    answers: Array = field(default_factory=lambda: np.zeros((0, 6)))
    answer_costs: Array = field(default_factory=lambda: np.zeros(0))


def _transpose(tool: list[ClpSet], probe: list[ClpSet]) -> list[list[ClpSet]]:
    """Per-object lists of CLP sets per earlier poke to one [tool, probe] list per poke."""
    return [[t, p] for t, p in zip(tool, probe, strict=True)]


@dataclass
class _Memory:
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


def _capped(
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


class MultiScope:
    """The MultiSCOPE estimator over a sequence of pokes (stateful wrapper of the stateless pieces)."""

    def __init__(
        self, tool: ObjectModel, probe: ObjectModel, config: MultiScopeConfig, rng: np.random.Generator
    ) -> None:
        self.models = (tool, probe)
        self.config = config
        self.rng = rng
        # the polish's prior-wide starts draw from a child generator (``spawn`` leaves the parent's stream as it
        # is): where they fire, the filter's own particles evolve as without them
        self._global_rng = rng.spawn(1)[0]
        # the competing answers' starts (``refine.answer_starts``) from a second child: they change no estimate
        self._answer_rng = rng.spawn(1)[0]
        self._accepted: Array | None = None  # the last update's accepted polished pair (refine_pair's ``previous``)
        # the polish's starts from the pokes (their outline and grid tables, 0.1-0.3 s) are built with the filter, not
        # by the first update that needs them: the latency benchmark's slowest live update (the 2nd poke) paid for it
        self._contact_starts: ContactStarts | None = None
        if config.refine.enabled and config.refine.contact_starts > 0:
            self._pokes_starts()
        seg_cfg = (config.segmentation_tool, config.segmentation_probe)
        self.segmentations: tuple[Segmentation, ...] = tuple(
            segment_tool(m, c, rng) for m, c in zip(self.models, seg_cfg, strict=True)
        )
        take = rng.choice(len(probe.surface_points), size=min(config.n_probe_points, len(probe.surface_points)))
        self.probe_points_obj = probe.surface_points[take]
        priors = (config.prior_tool, config.prior_probe)
        n_init = config.n_opp * config.init_oversample  # the first poke's first step ranks them all
        self.poses = [
            sample_valid_grasps(m, n_init, p, config.gripper, rng) for m, p in zip(self.models, priors, strict=True)
        ]
        self.weights = np.full(n_init, 1.0 / n_init)
        # the no-data baseline: what the filter would answer without a poke (the mean of its initial particles)
        self.prior_means = tuple(weighted_se2_mean(p, self.weights)[0] for p in self.poses)
        self.memory = _Memory()
        # past_pokes: every earlier poke with its weight matrix, and the CLPs of the current OPPs at each of them
        # (the last ``past_pokes_max`` of them, and the last update's own poke at the end; action index first)
        self._past: list[tuple[int, Poke, Array]] = []
        self._past_clps: list[list[ClpSet]] = []
        self.n_actions = 0
        self._pokes: list[Poke] = []  # the most recent pokes, for the polish (refine.max_pokes of them)
        self._last: Candidates | None = None
        self._last_sc: float | None = None
        self._last_scoring: tuple[Poke, list[float]] | None = None  # last poke and its eps_min (for score_pose_pairs)

    # ----------------------------------------------------------------------------------------------- pieces
    def _init_clps(self, obj: int, n_opp: int, rng: np.random.Generator | None = None) -> ClpSet:
        cfg = self.config
        rng = self.rng if rng is None else rng
        if cfg.clp_init == "faces":
            return ClpSet(*init_clp_sets_by_face(self.segmentations[obj], cfg.n_per_face, cfg.n_clp_min, n_opp, rng))
        pts, nrm = [], []
        for _ in range(n_opp):
            p, n = init_clps_uniform(self.models[obj], cfg.n_clp_min, rng)
            pts.append(p)
            nrm.append(n)
        return ClpSet(np.stack(pts), np.stack(nrm))

    def _score(self, cand: Candidates, eps_min: list[float], with_memory: bool) -> Array:
        """S_C or S_OPP (Eqs. 6-7) of every pair; computes the pair losses where they are still unknown."""
        self._fill_pair_losses(cand, np.arange(len(cand.l_c)))
        return self._score_per_object(cand, eps_min, with_memory) + self._pair_terms(cand, exact=True)

    def _pair_terms(self, cand: Candidates, exact: bool) -> Array:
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

    def _fill_pair_losses(self, cand: Candidates, idx: NDArray[np.intp]) -> None:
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

    def _top(self, cand: Candidates, eps_min: list[float], with_memory: bool, n: int) -> tuple[NDArray[np.intp], Array]:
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
        per_object = self._score_per_object(cand, eps_min, with_memory)
        lower = per_object + self._pair_terms(cand, exact=False)
        order = np.argsort(lower, kind="stable")
        cap = self.config.max_pairs_per_opp
        m = min(len(order), 2 * n)
        while True:
            head = order[:m]
            self._fill_pair_losses(cand, head)
            full = per_object[head] + self._pair_terms(cand, exact=True)[head]
            ranked = np.lexsort((head, full))
            best = ranked[:n] if cap <= 0 else _capped(ranked, cand.rows[0][head], cand.rows[1][head], cap, n)
            if m == len(order) or (len(best) == n and full[best[-1]] <= lower[order[m]]):
                return head[best], full[best]
            m = min(len(order), 2 * m)

    def _score_per_object(self, cand: Candidates, eps_min: list[float], with_memory: bool) -> Array:
        """The score terms that depend on each object's OPP alone: eta_Gamma L_Gamma and L_M (S_OPP only)."""
        lw = self.config.losses
        s = np.zeros(len(cand.l_c))
        if lw.use_gamma:
            s += lw.eta_gamma * (cand.eps(0) - eps_min[0] + cand.eps(1) - eps_min[1])
        if with_memory and lw.use_m:
            s += cand.l_past if self.config.past_pokes else lw.eta_m * self._memory_loss(cand)
        return s

    def _memory_loss(self, cand: Candidates) -> Array:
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

    def _pair_weights(self, scores: Array) -> Array:
        w = np.exp(-0.5 * (scores - scores.min()) / self.config.score_temperature)
        return np.asarray(w / w.sum(), dtype=np.float64)

    def _perturb(self, obj: int, poses: Array, scale: float) -> Array:
        """Uniform noise of ``scale`` times the noise half-widths (``search_scale`` times that on the search rows)."""
        cfg = self.config
        scales = np.full(len(poses), scale)
        if cfg.search_fraction > 0:
            scales[:: max(1, round(1 / cfg.search_fraction))] *= cfg.search_scale
        half = scales[:, None] * np.array([cfg.noise_trans, cfg.noise_trans, cfg.noise_rot])
        out = poses.copy()
        todo = np.arange(len(poses))
        for _ in range(cfg.max_noise_tries):
            cand = poses[todo] + self.rng.uniform(-half[todo], half[todo], size=(len(todo), 3))
            cand[:, 2] = wrap_angle(cand[:, 2])
            ok = valid_grasps(self.models[obj], cand, cfg.gripper)
            if cfg.confine_to_prior:
                ok &= (cfg.prior_tool, cfg.prior_probe)[obj].contains(cand)
            out[todo[ok]] = cand[ok]
            todo = todo[~ok]
            if len(todo) == 0:
                break
        return out  # OPPs that found no valid perturbation within the cap stay where they were

    def _cpf(
        self,
        poses: list[Array],
        clps: list[ClpSet],
        poke: Poke,
        weights_w: Array,
        n_cpf: int,
        rng: np.random.Generator,
    ) -> tuple[list[ClpSet], list[ClpMeasurement], list[Array]]:
        """CPFGrasp of both objects' OPPs at one poke: new CLPs, their measurement and eps_Gamma per object."""
        cfg = self.config
        meas, new_clps = [], []
        for obj in range(2):
            c, m = run_cpf(
                clps[obj],
                self.models[obj],
                se2_to_matrix(poses[obj]),
                poke.wrench_ee[obj],
                weights_w[obj],
                n_cpf,
                cfg.cpf,
                rng,
            )
            new_clps.append(c)
            meas.append(m)
        mahalanobis = cfg.wrench_loss_mahalanobis
        eps = [
            losses.wrench_error(
                meas[o].weights, meas[o].wrenches_ee, poke.wrench_ee[o], weights_w[o] if mahalanobis else None
            )
            for o in range(2)
        ]
        return new_clps, meas, eps

    def _past_terms(
        self, poses: list[Array], past_clps: list[list[ClpSet]], n_cpf: int, rng: np.random.Generator
    ) -> tuple[Array, list[list[ClpSet]]]:
        """The earlier pokes' weighted terms (n, n) of every cross pair and the CLPs carried on (``past_pokes``).

        ``past_clps[j][obj]`` are the OPPs' CLPs at the poke ``self._past[j]`` (the first ``len(past_clps)`` of
        them); a dropped action's poke is carried, not scored.
        """
        lw = self.config.losses
        n = len(poses[0])
        total = np.zeros((n, n))
        carried = []
        for j, (action, poke, weights_w) in enumerate(self._past[: len(past_clps)]):
            if action < len(self.memory.dropped) and self.memory.dropped[action]:
                carried.append(past_clps[j])
                continue
            new_clps, meas, eps = self._cpf(poses, past_clps[j], poke, weights_w, n_cpf, rng)
            carried.append(new_clps)
            world = [losses.to_world(poke.w_T_ee[o], meas[o].points_ee, meas[o].forces_ee) for o in range(2)]
            d_c, d_f = losses.mean_contact_consistency(
                meas[0].weights, world[0][0], world[0][1], meas[1].weights, world[1][0], world[1][1]
            )
            if lw.use_c:
                total += lw.eta_c * d_c
            if lw.use_f:
                total += lw.eta_f * d_f
            if lw.use_gamma:
                total += lw.eta_gamma * (eps[0][:, None] + eps[1][None, :])
        return total, carried

    def _measure_pairs(
        self,
        poses: list[Array],
        clps: list[ClpSet],
        past_clps: list[list[ClpSet]],
        poke: Poke,
        weights_w: Array,
        n_cpf: tuple[int, int],
        rng: np.random.Generator,
    ) -> Candidates:
        """CPFGrasp for every OPP of ``poses`` (per object (n, 3)) and the losses of all n x n cross pairs.

        ``n_cpf``: CPF steps at this poke and at the earlier ones (``past_clps``, ``past_pokes`` only).
        """
        new_clps, meas, eps = self._cpf(poses, clps, poke, weights_w, n_cpf[0], rng)
        n = len(poses[0])
        world = [losses.to_world(poke.w_T_ee[o], meas[o].points_ee, meas[o].forces_ee) for o in range(2)]
        lb_c, lb_f = losses.contact_and_alignment_bounds(
            meas[0].weights, world[0][0], world[0][1], meas[1].weights, world[1][0], world[1][1]
        )
        l_past, carried = self._past_terms(poses, past_clps, n_cpf[1], rng) if past_clps else (np.zeros((n, n)), [])
        sides = [
            OppRows(
                poses[o],
                new_clps[o],
                meas[o],
                eps[o],
                poke.w_T_ee[o] @ se2_to_matrix(poses[o]),
                tuple(c[o] for c in carried),
            )
            for o in range(2)
        ]
        ti, pj = np.divmod(np.arange(n * n), n)  # pair k = (tool ti[k], probe pj[k])
        return Candidates(
            objects=(sides[0], sides[1]),
            rows=(ti, pj),
            l_c=np.full(n * n, np.nan),  # the pair losses are computed on demand (_top)
            l_f=np.full(n * n, np.nan),
            l_p=np.full(n * n, np.nan),
            lb_c=lb_c.reshape(-1),
            lb_f=lb_f.reshape(-1),
            l_past=l_past.reshape(-1),
            w_T_ee=poke.w_T_ee,
        )

    def _update_memory(self, top: NDArray[np.intp], top_s: Array) -> bool:
        """Add the previous action's contacts, weighted by S_C0 of the best un-noised pairs; True if dropped.

        ``top`` are those pairs (indices into this step's n x n grid) and ``top_s`` their scores.
        """
        assert self._last is not None
        n = self.config.n_opp
        w = self._pair_weights(top_s)
        ti, pj = np.divmod(top, n)
        # the un-noised pairs of the last action are this step's OPPs in order: tool i is last pair i's tool
        last = self._last
        means = [
            np.einsum("kc,kci->ki", side.meas.weights, side.meas.points_ee)[rows]
            for side, rows in zip(last.objects, last.rows, strict=True)
        ]
        entry = (means[0][ti], w, means[1][pj], w)
        dropped = bool(self._last_sc is not None and float(top_s.mean()) > self.config.delta_c * self._last_sc)
        self.memory.clouds.append(entry)
        self.memory.dropped.append(dropped)
        return dropped

    # ----------------------------------------------------------------------------------------------- update
    def update(self, poke: Poke) -> ActionResult:
        """Run SCOPE for one poke with memory of the previous ones; returns the estimates after it."""
        t0 = time.perf_counter()
        cfg = self.config
        n = cfg.n_opp
        weights_w = weight_matrix(poke.wrench_cov, cfg.wrench_sigma_floor)
        clps = [self._init_clps(o, len(self.poses[o])) for o in range(2)]  # n, or more before the first poke
        first = max(0, len(self._past) - cfg.past_pokes_max)  # the most recent earlier pokes (bounded cost per step)
        self._past, self._past_clps = self._past[first:], self._past_clps[first:]
        past_clps = self._past_clps
        eps_min = [np.inf, np.inf]
        prev: Candidates | None = None
        noise_factor = 1.0
        dropped = False
        final: Candidates | None = None
        final_scores, final_weights = np.zeros(n), np.full(n, 1.0 / n)
        ess, parents = [], []
        for step in range(cfg.n_scope_steps):
            n_cpf = cfg.cpf_steps_first if step == 0 else cfg.cpf_steps
            cand = self._measure_pairs(
                self.poses, clps, past_clps, poke, weights_w, (n_cpf, cfg.past_cpf_steps), self.rng
            )
            eps_min = [min(eps_min[o], float(cand.objects[o].eps.min())) for o in range(2)]
            if step == 0:
                top, sel_s = self._top(cand, eps_min, False, n)  # S_C
                if self.n_actions > 0 and self._last is not None:
                    dropped = self._update_memory(top, sel_s)
                    if dropped:
                        noise_factor = cfg.dropout_noise_scale
            else:
                if prev is not None and cfg.keep_previous:
                    cand = Candidates.concat(cand, prev)
                top, sel_s = self._top(cand, eps_min, True, n)  # S_OPP
            sel = cand.take(top)
            weights = self._pair_weights(sel_s)
            ess.append(effective_sample_size(weights))
            if step + 1 == cfg.n_scope_steps:
                final, final_scores, final_weights = sel, sel_s, weights
                break
            idx = low_variance_resample(weights, self.rng)
            parents.append(len(np.unique(idx)))
            nxt = sel.take(idx)
            scale = noise_factor * max(cfg.noise_min_scale, cfg.noise_decay**step)
            self.poses = [self._perturb(o, nxt.poses(o), scale) for o in range(2)]
            clps = [nxt.clps(o) for o in range(2)]
            past_clps = _transpose(nxt.past_clps(0), nxt.past_clps(1))
            prev = sel
        assert final is not None
        self.poses = [final.poses(0), final.poses(1)]
        self.weights = final_weights
        self._last = final
        self._last_sc = float(self._score(final, eps_min, with_memory=False).mean())
        self._last_scoring = (poke, [float(e) for e in eps_min])
        if cfg.past_pokes:
            self._past.append((self.n_actions, poke, weights_w))
            self._past_clps = [*_transpose(final.past_clps(0), final.past_clps(1)), [final.clps(0), final.clps(1)]]
        self._pokes = [*self._pokes, poke][-cfg.refine.max_pokes :]
        tool, probe = self._estimate(0, final), self._estimate(1, final)
        refinement: dict[str, float] = {}
        if cfg.refine.enabled and len(self._pokes) >= cfg.refine.min_pokes:
            refined, refinement = self._refine(tool, probe, final)
            if refined is not None:
                tool = dataclasses.replace(tool, mean=refined.tool)
                probe = dataclasses.replace(probe, mean=refined.probe)
        answers, answer_costs = self._answers(tool.mean, probe.mean, refinement)
        result = ActionResult(
            action_index=self.n_actions,
            stamp_ns=poke.stamp_ns,
            tool=tool,
            probe=probe,
            pair_losses={
                "L_P": final.l_p,
                "L_C": final.l_c,
                "L_F": final.l_f,
                "eps_gamma_tool": final.eps(0),
                "eps_gamma_probe": final.eps(1),
                "L_M": final.l_past if cfg.past_pokes else self._memory_loss(final),
                "S": final_scores,
            },
            memory_dropped=dropped,
            duration_s=time.perf_counter() - t0,
            selection={"ess": np.array(ess), "parents": np.array(parents, dtype=np.int64)},
            refinement=refinement,
            answers=answers,
            answer_costs=answer_costs,
        )
        self.n_actions += 1
        return result

    def _answers(self, tool: Array, probe: Array, refinement: dict[str, float]) -> tuple[Array, Array]:
        """The competing answers (``ActionResult.answers``): the reported pair and the distinct explaining pairs.

        Searched only with ``refine.answer_starts`` > 0, a polish applied, and ``refine.answer_min_pokes`` to
        ``answer_max_pokes`` pokes; ``answer_starts`` pairs drawn from both
        priors (valid grasps) are polished and those explaining the pokes kept (``answers.competing_answers``).
        """
        cfg = self.config
        rc = cfg.refine
        estimate = np.concatenate([tool, probe])
        if (
            rc.answer_starts == 0
            or refinement.get("applied") != 1.0
            or not rc.answer_min_pokes <= len(self._pokes) <= rc.answer_max_pokes
        ):
            return np.zeros((0, 6)), np.zeros(0)
        starts = np.hstack(
            [
                sample_valid_grasps(self.models[0], rc.answer_starts, cfg.prior_tool, cfg.gripper, self._answer_rng),
                sample_valid_grasps(self.models[1], rc.answer_starts, cfg.prior_probe, cfg.gripper, self._answer_rng),
            ]
        )
        return competing_answers(self.models, self._pokes, estimate, refinement["cost"], starts, rc, cfg.gripper)

    def score_pose_pairs(
        self, tool_poses: Array, probe_poses: Array, rng: np.random.Generator, repeats: int = 3
    ) -> tuple[Array, Array]:
        """S_OPP and S_C (without memory) of given (tool, probe) pose pairs, as the last step scored its pairs.

        Same data, memory (the contact clouds of the earlier actions), eps_min and weights as that step; each pair's
        CLPs start fresh and get the same CPF schedule as one action of the filter (``cpf_steps_first``, then
        ``cpf_steps`` per later SCOPE step) with the OPPs held fixed. CPFGrasp is stochastic, so the best of
        ``repeats`` runs is returned per pair, (K,) each. For evaluation (is the truth scored better than the
        estimate, and is memory what decides it?); ``rng`` is the caller's, the filter's own stream is not touched.
        """
        if self._last_scoring is None:
            raise ValueError("score_pose_pairs needs at least one update")
        poke, eps_min = self._last_scoring
        cfg = self.config
        poses = [np.atleast_2d(np.asarray(tool_poses, dtype=np.float64)), np.atleast_2d(np.asarray(probe_poses))]
        k = len(poses[0])
        if poses[1].shape != poses[0].shape or poses[0].shape[1] != 3:
            raise ValueError("tool_poses and probe_poses must both be (K, 3)")
        weights_w = weight_matrix(poke.wrench_cov, cfg.wrench_sigma_floor)
        diagonal = np.arange(k) * k + np.arange(k)  # pair (i, i) of the k x k cross pairs
        best, best_c = np.full(k, np.inf), np.full(k, np.inf)
        n_past = len(self._past) - 1 if cfg.past_pokes else 0  # the earlier pokes (the last is this one)
        for _ in range(repeats):
            clps = [self._init_clps(o, k, rng) for o in range(2)]
            past_clps = [[self._init_clps(o, k, rng) for o in range(2)] for _ in range(n_past)]
            for step in range(cfg.n_scope_steps):
                n_cpf = cfg.cpf_steps_first if step == 0 else cfg.cpf_steps
                cand = self._measure_pairs(poses, clps, past_clps, poke, weights_w, (n_cpf, n_cpf), rng)
                cand = cand.take(diagonal)
                clps = [cand.clps(o) for o in range(2)]
                past_clps = _transpose(cand.past_clps(0), cand.past_clps(1))
            best = np.minimum(best, self._score(cand, eps_min, with_memory=True))
            best_c = np.minimum(best_c, self._score(cand, eps_min, with_memory=False))
        return best, best_c

    def _pokes_starts(self) -> ContactStarts:
        """The polish's start builder from the pokes (``RefineConfig.contact_starts``), built once."""
        if self._contact_starts is None:
            cfg = self.config
            self._contact_starts = ContactStarts(*self.models, cfg.gripper, cfg.prior_tool, cfg.prior_probe)
        return self._contact_starts

    def _refine(
        self, tool: ObjectEstimate, probe: ObjectEstimate, final: Candidates
    ) -> tuple[Refined | None, dict[str, float]]:
        """The polished pair from the weighted means (and the best pair), or None where it is not a valid grasp.

        With ``refine.inject`` the polished pair also replaces the final selection's lowest-weight pair, so the
        next update's particles start from it too.
        """
        t0 = time.perf_counter()
        cfg = self.config
        starts = [np.concatenate([tool.mean, probe.mean])]
        if cfg.refine.start_best_pair:
            best = int(np.argmax(self.weights))
            starts.append(np.concatenate([final.poses(0)[best], final.poses(1)[best]]))

        def draw_tools(n: int) -> Array:
            return sample_valid_grasps(self.models[0], n, cfg.prior_tool, cfg.gripper, self._global_rng)

        def draw_pairs(n: int) -> Array:
            probes = sample_valid_grasps(self.models[1], n, cfg.prior_probe, cfg.gripper, self._global_rng)
            return np.hstack([draw_tools(n), probes])

        def draw_contact(pokes: Sequence[PokeData], probe_ref: Array, line_rel: float) -> Array:
            return self._pokes_starts()(pokes, probe_ref, line_rel, cfg.refine.sigma_line_m, cfg.refine.mu)

        refined = refine_pair(
            self.models[0],
            self.models[1],
            self._pokes,
            starts[0],
            starts,
            cfg.refine,
            self.rng,
            cfg.gripper,
            draw_tools,
            draw_pairs,
            self._accepted,
            draw_contact,
        )
        # valid within the SDF's own accuracy (sigma_gap_m): the polish keeps to valid grasps by a penalty, so it
        # may end a fraction of a millimetre outside, and the filter's mean is far worse then
        ok = refined.cost <= cfg.refine.accept_cost_per_poke * len(self._pokes) and pair_within(
            self.models, np.concatenate([refined.tool, refined.probe]), cfg.gripper, cfg.refine.sigma_gap_m
        )
        if ok:
            self._accepted = np.concatenate([refined.tool, refined.probe])
        if ok and cfg.refine.inject:
            worst = int(np.argmin(self.weights))
            self.poses = [p.copy() for p in self.poses]
            self.poses[0][worst], self.poses[1][worst] = refined.tool, refined.probe
        info = {
            "cost_start": refined.cost_start,
            "cost": refined.cost,
            "evaluations": float(refined.evaluations),
            "seconds": time.perf_counter() - t0,
            "applied": float(ok),
            "retried": float(refined.retried),
            "pokes": float(len(self._pokes)),
            "wrench_offset_rel": refined.line_rel,
            "noise_cost": refined.noise_cost,
        }
        return (refined if ok else None), info

    def _estimate(self, obj: int, final: Candidates) -> ObjectEstimate:
        poses = final.poses(obj)
        mean, cov = weighted_se2_mean(poses, self.weights)
        best = int(final.rows[obj][int(np.argmax(self.weights))])
        m = final.objects[obj].meas
        contacts = ContactEstimate(m.points_ee[best], m.forces_ee[best], m.weights[best])
        return ObjectEstimate(poses, self.weights.copy(), mean, cov, contacts)
