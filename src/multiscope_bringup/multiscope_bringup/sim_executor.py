"""The poke executor's core driving the in-process simulated cell: what a real cell executes, measured in-process.

The same planning code the ``poke_executor`` node runs (``executor.plan``) plans each recommended poke from the
estimates; the simulator executes the command against the truth (``panda_sim_bridge.core.executed``): the contact
lands where the true probe meets the true tool, or the line misses and the executor takes the next recommendation.
No poke is planned by the simulator and none falls back to its planner.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from multiscope_bringup.executor.config import ExecutorConfig
from multiscope_bringup.executor.motions import free_move_s
from multiscope_bringup.executor.plan import CellView, PlanError, plan_poke
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from panda_sim_bridge.core.actions import PokeAction
from panda_sim_bridge.core.executed import execute_line
from panda_sim_bridge.core.sim import PandaSim

Array = NDArray[np.float64]
MAX_MISSES = 6  # lines tried per poke after a miss before the poke is given up (each costs a real cell ~3 s)


@dataclass
class ExecutionLog:
    """What the executor did over a run: pokes made, lines that missed, pokes it could not plan, and why."""

    pokes: int = 0
    misses: int = 0
    unplanned: int = 0
    prior_fallbacks: int = 0  # pokes for which the prior's lines were tried after the recommendations failed
    reasons: list[str] = field(default_factory=list)
    # per poke made: where the contact came along the line, minus where the estimate expected it (m; > 0: deeper)
    contact_beyond_m: list[float] = field(default_factory=list)


class SimExecutor:
    """The executor's core over the in-process ``PandaSim``, with the cell's calibrated kinematics and the models."""

    def __init__(
        self,
        sim: PandaSim,
        kinematics: tuple[ArmKinematics, ArmKinematics],
        models: tuple[ObjectModel, ObjectModel],
        config: ExecutorConfig | None = None,
    ) -> None:
        self.sim, self.kin, self.models = sim, kinematics, models
        self.config = config or ExecutorConfig()
        self.log = ExecutionLog()

    def poke(
        self, points_ee: Array, approaches_ee: Array, lead_ee: Array | None, tool_pose: Array, probe_pose: Array
    ) -> PokeAction | None:
        """The poke made of the ranking's lines (best first) at the estimates ``tool_pose``, ``probe_pose``.

        None: no line could be planned, or every line tried missed (``MAX_MISSES``); the log says which.
        """
        home = np.asarray(self.sim.config.arms[1].home, dtype=np.float64)
        view = CellView(
            self.kin[0],
            self.kin[1],
            self.models[0],
            self.models[1],
            np.asarray(tool_pose, dtype=np.float64),
            np.asarray(probe_pose, dtype=np.float64),
            self.sim.tool_target,
            home,
            home,
        )
        first, misses = 0, 0
        while misses <= MAX_MISSES:
            try:
                plan = plan_poke(points_ee, approaches_ee, lead_ee, view, self.config, first)
            except PlanError as err:
                self.log.unplanned += 1
                self.log.reasons.append(str(err)[:300])
                return None
            # the free move to the standoff at the executor's joint speed; the guarded line is folded into it (the
            # simulated contact is force-driven: where the probe stops matters, not how slowly it got there)
            approach_s = free_move_s(self.sim.probe_joint_target, plan.line_q[0], self.config)
            action = execute_line(self.sim, plan.q_tool, plan.line_q, approach_s)
            if action is not None:
                self.log.pokes += 1
                reached = self.kin[1].fk(action.q_target)[:3, 3] - self.kin[1].fk(plan.line_q[0])[:3, 3]
                self.log.contact_beyond_m.append(float(np.linalg.norm(reached)) - plan.expected_s)
                return action
            misses += 1
            self.log.misses += 1
            first = plan.rank + 1
        self.log.reasons.append(f"{misses} lines missed")
        return None
