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

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter import losses
from multiscope_estimator.core.filter.candidates import Candidates, OppRows
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.cpf import ClpMeasurement, ClpSet, per_poke, run_cpf
from multiscope_estimator.core.filter.memory import Memory
from multiscope_estimator.core.filter.polish_step import FilterPolish
from multiscope_estimator.core.filter.resample import effective_sample_size, low_variance_resample
from multiscope_estimator.core.filter.results import ActionResult, ContactEstimate, ObjectEstimate
from multiscope_estimator.core.filter.scoring import PairScores
from multiscope_estimator.core.filter.segmentation import (
    Segmentation,
    init_clp_sets_by_face,
    init_clps_uniform,
    segment_tool,
)
from multiscope_estimator.core.geometry.grasp import sample_valid_grasps, valid_grasps
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import se2_to_matrix, weighted_se2_mean, wrap_angle
from multiscope_estimator.core.polish.refine import Refined
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.sensor import weight_matrix

Array = NDArray[np.float64]
OBJECTS = ("tool", "probe")


class MultiScope:
    """The MultiSCOPE estimator over a sequence of pokes (stateful wrapper of the stateless pieces)."""

    def __init__(
        self, tool: ObjectModel, probe: ObjectModel, config: MultiScopeConfig, rng: np.random.Generator
    ) -> None:
        self.models = (tool, probe)
        self.config = config
        self.rng = rng
        # the polish's state across updates; it spawns its child generators here, before segmentation draws
        self.polisher = FilterPolish(self.models, config, rng)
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
        self.memory = Memory()
        self.scores = PairScores(self.models, config, self.probe_points_obj, self.memory)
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
        w = self.scores.pair_weights(top_s)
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
                top, sel_s = self.scores.top(cand, eps_min, False, n)  # S_C
                if self.n_actions > 0 and self._last is not None:
                    dropped = self._update_memory(top, sel_s)
                    if dropped:
                        noise_factor = cfg.dropout_noise_scale
            else:
                if prev is not None and cfg.keep_previous:
                    cand = Candidates.concat(cand, prev)
                top, sel_s = self.scores.top(cand, eps_min, True, n)  # S_OPP
            sel = cand.take(top)
            weights = self.scores.pair_weights(sel_s)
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
            past_clps = per_poke(nxt.past_clps(0), nxt.past_clps(1))
            prev = sel
        assert final is not None
        self.poses = [final.poses(0), final.poses(1)]
        self.weights = final_weights
        self._last = final
        self._last_sc = float(self.scores.score(final, eps_min, with_memory=False).mean())
        self._last_scoring = (poke, [float(e) for e in eps_min])
        if cfg.past_pokes:
            self._past.append((self.n_actions, poke, weights_w))
            self._past_clps = [*per_poke(final.past_clps(0), final.past_clps(1)), [final.clps(0), final.clps(1)]]
        self._pokes = [*self._pokes, poke][-cfg.refine.max_pokes :]
        tool, probe = self._estimate(0, final), self._estimate(1, final)
        refinement: dict[str, float] = {}
        if cfg.refine.enabled and len(self._pokes) >= cfg.refine.min_pokes:
            refined, refinement = self._refine(tool, probe, final)
            if refined is not None:
                tool = dataclasses.replace(tool, mean=refined.tool)
                probe = dataclasses.replace(probe, mean=refined.probe)
        answers, answer_costs = self.polisher.answers(tool.mean, probe.mean, refinement, self._pokes)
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
                "L_M": final.l_past if cfg.past_pokes else self.scores.memory_loss(final),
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
                past_clps = per_poke(cand.past_clps(0), cand.past_clps(1))
            best = np.minimum(best, self.scores.score(cand, eps_min, with_memory=True))
            best_c = np.minimum(best_c, self.scores.score(cand, eps_min, with_memory=False))
        return best, best_c

    def _refine(
        self, tool: ObjectEstimate, probe: ObjectEstimate, final: Candidates
    ) -> tuple[Refined | None, dict[str, float]]:
        """The polished pair from the weighted means (and the best pair), or None where it is not a valid grasp.

        With ``refine.inject`` the polished pair also replaces the final selection's lowest-weight pair, so the
        next update's particles start from it too.
        """
        cfg = self.config
        starts = [np.concatenate([tool.mean, probe.mean])]
        if cfg.refine.start_best_pair:
            best = int(np.argmax(self.weights))
            starts.append(np.concatenate([final.poses(0)[best], final.poses(1)[best]]))
        refined, info = self.polisher.polish(starts, self._pokes)
        if refined is not None and cfg.refine.inject:
            worst = int(np.argmin(self.weights))
            self.poses = [p.copy() for p in self.poses]
            self.poses[0][worst], self.poses[1][worst] = refined.tool, refined.probe
        return refined, info

    def _estimate(self, obj: int, final: Candidates) -> ObjectEstimate:
        poses = final.poses(obj)
        mean, cov = weighted_se2_mean(poses, self.weights)
        best = int(final.rows[obj][int(np.argmax(self.weights))])
        m = final.objects[obj].meas
        contacts = ContactEstimate(m.points_ee[best], m.forces_ee[best], m.weights[best])
        return ObjectEstimate(poses, self.weights.copy(), mean, cov, contacts)
