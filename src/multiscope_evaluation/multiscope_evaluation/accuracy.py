"""``multiscope benchmark accuracy``: the honest protocol first, then the paper's experiments; trials on Dask.

Groups: ``random_truth`` (the headline: for every tool, ``ACTION_SETS`` simulated runs, each with both true in-hand
poses drawn among the valid grasps of the estimator's prior and its own action set, times ``FILTER_SEEDS``), ``main``
(the paper's protocol: truth [0, 0, 0]_EE, 10 filter seeds on one action set, Table III / Sec. VI-A), ``noise_5`` /
``noise_8`` (wrench, Sec. VI-A3, a fresh noise draw per trial), ``loss:<row>`` (Table I, 5 seeds) and
``action:<k>`` (Table II). Every summary carries the no-data baseline (the estimator's initial particle mean on the
same trials), medians beside means, the mean absolute rotation error and the diagnosis counts.
Seeds: benchmark action sets are sim seeds 0..ACTION_SETS-1 and filter seeds 0..; tuning uses seeds >= 1000 only.
"""

from __future__ import annotations

import dataclasses
import json
import os
import statistics
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from multiscope_estimator.bench.provenance import provenance
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.multiscope import OBJECTS
from multiscope_evaluation.runner import run_two_stage
from multiscope_evaluation.trials import LOSS_ROWS, METRICS, Run, Trial, estimate, random_truth_run, simulate

TOOLS = ("wrench", "hex_key", "pawl", "gear")
ACTION_SETS = 10  # random_truth: simulated runs per tool (sim seeds 0..9)
FILTER_SEEDS = 3  # random_truth: filter seeds per run
DIAGNOSES = ("converged", "search_failure", "ambiguity")


def plan(trials: int, quick: bool, fidelity: str = "ideal") -> list[Trial]:
    """Every trial of the suite (``quick``: a few wrench trials touching each code path), simulated at ``fidelity``."""
    out: list[Trial] = []
    tools = ("wrench",) if quick else TOOLS
    sets, seeds = (2, 1) if quick else (ACTION_SETS, FILTER_SEEDS)
    for tool in tools:
        for s in range(sets):
            run = random_truth_run(tool, s)
            out += [Trial(run, seed, group="random_truth") for seed in range(seeds)]
        out += [Trial(Run(tool), seed, group="main") for seed in range(trials)]
    if not quick:
        for pct in (5.0, 8.0):
            out += [
                Trial(Run("wrench", noise_percent=pct, sim_seed=i), i, group=f"noise_{pct:g}") for i in range(trials)
            ]
    # Table I's comparison is of the filter's losses: with the polish on, it refits the pokes whatever losses the
    # filter used (every row 0.00-0.01 cm in the run at f966d36), so the rows run with the polish off, "full"
    # included; the defaults (polish on) are the row "full, polish on" (the paper-protocol wrench trials)
    rows = ["L_P,L_C,L_F"] if quick else list(LOSS_ROWS)
    no_polish = MultiScopeConfig(refine=dataclasses.replace(MultiScopeConfig().refine, enabled=False))
    for row in rows:
        out += [
            Trial(Run("wrench"), seed, losses=row, group=f"loss:{row}", config=no_polish)
            for seed in range(min(trials, 5))
        ]
    for k in range(1 if quick else 5):
        out += [Trial(Run("wrench"), seed, actions=(k,), group=f"action:{k + 1}") for seed in range(trials)]
    return out if fidelity == "ideal" else [dataclasses.replace(t, run=t.run.at(fidelity)) for t in out]


def _stats(values: Sequence[float]) -> tuple[float, float, float]:
    """Mean, sample standard deviation (0 for one value) and median."""
    return (
        statistics.fmean(values),
        statistics.stdev(values) if len(values) > 1 else 0.0,
        statistics.median(values),
    )


