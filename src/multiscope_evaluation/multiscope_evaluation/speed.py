"""Speed benchmark of the estimator core: one action, 8-action runs, noisy simulated runs, the CPF step, scaling.

Writes ``speed.json``. Figures are medians of repeated runs in this one process (shared machines are noisy).
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
import scipy.optimize

from multiscope_estimator.bench.provenance import provenance
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.contact import friction_cone_edges
from multiscope_estimator.core.filter.cpf import ClpSet, measure
from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.geometry.objects import ObjectModel, load_object
from multiscope_estimator.core.geometry.se3 import rotate_vectors, se2_to_matrix, transform_points
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.ranking import past_contacts, rank, ranking_belief
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.sensor import weight_matrix
from multiscope_estimator.core.sensing.synthetic import make_poke, poke_points
from multiscope_evaluation.runner import progress

NOISE_PERCENT = 8.0  # the accuracy benchmark's noisiest group
# noisy runs (sim seeds 0.. of that group), 5 updates each; with 3 the median of their 15 updates read 1.50-2.06 s
# on one VM within an hour, either side of the 1.5 s target
NOISY_RUNS = 5


def _run(
    tool: ObjectModel,
    probe: ObjectModel,
    cfg: MultiScopeConfig,
    seed: int,
    n_actions: int,
    ranked: list[float] | None = None,
) -> list[float]:
    """Update durations (s) of one synthetic run; ``ranked`` (a list) gets the next-poke ranking's after each."""
    rng = np.random.default_rng(seed)
    # pokes a probe held in the plane can make (as the simulated cell's): one through the tool is explained by no pose
    pts, nrm = poke_points(tool, n_actions, rng, probe=(probe, PROBE_TIP_OBJ))
    est = MultiScope(tool, probe, cfg, rng)
    zero = np.zeros(3)
    pokes = [make_poke(pts[k], nrm[k], zero, zero, PROBE_TIP_OBJ, rng, tilt=0.0) for k in range(n_actions)]
    return _updates(tool, est, pokes, ranked)


def _updates(tool: ObjectModel, est: MultiScope, pokes: list[Poke], ranked: list[float] | None) -> list[float]:
    """Update durations (s) of ``est`` over ``pokes``; ``ranked`` (a list) gets the next-poke ranking's after each."""
    durations, results = [], []
    policy = PolicyConfig()
    for p in pokes:
        t0 = time.perf_counter()
        results.append(est.update(p))
        durations.append(time.perf_counter() - t0)
        if ranked is not None:  # as the estimator node does after each update (every side: the simulated cell's)
            t0 = time.perf_counter()
            res = results[-1]
            rank(tool, *ranking_belief(res, policy), p.wrench_cov[0], policy, None, past_contacts(results))
            ranked.append(time.perf_counter() - t0)
    return durations


def noisy_updates(tool: ObjectModel, probe: ObjectModel, cfg: MultiScopeConfig, runs: int) -> dict[str, Any]:
    """Update plus ranking (s) per poke on the accuracy benchmark's noisiest runs (``noise_8``: 8 % wrench noise).

    Simulated pokes (pybullet, sim seeds 0.., as that group's), estimated with filter seed = sim seed. Noisy pokes
    are the hardest case of the update: the polish's cost stays above what noiseless pokes leave, and its wider
    searches run where that is not explained.
    """
    from multiscope_evaluation.trials import Run  # noqa: PLC0415 (pybullet only for this part)

    label = f"speed ({NOISE_PERCENT:g} % wrench noise, simulated)"
    out = simulated_updates(
        tool, probe, cfg, [Run("wrench", noise_percent=NOISE_PERCENT, sim_seed=s) for s in range(runs)], label
    )
    return {"noise_percent": NOISE_PERCENT, **out}


def cell_updates(tool: ObjectModel, probe: ObjectModel, cfg: MultiScopeConfig, runs: int) -> dict[str, Any]:
    """Update plus ranking (s) per poke on pokes of the simulated cell at ``cell`` fidelity (random truth).

    The cell's pokes are not explained to the microns the ideal simulator's are (a 2 mm base residual, friction, a
    Franka's wrench): the polish searches wider, as on a real cell.
    """
    from multiscope_evaluation.trials import random_truth_run  # noqa: PLC0415

    label = "speed (cell fidelity, simulated)"
    out = simulated_updates(tool, probe, cfg, [random_truth_run("wrench", s).at("cell") for s in range(runs)], label)
    return {"fidelity": "cell", **out}


