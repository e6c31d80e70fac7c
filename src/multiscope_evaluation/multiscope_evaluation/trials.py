"""One benchmark trial: simulated pokes (one simulation per run) estimated with a given filter config and seed.

Every trial also records the no-data baseline (the mean of the estimator's own initial prior particles, the answer of
a do-nothing estimator) and a diagnosis: the final estimate and the true pose pair are both scored with S_OPP on the
last poke (``MultiScope.score_pose_pairs``), so a wrong answer is either a ``search_failure`` (the truth explains
the data better: the filter did not find it) or an ``ambiguity`` (the data cannot tell the two apart).

A *run* is one simulation (tool, ground truth, noise, action plan); as in the paper's Sec. VI-A, several filter seeds
are estimated on the same run's pokes ("10 MultiSCOPE trials on this set of actions"). Ablations re-estimate the same
pokes with losses switched off or with a single action.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from multiscope_bringup.sim_pipeline import DemoSettings, simulate_pokes
from multiscope_bringup.truth import pose_errors_cm_deg, random_ground_truth
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.multiscope import OBJECTS, MultiScope
from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.objects import ObjectModel, load_object
from multiscope_estimator.core.sensing.poke_detector import DetectedPoke
from multiscope_evaluation.task import task_success

Array = NDArray[np.float64]
METRICS = ("tool_trans_cm", "tool_rot_deg", "probe_trans_cm", "probe_rot_deg")  # per trial and per action
CONVERGED_CM = 0.3  # diagnosis: a trial has converged when both objects are within these (issue 12)
CONVERGED_DEG = 1.5

# Table I rows: which losses are on (P, C, F, Gamma, M)
LOSS_ROWS: dict[str, tuple[bool, bool, bool, bool, bool]] = {
    "L_P": (True, False, False, False, False),
    "L_C": (False, True, False, False, False),
    "L_F": (False, False, True, False, False),
    "L_Gamma": (False, False, False, True, False),
    "L_M": (False, False, False, False, True),
    "L_P,L_C,L_F": (True, True, True, False, False),
    "L_P,L_C,L_F,L_Gamma": (True, True, True, True, False),
    "L_P,L_C,L_F,L_M": (True, True, True, False, True),
    "full": (True, True, True, True, True),
}


@dataclass(frozen=True)
class Run:
    """One simulated run: the tool, both true in-hand poses, wrench noise (%), simulation seed (the action set)."""

    tool: str
    truth: tuple[float, float, float] = (0.0, 0.0, 0.0)
    noise_percent: float = 0.0
    sim_seed: int = 0
    probe_truth: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turn_tool: bool = DemoSettings.turn_tool  # the planner may turn the tool between pokes
    flank_every: int = DemoSettings.flank_every  # every n-th planned poke touches with the probe's flank
    fidelity: str = "ideal"  # the simulated cell (panda_sim_bridge.core.fidelity.fidelity_named)

    def at(self, fidelity: str) -> Run:
        """The same run with the simulated cell at ``fidelity``."""
        return dataclasses.replace(self, fidelity=fidelity)

    def settings(self) -> DemoSettings:
        """The simulator settings of this run."""
        from panda_sim_bridge.core.fidelity import fidelity_named  # noqa: PLC0415

        return DemoSettings(
            fidelity=fidelity_named(self.fidelity),
            tool=self.tool,
            tool_pose=self.truth,
            probe_pose=self.probe_truth,
            noise_percent=self.noise_percent,
            seed=self.sim_seed,
            actions=5,
            turn_tool=self.turn_tool,
            flank_every=self.flank_every,
        )


def random_truth_run(
    tool: str, sim_seed: int, turn_tool: bool = DemoSettings.turn_tool, flank_every: int = DemoSettings.flank_every
) -> Run:
    """The random-truth protocol's run ``sim_seed``: both truths drawn in the prior (``random_ground_truth``).

    The same draw as ``multiscope sim --tool TOOL --random-gt --seed SIM_SEED``.
    """
    tool_pose, probe_pose = random_ground_truth(tool, "probe", sim_seed)
    return Run(tool, tool_pose, sim_seed=sim_seed, probe_truth=probe_pose, turn_tool=turn_tool, flank_every=flank_every)


@dataclass(frozen=True)
class Trial:
    """An estimation of a run: filter seed, losses on, and the actions used (None: all, in order)."""

    run: Run
    seed: int
    losses: str = "full"
    actions: tuple[int, ...] | None = None
    group: str = ""
    config: MultiScopeConfig | None = None  # None: the defaults (tuning passes candidates here)


@dataclass(frozen=True)
class SimulatedRun:
    """A simulated run's detected pokes and the simulator's report (observability, sequence attempts)."""

    pokes: list[DetectedPoke]
    report: dict[str, Any]


def simulate(run: Run) -> SimulatedRun | str:
    """The pokes detected in a simulated run, or the planner's one-line reason when it could not plan them."""
    from panda_sim_bridge.core.actions import ActionError  # noqa: PLC0415

    report: dict[str, Any] = {}
    try:
        return SimulatedRun(simulate_pokes(run.settings(), report), report)
    except ActionError as err:
        return str(err)


