"""``estimator_node``'s own parameters (beside the cell's, ``node/cell.py``) and the run's spec read from them.

Defaults are the core's (``MultiScopeConfig``, ``PolicyConfig``); ``src/multiscope_bringup/config/estimator.yaml``
lists them for the simulated cell. Angles are radians, times seconds, forces newtons.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.spec import EstimatorSpec
from multiscope_estimator.node.cell import Cell, declare_cell_parameters


def declare_estimator_parameters(node: Any) -> None:
    """Declare the estimator's parameters on ``node`` with their defaults."""
    d = node.declare_parameter
    d("autostart", True)  # configure and activate at start; false: leave it to a lifecycle manager
    d("tool_frame", "multiscope_tool")  # TF child of the tool arm's EE frame: the tool's mean pose
    d("probe_frame", "multiscope_probe")  # TF child of the probe arm's EE frame
    d("next_poke", True)  # rank candidate pokes after every update and publish the best (core/policy/ranking.py)
    d("next_poke_objective", PolicyConfig().objective)  # the ranking's objective: design, pose or information
    # recommend pokes on every side of the tool (the tool arm turns it for the probe to reach, as the simulator
    # does); false: only sides facing the probe arm
    d("recommend_every_side", False)
    # which point of the probe's tip leads the next poke (NextPoke.probe_lead, policy/probe_touch.py): the first
    # touch turned by 0, +t or -t rad (PolicyConfig.probe_tilts: 30 deg); 0.0: no preference, the tip's end
    d("probe_lead_tilt_rad", max(PolicyConfig().probe_tilts, default=0.0))
    d("tool", "wrench")
    d("probe", "probe")
    d("seed", 0)
    filter_defaults = MultiScopeConfig()
    d("n_opp", filter_defaults.n_opp)
    d("n_scope_steps", filter_defaults.n_scope_steps)
    d("n_clp_min", filter_defaults.n_clp_min)
    # pairs of one step that may share an OPP (0: no cap): 2 is more accurate, 0 about 12 % faster per update
    d("max_pairs_per_opp", filter_defaults.max_pairs_per_opp)
    # polish each estimate by least squares on the recent pokes' contact model (core/polish/refine.py)
    d("refine_estimate", filter_defaults.refine.enabled)
    d("mu", 0.4)
    d("pairing_tolerance_s", 0.005)
    d("onset_force", 0.6)
    d("release_force", 0.3)
    d("max_force", 200.0)
    # inputs are taken from their queues every this many seconds (node/inbox.py); the queues hold
    # input_queue_depth messages each, which must cover the longest pause of the node at the input rate
    d("input_drain_period_s", 0.01)
    d("input_queue_depth", 1000)
    d("update_in_process", True)  # run MultiSCOPE in a worker process (no GIL contention with ingestion)
    # /diagnostics warns about an input topic (naming it) silent for longer than this, s; the warning clears when
    # messages arrive again (the drivers publish at 100 Hz-1 kHz)
    d("input_stale_s", 0.5)


def spec_from_parameters(param: Callable[[str], Any], cell: Cell, resolve: Callable[[str, str], str]) -> EstimatorSpec:
    """The run's spec from the cell and the estimator's parameters (``param(name)`` its value).

    ``resolve(template, arm)``: an input topic template's full name for an arm (the node's namespace).
    """
    bases = [tuple(float(v) for v in b.reshape(16)) for b in cell.bases]
    return EstimatorSpec(
        arms=cell.arms,
        frames=cell.frames,
        urdfs=cell.urdfs,
        bases=(bases[0], bases[1]),
        joint_state_topics=tuple(resolve(cell.joint_state_topic, a) for a in cell.arms),
        wrench_topics=tuple(resolve(cell.wrench_topic, a) for a in cell.arms),
        tool=str(param("tool")),
        probe=str(param("probe")),
        seed=int(param("seed")),
        n_opp=int(param("n_opp")),
        n_scope_steps=int(param("n_scope_steps")),
        n_clp_min=int(param("n_clp_min")),
        max_pairs_per_opp=int(param("max_pairs_per_opp")),
        refine=bool(param("refine_estimate")),
        mu=float(param("mu")),
        pairing_tolerance_ns=int(param("pairing_tolerance_s") * 1e9),
        onset_force=float(param("onset_force")),
        release_force=float(param("release_force")),
        max_force=float(param("max_force")),
    )


class _Declared:
    """Records what ``declare_parameter`` is called with (a stand-in for a node)."""

    def __init__(self) -> None:
        self.defaults: dict[str, Any] = {}

    def declare_parameter(self, name: str, value: Any) -> None:
        self.defaults[name] = value


def declared_defaults() -> dict[str, Any]:
    """Every parameter ``estimator_node`` declares (the cell's and its own) with its default: the one list of them.

    What offline estimation of a parameter file accepts (``multiscope_bringup.bag_cell``).
    """
    recorder = _Declared()
    declare_cell_parameters(recorder)
    declare_estimator_parameters(recorder)
    return recorder.defaults
