"""``multiscope benchmark accuracy``: the paper's simulated experiments plus a harder protocol, in parallel.

Stage 1 simulates every run once (processes over the cores); stage 2 estimates every trial on its run's pokes.
Groups: ``main`` (each tool, truth [0, 0, 0]_EE, 10 seeds on one action set, Table III / Sec. VI-A),
``random_gt`` (truth drawn inside the prior per trial, its own simulation), ``noise_5`` / ``noise_8`` (wrench,
Sec. VI-A3, a fresh noise draw per trial), ``loss:<row>`` (Table I, 5 seeds) and ``action:<k>`` (Table II).
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
import statistics
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from multiscope_estimator.bench.provenance import provenance
from multiscope_estimator.core.poke_detector import DetectedPoke
from multiscope_evaluation.trials import LOSS_ROWS, Run, Trial, estimate, random_truth, simulate

TOOLS = ("wrench", "hex_key", "pawl", "gear")
METRICS = ("tool_trans_cm", "tool_rot_deg", "probe_trans_cm", "probe_rot_deg")


def plan(trials: int, quick: bool) -> list[Trial]:
    """Every trial of the suite (``quick``: a few wrench trials touching each code path)."""
    out: list[Trial] = []
    tools = ("wrench",) if quick else TOOLS
    for tool in tools:
        out += [Trial(Run(tool), seed, group="main") for seed in range(trials)]
        n_random = 1 if quick else trials
        out += [Trial(Run(tool, random_truth(tool, i), sim_seed=i), i, group="random_gt") for i in range(n_random)]
    if not quick:
        for pct in (5.0, 8.0):
            out += [
                Trial(Run("wrench", noise_percent=pct, sim_seed=i), i, group=f"noise_{pct:g}") for i in range(trials)
            ]
    rows = ["L_P,L_C,L_F"] if quick else [r for r in LOSS_ROWS if r != "full"]
    for row in rows:
        out += [Trial(Run("wrench"), seed, losses=row, group=f"loss:{row}") for seed in range(min(trials, 5))]
    for k in range(1 if quick else 5):
        out += [Trial(Run("wrench"), seed, actions=(k,), group=f"action:{k + 1}") for seed in range(trials)]
    return out


def _redraw(trial: Trial, attempt: int) -> Trial:
    truth = random_truth(trial.run.tool, trial.seed + 1000 * attempt)
    return dataclasses.replace(trial, run=dataclasses.replace(trial.run, truth=truth))


def _estimate_job(job: tuple[Trial, list[DetectedPoke]]) -> dict[str, Any]:
    return estimate(*job)


def summarise(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Mean and standard deviation (sample) of each metric, task success rate, and the trial count."""
    out: dict[str, Any] = {"trials": len(records)}
    for m in METRICS:
        values = [r[m] for r in records]
        out[f"{m}_mean"] = statistics.fmean(values)
        out[f"{m}_std"] = statistics.stdev(values) if len(values) > 1 else 0.0
    successes = [r["task_success"] for r in records if "task_success" in r]
    out["task_success_rate"] = sum(successes) / len(successes) if successes else None
    per_action: list[dict[str, float]] = []
    n_actions = min(len(r["per_action"]) for r in records)
    for k in range(n_actions):
        errs = sorted(r["per_action"][k]["tool_trans_cm"] for r in records)
        q = statistics.quantiles(errs, n=4) if len(errs) > 1 else [errs[0]] * 3
        per_action.append({"median": statistics.median(errs), "q25": q[0], "q75": q[2]})
    out["tool_trans_cm_per_action"] = per_action
    return out


def run_accuracy(
    out_dir: Path, trials: int = 10, quick: bool = False, log: Callable[[str], None] = print
) -> dict[str, Any]:
    """Run the suite, write ``accuracy.json`` and the figures; returns the JSON document."""
    import time  # noqa: PLC0415

    t0 = time.monotonic()
    suite = plan(trials, quick)
    runs = sorted({t.run for t in suite}, key=repr)
    workers = max(1, os.cpu_count() or 1)
    log(f"accuracy: {len(runs)} simulated runs, {len(suite)} trials, {workers} processes")
    redrawn = 0
    # spawn, not fork: a caller may hold DDS threads (rclpy) whose locks a forked child would inherit held
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        pokes = dict(zip(runs, pool.map(simulate, runs), strict=True))
        for attempt in range(1, 6):  # random truths the probe cannot reach are drawn again (counted)
            bad = {t for t in suite if pokes[t.run] is None and t.group == "random_gt"}
            if not bad:
                break
            redrawn += len(bad)
            suite = [
                dataclasses.replace(
                    t, run=dataclasses.replace(t.run, truth=random_truth(t.run.tool, t.seed + 1000 * attempt))
                )
                if t in bad
                else t
                for t in suite
            ]
            fresh = sorted({t.run for t in suite if t.run not in pokes}, key=repr)
            pokes.update(zip(fresh, pool.map(simulate, fresh), strict=True))
        log(f"accuracy: simulated in {time.monotonic() - t0:.0f} s ({redrawn} unreachable random truths redrawn)")
        short = sorted({repr(t.run) for t in suite if len(pokes[t.run] or []) < 5})
        if short:
            raise RuntimeError(f"runs with fewer than 5 detected pokes: {short}")
        jobs = [(t, pokes[t.run] or []) for t in suite]
        records = list(pool.map(_estimate_job, jobs, chunksize=1))
    log(f"accuracy: estimated in {time.monotonic() - t0:.0f} s")
    groups: dict[str, list[dict[str, Any]]] = {}
    for rec in records:
        key = f"{rec['group']}/{rec['tool']}" if rec["group"] in ("main", "random_gt") else rec["group"]
        groups.setdefault(key, []).append(rec)
    doc: dict[str, Any] = {
        **provenance(),
        "quick": quick,
        "trials_per_configuration": trials,
        "wall_s": round(time.monotonic() - t0, 1),
        "processes": workers,
        "random_truths_redrawn": redrawn,
        "tools": {k.split("/")[1]: summarise(v) for k, v in groups.items() if k.startswith("main/")},
        "random_gt": {k.split("/")[1]: summarise(v) for k, v in groups.items() if k.startswith("random_gt/")},
        "noise": {k.split("_")[1]: summarise(v) for k, v in groups.items() if k.startswith("noise_")},
        "loss_ablation": {k.split(":")[1]: summarise(v) for k, v in groups.items() if k.startswith("loss:")},
        "action_ablation": {k.split(":")[1]: summarise(v) for k, v in groups.items() if k.startswith("action:")},
        "records": records,
    }
    doc["loss_ablation"]["full"] = doc["tools"]["wrench"]
    from multiscope_evaluation.clp_init import run_clp_study, write_clp_figure  # noqa: PLC0415

    wrench_run = pokes[Run("wrench")]
    assert wrench_run is not None
    study = {**provenance(), **run_clp_study(wrench_run[3].poke, seeds=3 if quick else 20)}
    doc["clp_init"] = study
    figure = write_clp_figure(study, out_dir / "clp_init.png", doc["commit"])
    if not quick:
        (out_dir / "clp_init.json").write_text(json.dumps(study, indent=2) + "\n", encoding="utf-8")
    from multiscope_evaluation.figures import write_figures  # noqa: PLC0415

    doc["figures"] = [str(p.name) for p in [*write_figures(doc, out_dir), figure]]
    return doc