@cache
def _model(name: str) -> ObjectModel:
    return load_object(name)


def _config(losses: str, base: MultiScopeConfig | None = None) -> MultiScopeConfig:
    """``base`` with the ablation row ``losses`` applied: a loss is scored where both the row and ``base`` score it.

    (Assigning the row's switches instead overrode a tuning candidate's own: every candidate that turned a loss
    off ran with all five.)
    """
    cfg = base or MultiScopeConfig()
    lw = cfg.losses
    p, c, f, g, m = LOSS_ROWS[losses]
    switches = {
        "use_p": p and lw.use_p,
        "use_c": c and lw.use_c,
        "use_f": f and lw.use_f,
        "use_gamma": g and lw.use_gamma,
        "use_m": m and lw.use_m,
    }
    return dataclasses.replace(cfg, losses=dataclasses.replace(cfg.losses, **switches))


def _errors(tool_mean: Array, probe_mean: Array, truth: tuple[Array, Array]) -> dict[str, Any]:
    """Translation (cm) and signed rotation (deg) errors of both objects, and the (x, z, theta) error of each."""
    values = pose_errors_cm_deg(tool_mean, probe_mean, list(truth))
    row: dict[str, Any] = {}
    for i, (name, est, gt) in enumerate((("tool", tool_mean, truth[0]), ("probe", probe_mean, truth[1]))):
        row[f"{name}_trans_cm"], row[f"{name}_rot_deg"] = values[2 * i], values[2 * i + 1]
        row[f"{name}_error_xz_theta"] = [*((est[:2] - gt[:2]) * 100).tolist(), row[f"{name}_rot_deg"]]
    return row


def _spread(res: ActionResult) -> dict[str, float]:
    """How diverse the selection was and how wide the tool's particle set ends, beside its error.

    ``ess_min`` / ``ess_final``: the smallest and the last step's effective sample size of the pair weights;
    ``parents_min``: the fewest distinct pairs a resampling kept; ``tool_std_cm``: the tool particles' weighted
    translation spread (the root of the x and z variances), to compare with ``tool_trans_cm`` (a set far narrower
    than its error is confidently wrong).
    """
    ess, parents = res.selection["ess"], res.selection["parents"]
    cov = res.tool.covariance
    return {
        "ess_min": float(ess.min()),
        "ess_final": float(ess[-1]),
        "parents_min": int(parents.min()) if len(parents) else len(res.tool.weights),
        "tool_std_cm": float(np.sqrt(max(cov[0, 0] + cov[1, 1], 0.0)) * 100),
    }


