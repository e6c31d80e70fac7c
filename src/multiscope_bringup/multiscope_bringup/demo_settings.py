"""What a simulated run runs (``DemoSettings``) and what it reports after each poke (``DemoRow``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.policy.config import PolicyConfig
from panda_sim_bridge.core.actions import FLANK_EVERY, LINE_SWEEP_AFTER, LINE_SWEEP_FIRST, LINE_SWEEP_M, TURN_TOOL
from panda_sim_bridge.core.fidelity import Fidelity


@dataclass(frozen=True)
class DemoSettings:
    """What the demo runs: objects, ground truth, pokes, noise, seed."""

    tool: str = "wrench"
    probe: str = "probe"
    tool_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    probe_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    actions: int = 5
    noise_percent: float = 0.0
    seed: int = 0
    estimator: MultiScopeConfig = field(default_factory=MultiScopeConfig)
    # the simulated probe arm's true base = error (x, y, z m; yaw rad, world frame) composed with its nominal base
    probe_base_error: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    # what the estimator believes the probe arm's base is (row-major 4x4); None: the nominal base
    estimator_probe_base: tuple[float, ...] | None = None
    # how each poke is chosen: "spread" (the planner, all planned up front), "random" (any reachable poke), "active"
    # (the estimator's ranking, policy/ranking.py, after each update); auto_stop: "active" ends at its stopping rule
    policy: str = "spread"
    auto_stop: bool = False
    policy_objective: str = PolicyConfig().objective  # active: core/policy/ranking.py's ranking objective
    policy_overrides: tuple[tuple[str, int | float | str], ...] = ()  # active: other PolicyConfig fields (tuning)
    # active: a recommended line that misses is retried shifted by these offsets (m), for the first n lines
    line_sweep_m: tuple[float, ...] = LINE_SWEEP_M
    line_sweep_first: int = LINE_SWEEP_FIRST
    line_sweep_after: int = LINE_SWEEP_AFTER  # ... once this many pokes were made
    filter_seed: int | None = None  # the estimator's seed; None: ``seed`` (the simulator's)
    turn_tool: bool = TURN_TOOL  # the planner may turn the tool between pokes (panda_sim_bridge.core.actions)
    flank_every: int = FLANK_EVERY  # "spread": every n-th poke touches with the probe's flank (0: tip only)
    # active, an experiment (``diagnose poke_oracle``): at poke ``pick_poke`` (0-based; -1: never) the cell tries
    # the ranking's candidate ``pick_rank`` first, then the others in the ranking's order: what another choice of
    # that one poke would have given (a rank outside the ranking, or 0, leaves it as it is)
    pick_poke: int = -1
    pick_rank: int = 0
    # how far the simulated cell departs from the estimator's model (panda_sim_bridge.core.fidelity): ideal or cell
    fidelity: Fidelity = field(default_factory=Fidelity)
    # active: who turns a recommended line into motion: "executor" (the poke executor's core plans from the
    # estimates, the simulator executes the command against the truth, sim_executor.py) or "oracle" (the
    # simulator's planner, which turns the probe to the true surface normal where the line meets the true mesh and
    # falls back to its own poke when none does). The default stays the oracle until the executor reaches every
    # line the oracle does (measured: at the zero truth, demo seed 3, it reaches none of the first poke's lines)
    execution: str = "oracle"


@dataclass
class DemoRow:
    """Errors after one poke (cm, deg) and the update time (s)."""

    action: int
    tool_trans_err_cm: float
    tool_rot_err_deg: float
    probe_trans_err_cm: float
    probe_rot_err_deg: float
    update_s: float
    memory_dropped: bool
    tool_mean: list[float]
    probe_mean: list[float]
    stop: bool = False  # the active policy's stopping rule after this poke
    refine_cost: float | None = None  # the polish's final cost (core/polish/refine.py); None where it did not run
    # the competing answers' tool poses and costs (ActionResult.answers, refine.answer_starts); empty: not searched
    tool_answers: list[list[float]] = field(default_factory=list)
    answer_costs: list[float] = field(default_factory=list)