def simulated_updates(
    tool: ObjectModel, probe: ObjectModel, cfg: MultiScopeConfig, runs: list[Any], label: str
) -> dict[str, Any]:
    """Update plus ranking (s) per poke over simulated ``runs`` (``trials.Run``), filter seed = sim seed."""
    from multiscope_evaluation.trials import simulate  # noqa: PLC0415 (pybullet only for this part)

    per_poke: list[float] = []
    for run in progress(runs, label):
        simulated = simulate(run)
        if isinstance(simulated, str):
            raise RuntimeError(f"run {run} could not be planned: {simulated}")
        ranked: list[float] = []
        est = MultiScope(tool, probe, cfg, np.random.default_rng(run.sim_seed))
        durations = _updates(tool, est, [d.poke for d in simulated.pokes], ranked)
        per_poke += [d + r for d, r in zip(durations, ranked, strict=True)]
    return {
        "runs": len(runs),
        "updates": len(per_poke),
        "update_plus_ranking_s_median": statistics.median(per_poke),
        "update_plus_ranking_s_max": max(per_poke),
    }


def cpf_speedup(tool: ObjectModel, n_opp: int, n_clp: int, repeats: int) -> dict[str, float]:
    """The batched CPF measurement step against a Python loop of ``scipy.optimize.nnls`` on the same inputs."""
    rng = np.random.default_rng(0)
    idx = rng.choice(len(tool.surface_points), (n_opp, n_clp))
    clps = ClpSet(tool.surface_points[idx], tool.surface_normals[idx])
    ee_T_obj = se2_to_matrix(rng.uniform([-0.03, -0.03, -0.8], [0.03, 0.03, 0.8], size=(n_opp, 3)))
    wrench = np.array([0.5, 0.2, -2.9, 0.05, -0.1, 0.01])
    weight = weight_matrix(np.zeros((6, 6)), (0.05, 0.005))
    cfg = MultiScopeConfig().cpf
    batched = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        measure(clps, ee_T_obj, wrench, weight, cfg)
        batched.append(time.perf_counter() - t0)
    pts = transform_points(ee_T_obj, clps.points_obj).reshape(-1, 3)
    edges = friction_cone_edges(rotate_vectors(ee_T_obj, clps.normals_obj), cfg.mu, cfg.n_edges).reshape(
        -1, cfg.n_edges, 3
    )
    chol = np.linalg.cholesky(weight).T
    loop = []
    for _ in range(max(1, repeats // 5)):
        t0 = time.perf_counter()
        for i in range(len(pts)):
            b_mat = np.vstack([edges[i].T, np.cross(pts[i], edges[i]).T])
            scipy.optimize.nnls(chol @ b_mat, chol @ wrench)
        loop.append(time.perf_counter() - t0)
    b, lp = statistics.median(batched), statistics.median(loop)
    return {"problems": float(len(pts)), "batched_s_median": b, "loop_s_median": lp, "speedup": lp / b}


def run_speed(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Run the benchmark, write ``out_dir/speed.json`` and return its content."""
    tool, probe = load_object("wrench"), load_object("probe")
    cfg = MultiScopeConfig()
    seeds = 2 if quick else 5
    ranked: list[float] = []
    # runs as long as the polish's window (refine.max_pokes, 8: also the most the policy comparison and auto poke):
    # the update's cost grows with the pokes it polishes over, and the live load benchmark's loop reaches 8
    n_run = cfg.refine.max_pokes
    runs = [_run(tool, probe, cfg, s, n_run, ranked) for s in progress(range(seeds), "speed (default runs)")]
    per_action = [d for r in runs for d in r]
    with_ranking = [d + r for d, r in zip(per_action, ranked, strict=True)]
    by_pokes = [statistics.median(with_ranking[k::n_run]) for k in range(n_run)]
    late = [v for k in range(5, n_run) for v in with_ranking[k::n_run]]  # after 6.. pokes
    scaling = []
    for n_opp, n_clp in progress([(o, c) for o in (10, 20, 50, 100) for c in (20, 50)], "speed (scaling)"):
        c = MultiScopeConfig(n_opp=n_opp, n_clp_min=n_clp)
        actions = 1 if n_opp >= 50 else 2
        if (n_opp, n_clp) == (50, 20):  # the 50-OPP target: a median of 3 actions, not one noisy sample
            actions = 3
        d = _run(tool, probe, c, 0, 1 if quick else actions)
        scaling.append({"n_opp": n_opp, "n_clp": n_clp, "per_action_s_median": statistics.median(d)})
    result: dict[str, Any] = {
        **provenance(),
        "tool": "wrench",
        "pokes": "analytic (synthetic.make_poke), the probe held in the plane at points it can touch (probe_clear)",
        "per_action_s_median": statistics.median(per_action),
        "full_run_s_median": statistics.median(sum(r) for r in runs),
        "runs": seeds,
        "ranking_s_median": statistics.median(ranked),
        "ranking_candidates": PolicyConfig().n_candidates,
        "update_plus_ranking_s_median": statistics.median(with_ranking),
        "update_plus_ranking_s_max": max(with_ranking),
        "pokes_per_run": n_run,
        "update_plus_ranking_s_median_by_pokes": by_pokes,  # index k: the update of the (k + 1)-th poke
        "update_plus_ranking_s_median_after_6_pokes": statistics.median(late) if late else None,
        "noisy": noisy_updates(tool, probe, cfg, 1 if quick else NOISY_RUNS),  # flat copies below, for BENCHMARKS.md
        "cell": cell_updates(tool, probe, cfg, 1 if quick else NOISY_RUNS),
        "cpf_step": cpf_speedup(tool, cfg.n_opp, 40, 20),
        "scaling": scaling,
    }
    result["noisy_update_plus_ranking_s_median"] = result["noisy"]["update_plus_ranking_s_median"]
    result["noisy_update_plus_ranking_s_max"] = result["noisy"]["update_plus_ranking_s_max"]
    at_50 = next(r["per_action_s_median"] for r in scaling if r["n_opp"] == 50 and r["n_clp"] == 20)
    result["targets"] = {
        "per_action_at_defaults_le_1.0_s": {"value": result["per_action_s_median"], "n_opp": cfg.n_opp},
        "per_action_at_50_opps_le_1.5_s": {"value": at_50},
        # judged under the hardest condition run: the slowest of the analytic pokes' median, their median from the
        # 6th poke on (the polish over the most pokes) and the noisy simulated pokes' median
        "update_plus_ranking_le_1.5_s": {
            "value": max(
                result["update_plus_ranking_s_median"],
                result["update_plus_ranking_s_median_after_6_pokes"] or 0.0,
                result["noisy"]["update_plus_ranking_s_median"],
            ),
            "noiseless": result["update_plus_ranking_s_median"],
            "noiseless_after_6_pokes": result["update_plus_ranking_s_median_after_6_pokes"],
            "noise_8_percent": result["noisy"]["update_plus_ranking_s_median"],
        },
    }
    result["cell_update_plus_ranking_s_median"] = result["cell"]["update_plus_ranking_s_median"]
    # issue 49: at the simulated cell's realistic fidelity, the update plus the ranking within 1.0 s per poke
    result["targets"]["cell_update_plus_ranking_le_1.0_s"] = {
        "value": result["cell_update_plus_ranking_s_median"],
        "met": result["cell_update_plus_ranking_s_median"] <= 1.0,
    }
    result["targets"]["per_action_at_defaults_le_1.0_s"]["met"] = result["per_action_s_median"] <= 1.0
    result["targets"]["per_action_at_50_opps_le_1.5_s"]["met"] = at_50 <= 1.5
    result["targets"]["update_plus_ranking_le_1.5_s"]["met"] = (
        result["targets"]["update_plus_ranking_le_1.5_s"]["value"] <= 1.5
    )
    for name, t in result["targets"].items():
        print(f"speed target {name}: {t['value']:.2f} s -> {'met' if t['met'] else 'MISSED'}")
    result["cpf_step_speedup_vs_loop"] = result["cpf_step"]["speedup"]
    result["cpf_step_speedup_vs_loop_large_batch"] = cpf_speedup(tool, 100, 50, 5)["speedup"]
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "speed.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return result
