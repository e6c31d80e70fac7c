"""When to stop poking: the estimate is settled (``settled``), which alone stops; the ranking's own rule is reported.

``stop_rule`` is what ``policy.rank`` reports with its ranking (no candidate expected to help, or the particles
tight); ``stop_decision`` is what the node and the simulator's ``--actions auto`` act on. Deterministic.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.se3 import wrap_angle
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.ranked import Ranking

Array = NDArray[np.float64]


def settled(results: Sequence[ActionResult], config: PolicyConfig) -> str:
    """Why the tool estimate is settled (``PolicyConfig.settle_pokes``), or ``""`` where it is not (or the rule is off).

    Reads the last two updates' tool means and the last polish's cost and pokes (``ActionResult.refinement``).
    """
    if len(results) < 2 or results[-1].refinement.get("applied") != 1.0 or "pokes" not in results[-1].refinement:
        return ""
    polish = results[-1].refinement
    cost = polish["cost"] - polish.get("noise_cost", 0.0)
    return settled_step(results[-2].tool.mean, results[-1].tool.mean, cost, polish["pokes"], len(results), config)


def settled_step(previous: Array, mean: Array, cost: float, pokes: float, updates: int, config: PolicyConfig) -> str:
    """``settled`` of one step: the tool mean before and after the last poke, the polish's cost over ``pokes``.

    ``cost``: the polish's cost less the part the pokes' wrench offset explains (``Refined.noise_cost``): noisy
    pokes leave about 0.7-1 per poke even at the truth, above ``settle_cost_per_poke``. Adopted by a rule written
    before the run (d4ae557's message): ``auto`` on sim seeds 1010-1019 at 5 % wrench noise (random truth, at
    most 8 pokes) stopped after 4.50 pokes on average against 7.10 with the cost alone (which stopped only 3 of
    10 runs before the 8th poke), task success at the stop 9 against 10 of 10.
    """
    if config.settle_pokes < 1 or updates < max(config.settle_pokes, 2):
        return ""
    per_poke = cost / max(pokes, 1.0)
    step = np.asarray(mean, dtype=np.float64) - np.asarray(previous, dtype=np.float64)
    moved, turn = float(np.hypot(step[0], step[1])), abs(float(wrap_angle(step[2])))
    if per_poke > config.settle_cost_per_poke or moved > config.settle_m or turn > config.settle_rad:
        return ""
    return (
        f"the estimate explains every poke (polished cost {per_poke:.2f} per poke beyond the wrench offset's) and"
        f" the last one moved it {moved * 1e3:.2f} mm and {np.rad2deg(turn):.2f} deg"
    )


def stop_decision(ranking: Ranking, results: Sequence[ActionResult], config: PolicyConfig) -> tuple[bool, str]:
    """Whether to stop after ``results`` and why: only where the estimate is ``settled``.

    The ranking's own rule (``stop_rule``: no candidate expected to help, or the particles tight) reads the particles,
    whose spread ends far narrower than the error, so it is reported in the reason but stops nothing. Why: in the
    random-truth policy benchmark at 950f333 two of the four ``auto`` runs that failed the task stopped on it after
    3 and 5 pokes at polished costs of 0.9 and 4.1 per poke, 1.6 and 1.4 cm off. On tuning seeds 1000-1019 (wrench,
    ``diagnose tune_policy`` at adf50ad, policy_tuning.jsonl) it still stopped four of twenty runs after 2-3 pokes
    with the pokes explained (0.04-0.5 per poke) and the tool 0.3-0.6 cm off: ``auto`` 4.05 pokes, 80 % task
    success, where ``settled`` alone (``diagnose tune_stop`` on the same run's ``active``) stops after 4.40 pokes
    at 90 %. ``settled`` was tuned by such replays, which assume no other stop.
    """
    done = settled(results, config)
    if done:
        return True, done
    if ranking.stop:
        return False, f"{ranking.reason}, but the estimate has not settled"
    return False, ranking.reason


def stop_rule(std: Array, info: Array, config: PolicyConfig) -> tuple[bool, str]:
    """The stopping rule: no candidate is expected to help, or the tool pose (standard deviations) is tight."""
    best = float(info.max()) if len(info) else 0.0
    if best < config.stop_information:
        return True, f"the best candidate's expected information {best:.2f} nats is below {config.stop_information}"
    if std[0] < config.stop_std_m and std[1] < config.stop_std_m and std[2] < config.stop_std_rad:
        return True, (
            f"the tool pose is within {std[0] * 1e3:.2f} / {std[1] * 1e3:.2f} mm and {np.rad2deg(std[2]):.2f} deg"
            " (one standard deviation)"
        )
    return False, f"the best candidate is expected to give {best:.2f} nats"
