"""One benchmark trial: simulated pokes (cached per simulated run) estimated with a given filter config and seed.

A *run* is one simulation (tool, ground truth, noise, action plan); as in the paper's Sec. VI-A, several filter seeds
are estimated on the same run's pokes ("10 MultiSCOPE trials on this set of actions"). Ablations re-estimate the same
pokes with losses switched off or with a single action.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from multiscope_bringup.sim_pipeline import DemoSettings, errors_cm_deg, simulate_pokes
from multiscope_estimator.core.config import LossWeights, MultiScopeConfig
from multiscope_estimator.core.grasp import sample_valid_grasps
from multiscope_estimator.core.multiscope import MultiScope
from multiscope_estimator.core.objects import ObjectModel, load_object
from multiscope_estimator.core.poke_detector import DetectedPoke
from multiscope_evaluation.task import task_success

Array = NDArray[np.float64]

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
    """One simulated run: the tool, the true in-hand pose of the tool, wrench noise (%), simulation seed."""

    tool: str
    truth: tuple[float, float, float] = (0.0, 0.0, 0.0)
    noise_percent: float = 0.0
    sim_seed: int = 0

    def settings(self) -> DemoSettings:
        """The simulator settings of this run (the probe's true pose is [0, 0, 0]_EE)."""
        return DemoSettings(
            tool=self.tool, tool_pose=self.truth, noise_percent=self.noise_percent, seed=self.sim_seed, actions=5
        )


@dataclass(frozen=True)
class Trial:
    """An estimation of a run: filter seed, losses on, and the actions used (None: all, in order)."""

    run: Run
    seed: int
    losses: str = "full"
    actions: tuple[int, ...] | None = None
    group: str = ""


def random_truth(tool: str, index: int) -> tuple[float, float, float]:
    """A valid grasp drawn uniformly inside the estimator's prior (the harder protocol); seeded by ``index``.

    Some draws leave no rim point the probe arm can reach; the benchmark then draws again with ``index + 1000``.
    """
    cfg = MultiScopeConfig()
    pose = sample_valid_grasps(load_object(tool), 1, cfg.prior_tool, cfg.gripper, np.random.default_rng(10_000 + index))
    return (float(pose[0, 0]), float(pose[0, 1]), float(pose[0, 2]))


def simulate(run: Run) -> list[DetectedPoke] | None:
    """The pokes detected in a simulated run; None when no reachable poke exists for its true pose."""
    from panda_sim_bridge.core.actions import ActionError  # noqa: PLC0415

    try:
        return simulate_pokes(run.settings())
    except ActionError:
        return None


@cache
def _model(name: str) -> ObjectModel:
    return load_object(name)


def _config(losses: str) -> MultiScopeConfig:
    p, c, f, g, m = LOSS_ROWS[losses]
    return dataclasses.replace(MultiScopeConfig(), losses=LossWeights(use_p=p, use_c=c, use_f=f, use_gamma=g, use_m=m))


def estimate(trial: Trial, pokes: list[DetectedPoke]) -> dict[str, Any]:
    """Estimate ``trial`` on its run's pokes; per action: errors (cm, deg, signed), update time; task success."""
    filt = MultiScope(_model(trial.run.tool), _model("probe"), _config(trial.losses), np.random.default_rng(trial.seed))
    truth = (np.array(trial.run.truth), np.zeros(3))
    order = list(range(len(pokes))) if trial.actions is None else list(trial.actions)
    per_action = []
    for k in order:
        res = filt.update(pokes[k].poke)
        row: dict[str, Any] = {"action": k, "update_s": res.duration_s}
        errors = errors_cm_deg(res, list(truth))  # tool trans, tool rot, probe trans, probe rot
        for i, (name, est, gt) in enumerate((("tool", res.tool, truth[0]), ("probe", res.probe, truth[1]))):
            row[f"{name}_trans_cm"], row[f"{name}_rot_deg"] = errors[2 * i], errors[2 * i + 1]
            row[f"{name}_error_xz_theta"] = [*((est.mean[:2] - gt[:2]) * 100).tolist(), row[f"{name}_rot_deg"]]
        per_action.append(row)
        final = res
    out: dict[str, Any] = {
        "group": trial.group,
        "tool": trial.run.tool,
        "seed": trial.seed,
        "losses": trial.losses,
        "actions_used": order,
        "truth": list(trial.run.truth),
        "noise_percent": trial.run.noise_percent,
        "per_action": per_action,
        **{k: per_action[-1][k] for k in ("tool_trans_cm", "tool_rot_deg", "probe_trans_cm", "probe_rot_deg")},
    }
    if trial.run.tool == "wrench":
        out["task_success"] = task_success(final.tool.mean, truth[0])
    return out
