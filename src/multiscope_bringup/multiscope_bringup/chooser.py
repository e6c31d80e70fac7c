"""How each poke of a simulated run is chosen and turned into motion (``DemoSettings.policy``, ``execution``)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from multiscope_bringup.demo_settings import DemoRow, DemoSettings
from multiscope_bringup.sim_executor import SimExecutor
from multiscope_estimator.core.geometry.se3 import weighted_se2_mean
from multiscope_estimator.core.pipeline import EstimationPipeline
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.ranked import with_shifted_lines
from panda_sim_bridge.core.actions import PokeAction, plan_action, plan_first_line_action, plan_sequence
from panda_sim_bridge.core.sim import PandaSim


class Chooser:
    """The next poke of a run under ``settings.policy`` (see ``DemoSettings``)."""

    def __init__(self, sim: PandaSim, pipeline: EstimationPipeline, settings: DemoSettings, rng: Any) -> None:
        if settings.policy not in ("spread", "random", "active"):
            raise ValueError(f"unknown policy {settings.policy!r} (spread, random or active)")
        if settings.execution not in ("executor", "oracle"):
            raise ValueError(f"unknown execution {settings.execution!r} (executor or oracle)")
        self.sim, self.pipeline, self.settings, self.rng = sim, pipeline, settings, rng
        self.planned: list[PokeAction] = []
        self.attempts = 0  # sequences planned for "spread" (degenerate ones are re-planned, see plan_sequence)
        self.fallbacks = 0  # "active": pokes where no recommended line hit and the planner's poke was made instead
        self.executor = SimExecutor(sim, pipeline.kinematics, pipeline.models)  # "active" with "executor"
        self.prior_lines: tuple[Any, Any, Any, Any] | None = None  # the first ranking's lines and the prior's means
        if settings.policy == "spread":
            seq = plan_sequence(sim, settings.actions, rng, settings.turn_tool, flank_every=settings.flank_every)
            self.planned, self.attempts = seq.actions, seq.attempts

    def next(self, k: int, rows: list[DemoRow]) -> PokeAction | None:
        """Poke ``k``'s action (``rows``: the run's rows so far; the last gets the stopping rule's decision).

        None: the run ends here (auto stop, or the executor could make no poke).
        """
        if self.settings.policy == "spread":
            return self.planned[k]
        if self.settings.policy == "random":
            return plan_action(self.sim, self.rng, turn_tool=self.settings.turn_tool)
        from multiscope_estimator.core.policy.config import PRIOR_WRENCH_COV  # noqa: PLC0415
        from multiscope_estimator.core.policy.probe_touch import next_lead, past_touches  # noqa: PLC0415
        from multiscope_estimator.core.policy.ranking import (  # noqa: PLC0415
            facing_ee,
            past_contacts,
            past_pushes,
            rank,
            ranking_belief,
            tip_spread_m,
        )
        from multiscope_estimator.core.policy.stopping import stop_decision  # noqa: PLC0415

        results = self.pipeline.results
        overrides: dict[str, Any] = dict(self.settings.policy_overrides)
        cfg = replace(PolicyConfig(objective=self.settings.policy_objective), **overrides)
        if results:
            poses, weights = ranking_belief(results[-1], cfg)
            probe_poses, probe_weights = results[-1].probe.poses, results[-1].probe.weights
            cov = self.pipeline.pokes[len(results) - 1].poke.wrench_cov[0]
        else:  # the first poke: the prior's particles
            poses, probe_poses = self.pipeline.prior_particles()
            weights = np.full(len(poses), 1.0 / len(poses))
            probe_weights = np.full(len(probe_poses), 1.0 / len(probe_poses))
            cov = PRIOR_WRENCH_COV
        probe_base = np.asarray(self.sim.config.arms[1].base_xyz)
        # a tool arm that turns the tool reaches every side: candidates all round (else those facing the probe arm)
        facing = (
            None
            if self.settings.turn_tool
            else facing_ee(self.sim.ee_pose(0), self.sim.object_pose(0)[:3, 3], probe_base)
        )
        depth = tip_spread_m(self.pipeline.models[1], probe_poses, probe_weights) if cfg.depth_from_probe else None
        ranking = rank(
            self.pipeline.models[0],
            poses,
            weights,
            cov,
            cfg,
            facing,
            past_contacts(results),
            past_pushes(results),
            depth,
        )
        if rows:
            rows[-1].stop = stop_decision(ranking, results, cfg)[0]
            if rows[-1].stop and self.settings.auto_stop:
                return None
        order = np.arange(len(ranking.points_ee))
        if k == self.settings.pick_poke and 0 < self.settings.pick_rank < len(order):
            order = np.r_[self.settings.pick_rank, np.delete(order, self.settings.pick_rank)]
        lead = next_lead(past_touches(results), cfg.probe_tilts)
        sweep_first = self.settings.line_sweep_first if len(results) >= self.settings.line_sweep_after else 0
        if self.settings.execution == "executor":
            # a real cell retries a line that missed beside itself from the first poke on: a miss is what its
            # guarded move finds, not a hint of the truth (line_sweep_after is the oracle's tuned setting)
            sweep_first = self.settings.line_sweep_first
            if results:  # the published estimates; before the first poke the prior's means
                tool_pose, probe_pose = results[-1].tool.mean, results[-1].probe.mean
            else:
                tool_pose = weighted_se2_mean(poses, weights)[0]
                probe_pose = weighted_se2_mean(probe_poses, probe_weights)[0]
            points, approaches, _ = with_shifted_lines(
                ranking.points_ee[order], ranking.approaches_ee[order], self.settings.line_sweep_m, sweep_first
            )
            if not results:
                self.prior_lines = (points, approaches, tool_pose, probe_pose)
            action = self.executor.poke(points, approaches, lead, tool_pose, probe_pose)
            if action is None and results and self.prior_lines is not None:
                # every recommended line missed or could not be planned: the estimate may be in a wrong mode, so
                # the cell pokes as it did before it knew anything (the prior's ranking and means), tip first
                self.executor.log.prior_fallbacks += 1
                action = self.executor.poke(*self.prior_lines[:2], None, *self.prior_lines[2:])
            return action
        action = plan_first_line_action(
            self.sim,
            ranking.points_ee[order],
            ranking.approaches_ee[order],
            self.settings.turn_tool,
            self.settings.line_sweep_m,
            sweep_first,
            lead,
        )
        if action is not None:
            return action
        self.fallbacks += 1  # nothing recommended is reachable: the planner's (it reads the true mesh)
        return plan_action(self.sim, self.rng, turn_tool=self.settings.turn_tool)
