"""The filter's use of the polish: the state it keeps between updates, and the competing-answers search.

The state: its generators, the last accepted pair, the start builder; the search after an update runs where
``refine.answer_starts`` asks for it.

The polish itself is ``polish/refine.py``; this is the filter's side of it, so MultiSCOPE's own update stays the
paper's algorithm.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.geometry.grasp import pair_within, sample_valid_grasps
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.polish.answers import competing_answers
from multiscope_estimator.core.polish.problem import PokeData
from multiscope_estimator.core.polish.refine import Refined, refine_pair
from multiscope_estimator.core.polish.starts import ContactStarts
from multiscope_estimator.core.sensing.poke import Poke

Array = NDArray[np.float64]


class FilterPolish:
    """The polish of each update's estimate on the recent pokes, with the state it keeps across updates."""

    def __init__(
        self, models: tuple[ObjectModel, ObjectModel], config: MultiScopeConfig, rng: np.random.Generator
    ) -> None:
        self.models = models
        self.config = config
        self.rng = rng  # the filter's own generator (the polish's jitter draws from it)
        # the polish's prior-wide starts draw from a child generator (``spawn`` leaves the parent's stream as it
        # is): where they fire, the filter's own particles evolve as without them
        self._global_rng = rng.spawn(1)[0]
        # the competing answers' starts (``refine.answer_starts``) from a second child: they change no estimate
        self._answer_rng = rng.spawn(1)[0]
        self.accepted: Array | None = None  # the last update's accepted polished pair (refine_pair's ``previous``)
        # the polish's starts from the pokes (their outline and grid tables, 0.1-0.3 s) are built with the filter, not
        # by the first update that needs them: the latency benchmark's slowest live update (the 2nd poke) paid for it
        self._contact_starts: ContactStarts | None = None
        if config.refine.enabled and config.refine.contact_starts > 0:
            self.contact_starts()

    def contact_starts(self) -> ContactStarts:
        """The polish's start builder from the pokes (``RefineConfig.contact_starts``), built once."""
        if self._contact_starts is None:
            cfg = self.config
            self._contact_starts = ContactStarts(*self.models, cfg.gripper, cfg.prior_tool, cfg.prior_probe)
        return self._contact_starts

    def polish(self, starts: list[Array], pokes: Sequence[Poke]) -> tuple[Refined | None, dict[str, float]]:
        """The polished pair from ``starts`` (the first the reference), or None where it is not a valid grasp.

        Returns it with the refinement record (``ActionResult.refinement``).
        """
        t0 = time.perf_counter()
        cfg = self.config

        def draw_tools(n: int) -> Array:
            return sample_valid_grasps(self.models[0], n, cfg.prior_tool, cfg.gripper, self._global_rng)

        def draw_pairs(n: int) -> Array:
            probes = sample_valid_grasps(self.models[1], n, cfg.prior_probe, cfg.gripper, self._global_rng)
            return np.hstack([draw_tools(n), probes])

        def draw_contact(data: Sequence[PokeData], probe_ref: Array, line_rel: float) -> Array:
            return self.contact_starts()(data, probe_ref, line_rel, cfg.refine.sigma_line_m, cfg.refine.mu)

        refined = refine_pair(
            self.models[0],
            self.models[1],
            pokes,
            starts[0],
            starts,
            cfg.refine,
            self.rng,
            cfg.gripper,
            draw_tools,
            draw_pairs,
            self.accepted,
            draw_contact,
        )
        # valid within the SDF's own accuracy (sigma_gap_m): the polish keeps to valid grasps by a penalty, so it
        # may end a fraction of a millimetre outside, and the filter's mean is far worse then
        ok = refined.cost <= cfg.refine.accept_cost_per_poke * len(pokes) and pair_within(
            self.models, np.concatenate([refined.tool, refined.probe]), cfg.gripper, cfg.refine.sigma_gap_m
        )
        if ok:
            self.accepted = np.concatenate([refined.tool, refined.probe])
        info = {
            "cost_start": refined.cost_start,
            "cost": refined.cost,
            "evaluations": float(refined.evaluations),
            "seconds": time.perf_counter() - t0,
            "applied": float(ok),
            "retried": float(refined.retried),
            "pokes": float(len(pokes)),
            "wrench_offset_rel": refined.line_rel,
            "noise_cost": refined.noise_cost,
        }
        return (refined if ok else None), info

    def answers(
        self, tool: Array, probe: Array, refinement: dict[str, float], pokes: Sequence[Poke]
    ) -> tuple[Array, Array]:
        """The competing answers (``ActionResult.answers``): the reported pair and the distinct explaining pairs.

        Searched only with ``refine.answer_starts`` > 0, a polish applied, and ``refine.answer_min_pokes`` to
        ``answer_max_pokes`` pokes; ``answer_starts`` pairs drawn from both priors (valid grasps) are polished and
        those explaining the pokes kept (``answers.competing_answers``).
        """
        cfg = self.config
        rc = cfg.refine
        estimate = np.concatenate([tool, probe])
        if (
            rc.answer_starts == 0
            or refinement.get("applied") != 1.0
            or not rc.answer_min_pokes <= len(pokes) <= rc.answer_max_pokes
        ):
            return np.zeros((0, 6)), np.zeros(0)
        starts = np.hstack(
            [
                sample_valid_grasps(self.models[0], rc.answer_starts, cfg.prior_tool, cfg.gripper, self._answer_rng),
                sample_valid_grasps(self.models[1], rc.answer_starts, cfg.prior_probe, cfg.gripper, self._answer_rng),
            ]
        )
        return competing_answers(self.models, pokes, estimate, refinement["cost"], starts, rc, cfg.gripper)