def diagnose(errors: dict[str, Any], truth_score: float, estimate_score: float) -> str:
    """The trial's class: ``converged``, ``search_failure`` or ``ambiguity``.

    ``converged``: both objects under 0.3 cm and 1.5 deg; else ``search_failure`` when the true pose pair scores
    better (lower S_OPP) than the estimate on the same data; else ``ambiguity`` (the data cannot tell them apart).
    """
    if all(errors[f"{o}_trans_cm"] < CONVERGED_CM and abs(errors[f"{o}_rot_deg"]) < CONVERGED_DEG for o in OBJECTS):
        return "converged"
    return "search_failure" if truth_score < estimate_score else "ambiguity"


def estimate(trial: Trial, simulated: SimulatedRun | list[DetectedPoke] | str) -> dict[str, Any]:
    """Estimate ``trial`` on its run's pokes; returns the trial's record.

    Per action the errors (cm, deg) and update time; the no-data baseline (the estimator's initial particle mean),
    task success, the diagnosis, the run's observability (a ``SimulatedRun``'s report); ``planned`` False when the
    run could not be planned (``simulated`` is its reason).
    """
    base: dict[str, Any] = {
        "group": trial.group,
        "tool": trial.run.tool,
        "seed": trial.seed,
        "sim_seed": trial.run.sim_seed,
        "losses": trial.losses,
        "truth": list(trial.run.truth),
        "probe_truth": list(trial.run.probe_truth),
        "noise_percent": trial.run.noise_percent,
    }
    if isinstance(simulated, str):
        return {**base, "planned": False, "planning_error": simulated}
    pokes = simulated.pokes if isinstance(simulated, SimulatedRun) else simulated
    if isinstance(simulated, SimulatedRun):
        base.update(simulated.report)
    cfg = _config(trial.losses, trial.config)
    filt = MultiScope(_model(trial.run.tool), _model("probe"), cfg, np.random.default_rng(trial.seed))
    truth = (np.array(trial.run.truth), np.array(trial.run.probe_truth))
    prior_mean = filt.prior_means
    order = list(range(len(pokes))) if trial.actions is None else list(trial.actions)
    per_action = []
    for k in order:
        res = filt.update(pokes[k].poke)
        per_action.append(
            {
                "action": k,
                "update_s": res.duration_s,
                "memory_dropped": res.memory_dropped,
                **_errors(res.tool.mean, res.probe.mean, truth),
                **_spread(res),
            }
        )
        final = res
    outcome = final_outcome(
        filt, trial.run.tool, (final.tool.mean, final.probe.mean), prior_mean, truth, trial.seed, per_action[-1]
    )
    return {**base, "planned": True, "actions_used": order, "per_action": per_action, **outcome}


def final_outcome(
    filt: MultiScope,
    tool: str,
    final: tuple[Array, Array],
    prior_mean: Sequence[Array],
    truth: tuple[Array, Array],
    seed: int,
    last: dict[str, Any],
) -> dict[str, Any]:
    """A trial's closing fields: its last errors, the no-data baseline's, S_OPP scores, diagnosis, task success.

    S_OPP of the estimate and of the truth, with and without memory; task success (estimate and baseline) for the
    wrench. ``final``: the (tool, probe) estimates after the last poke; ``last``: that poke's errors (``_errors``).
    """
    null = _errors(prior_mean[0], prior_mean[1], truth)
    scores, scores_c = filt.score_pose_pairs(
        np.stack([final[0], truth[0]]), np.stack([final[1], truth[1]]), np.random.default_rng(seed)
    )
    out: dict[str, Any] = {
        **{k: last[k] for k in METRICS},
        **{f"null_{k}": null[k] for k in METRICS},
        "score_estimate": float(scores[0]),
        "score_truth": float(scores[1]),
        # the same without the memory loss (S_C): truth better here but not above means memory decided it
        "score_estimate_no_memory": float(scores_c[0]),
        "score_truth_no_memory": float(scores_c[1]),
        "diagnosis": diagnose(last, float(scores[1]), float(scores[0])),
    }
    if tool == "wrench":
        out["task_success"] = task_success(final[0], truth[0])
        out["null_task_success"] = task_success(prior_mean[0], truth[0])
    return out