def summarise(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Statistics of a group of trial records.

    Per metric mean, std, median (and of |rotation|), the no-data baseline of the same trials, task success,
    diagnosis counts, planning success and the error per action (median, quartiles).
    """
    planned = [r for r in records if r["planned"]]
    out: dict[str, Any] = {
        "trials": len(planned),
        "action_sets": len({(r["sim_seed"], tuple(r["truth"]), tuple(r["probe_truth"])) for r in records}),
        "planning_success_rate": len(planned) / len(records) if records else None,
    }
    if not planned:
        return out
    for m in METRICS:
        out[f"{m}_mean"], out[f"{m}_std"], out[f"{m}_median"] = _stats([r[m] for r in planned])
        out[f"null_{m}_mean"], _, out[f"null_{m}_median"] = _stats([r[f"null_{m}"] for r in planned])
    for obj in OBJECTS:
        out[f"{obj}_abs_rot_deg_mean"] = statistics.fmean(abs(r[f"{obj}_rot_deg"]) for r in planned)
        out[f"null_{obj}_abs_rot_deg_mean"] = statistics.fmean(abs(r[f"null_{obj}_rot_deg"]) for r in planned)
    successes = [r["task_success"] for r in planned if "task_success" in r]
    out["task_success_rate"] = sum(successes) / len(successes) if successes else None
    null_successes = [r["null_task_success"] for r in planned if "null_task_success" in r]
    out["null_task_success_rate"] = sum(null_successes) / len(null_successes) if null_successes else None
    out["diagnosis"] = {d: sum(r["diagnosis"] == d for r in planned) for d in DIAGNOSES}
    # of the ambiguities, those where the truth wins once the memory loss is left out: memory locked a wrong answer in
    out["ambiguity_truth_better_without_memory"] = sum(
        r["diagnosis"] == "ambiguity" and r["score_truth_no_memory"] < r["score_estimate_no_memory"] for r in planned
    )
    # the simulator's linearised observability of each run's pokes (panda_sim_bridge.core.observability)
    obs = [r["observability"]["tool_worst_std_mm"] for r in planned if "observability" in r]
    if obs:
        finite = [v for v in obs if v is not None]
        out["observability"] = {
            "tool_worst_std_mm_median": statistics.median(finite) if finite else None,
            "unobservable": len(obs) - len(finite),
            "sequence_attempts_mean": statistics.fmean(r.get("sequence_attempts", 1) for r in planned),
        }
    # the selection's diversity after the last poke (trials.estimate's per-action spread), medians over trials
    finals = [r["per_action"][-1] for r in planned if "ess_min" in r["per_action"][-1]]
    if finals:
        out["selection"] = {
            k: statistics.median(f[k] for f in finals) for k in ("ess_min", "ess_final", "parents_min", "tool_std_cm")
        }
        # error over spread: about 1 for a calibrated particle set, far above when it is confidently wrong
        out["selection"]["tool_error_over_std"] = statistics.median(
            f["tool_trans_cm"] / max(f["tool_std_cm"], 1e-6) for f in finals
        )
    # memory dropout (Delta_C): how many of a trial's actions lost their memory, mean over trials
    if all("memory_dropped" in a for r in planned for a in r["per_action"]):
        out["memory_drops_mean"] = statistics.fmean(sum(a["memory_dropped"] for a in r["per_action"]) for r in planned)
    per_action: list[dict[str, float]] = []
    for k in range(min(len(r["per_action"]) for r in planned)):
        errs = sorted(r["per_action"][k]["tool_trans_cm"] for r in planned)
        q = statistics.quantiles(errs, n=4) if len(errs) > 1 else [errs[0]] * 3
        per_action.append({"median": statistics.median(errs), "q25": q[0], "q75": q[2]})
    out["tool_trans_cm_per_action"] = per_action
    return out


def run_accuracy(
    out_dir: Path,
    trials: int = 10,
    quick: bool = False,
    log: Callable[[str], None] = print,
    scheduler: str | None = None,
    workers: int | None = None,
    in_process: bool = False,
    fidelity: str = "ideal",
) -> dict[str, Any]:
    """Run the suite (Dask, see ``runner``), write the figures; returns the JSON document of ``accuracy.json``."""
    import time  # noqa: PLC0415

    prov = provenance()  # the code the trials run (HEAD may move while they do)
    t0 = time.monotonic()
    out_dir.mkdir(parents=True, exist_ok=True)
    suite = plan(trials, quick, fidelity)
    runs = sorted({t.run for t in suite}, key=repr)
    index = {run: i for i, run in enumerate(runs)}
    where = "in process" if in_process else (f"scheduler {scheduler}" if scheduler else "a local Dask cluster")
    log(f"accuracy: {len(runs)} simulated runs, {len(suite)} trials, on {where}")
    pokes, records = run_two_stage(
        simulate,
        runs,
        estimate,
        [(t, index[t.run]) for t in suite],
        scheduler=scheduler,
        workers=workers,
        in_process=in_process,
        desc="accuracy",
    )
    log(f"accuracy: simulated and estimated in {time.monotonic() - t0:.0f} s")
    short = sorted(repr(r) for r, p in zip(runs, pokes, strict=True) if not isinstance(p, str) and len(p.pokes) < 5)
    if short:
        raise RuntimeError(f"runs with fewer than 5 detected pokes: {short}")
    failed = {repr(r): p for r, p in zip(runs, pokes, strict=True) if isinstance(p, str)}
    groups: dict[str, list[dict[str, Any]]] = {}
    for rec in records:
        key = f"{rec['group']}/{rec['tool']}" if rec["group"] in ("main", "random_truth") else rec["group"]
        groups.setdefault(key, []).append(rec)

    def of(prefix: str, sep: str) -> dict[str, Any]:
        return {k.split(sep, 1)[1]: summarise(v) for k, v in groups.items() if k.startswith(prefix)}

    doc: dict[str, Any] = {
        **prov,
        "quick": quick,
        "trials_per_configuration": trials,
        "wall_s": round(time.monotonic() - t0, 1),
        "fidelity": fidelity,
        "processes": 1 if in_process else (workers or os.cpu_count() or 1),
        "scheduler": scheduler or ("in process" if in_process else "LocalCluster"),
        "unplanned_runs": failed,
        "protocols": {
            "random_truth": {
                "description": "both true in-hand poses uniform among valid grasps inside the estimator's prior, "
                "one simulated action set per sim seed, several filter seeds per set",
                "tools": of("random_truth/", "/"),
            }
        },
        "tools": of("main/", "/"),
        "noise": {k.split("_")[1]: summarise(v) for k, v in groups.items() if k.startswith("noise_")},
        "loss_ablation": of("loss:", ":"),
        "action_ablation": of("action:", ":"),
        "records": records,
    }
    doc["loss_ablation"]["full, polish on"] = doc["tools"]["wrench"]
    from multiscope_evaluation.clp_init import run_clp_study, write_clp_figure  # noqa: PLC0415

    wrench_run = pokes[index[Run("wrench").at(fidelity)]]
    assert not isinstance(wrench_run, str)
    study = {**provenance(), **run_clp_study(wrench_run.pokes[3].poke, seeds=3 if quick else 20)}
    doc["clp_init"] = study
    figure = write_clp_figure(study, out_dir / "clp_init.png", doc["commit"])
    if not quick:
        (out_dir / "clp_init.json").write_text(json.dumps(study, indent=2) + "\n", encoding="utf-8")
    from multiscope_evaluation.figures import write_figures  # noqa: PLC0415

    doc["figures"] = [str(p.name) for p in [*write_figures(doc, out_dir), figure]]
    return doc
