"""``protocols.cell`` of ``accuracy.json``: the estimator where a real cell's user stands (issue 49).

Each trial is one in-loop run (``run_sim_demo``): random truth for both objects (``trials.random_truth_run``), the
active policy (the estimator's recommendation after each poke: what a real cell runs), the simulated cell at a
fidelity (``panda_sim_bridge.core.fidelity``). A trial's record has the fields ``accuracy.summarise`` reads, so the
cell's summaries are those of ``protocols.random_truth``: the no-data baseline (the estimator's own initial prior
mean for that filter seed), the diagnosis (S_OPP of the estimate against the truth's on the same pokes), task success.

Groups: ``tools.<tool>`` at ``cell`` and the same trials at ``ideal`` (the side-by-side), each deviation alone on
the wrench (``deviations.<name>``), and the wrench at ``cell`` with the base residual swept
(``base_residual_sweep``, ``SWEEP_MM``; the rotation scales with it, ``SWEEP_DEG_PER_MM``).

How a recommended poke becomes motion (``DemoSettings.execution``): at ``cell``, in the sweep and in the deviation
``execution`` (the ideal simulator otherwise), the poke executor's core (``multiscope_bringup.executor``) plans it
from the estimates and the simulator runs the command against the truth, misses included; ``ideal`` and the other
deviations alone keep the oracle's execution (the true mesh's ray-cast), so each measures its deviation only.
"""

from __future__ import annotations

import dataclasses
import statistics
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from multiscope_bringup.sim_pipeline import DemoRow, run_sim_demo
from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.pipeline import EstimationPipeline
from multiscope_evaluation.runner import run_two_stage
from multiscope_evaluation.trials import _errors, _model, final_outcome, random_truth_run
from panda_sim_bridge.core.fidelity import DEVIATIONS, fidelity_named, with_base_residual

POKES = 5  # pokes per run, as the random-truth protocol's
SWEEP_MM = (0.0, 1.0, 2.0, 4.0, 7.0)
SWEEP_DEG_PER_MM = 0.1  # the residual's rotation at each step of the sweep: the default 2 mm goes with 0.2 deg

# (tool, group name, sim seed, filter seed, base residual in mm or -1 for the fidelity's own); the group is a
# fidelity name or ``EXECUTION`` (the ideal simulator, the executor's execution)
Job = tuple[str, str, int, int, float]
Summarise = Callable[[Sequence[dict[str, Any]]], dict[str, Any]]
EXECUTION = "execution"  # the deviation of executing pokes without the truth
GROUPS_EXECUTED = ("cell", EXECUTION)  # groups whose pokes the executor makes (the sweep's too, at cell)


def execution_of(group: str) -> str:
    """``DemoSettings.execution`` of a group: the executor where the cell's pokes are measured, else the oracle."""
    return "executor" if group in GROUPS_EXECUTED else "oracle"


def cell_trial(job: Job) -> dict[str, Any]:
    """One in-loop run at a fidelity; its record (``accuracy.summarise``'s fields plus the update times)."""
    tool, name, sim_seed, filter_seed, residual_mm = job
    run = random_truth_run(tool, sim_seed)
    fidelity = fidelity_named("ideal" if name == EXECUTION else name)
    if residual_mm >= 0:
        fidelity = with_base_residual(fidelity, residual_mm * 1e-3, np.radians(residual_mm * SWEEP_DEG_PER_MM))
    execution = execution_of(name)
    settings = dataclasses.replace(
        run.settings(), actions=POKES, policy="active", filter_seed=filter_seed, fidelity=fidelity,
        execution=execution,
    )  # fmt: skip
    base: dict[str, Any] = {
        "group": name if residual_mm < 0 else f"sweep:{residual_mm:g}",
        "tool": tool,
        "fidelity": fidelity.name,
        "execution": execution,
        "seed": filter_seed,
        "sim_seed": sim_seed,
        "truth": list(run.truth),
        "probe_truth": list(run.probe_truth),
        "residual_mm": residual_mm,
    }
    rows: list[DemoRow] = []
    report: dict[str, Any] = {}
    pipelines: list[EstimationPipeline] = []
    from panda_sim_bridge.core.actions import ActionError  # noqa: PLC0415

    try:
        run_sim_demo(settings, None, rows.append, report=report, pipeline_out=pipelines)
    except ActionError as err:
        return {**base, "planned": False, "planning_error": str(err)}
    base.update(report)
    # planning success: the run made its touching pokes (each one detected) within its attempts
    if len(rows) < POKES:
        return {**base, "planned": False, "planning_error": f"{len(rows)} of {POKES} pokes detected"}
    truth = (np.array(run.truth), np.array(run.probe_truth))
    cfg = settings.estimator
    prior = MultiScope(_model(tool), _model("probe"), cfg, np.random.default_rng(filter_seed)).prior_means
    per_action = [
        {"action": r.action, "update_s": r.update_s, **_errors(np.array(r.tool_mean), np.array(r.probe_mean), truth)}
        for r in rows
    ]
    filt = pipelines[0].filter
    assert isinstance(filt, MultiScope)
    final = (np.array(rows[-1].tool_mean), np.array(rows[-1].probe_mean))
    outcome = final_outcome(filt, tool, final, prior, truth, filter_seed, per_action[-1])
    return {**base, "planned": True, "per_action": per_action, **outcome}


def _keep(job: Job, record: dict[str, Any]) -> dict[str, Any]:
    return record


def plan_jobs(tools: Sequence[str], sets: int, seeds: int, deviation_sets: int) -> list[Job]:
    """The protocol's trials: cell and ideal per tool; with the wrench each deviation alone and the sweep."""
    jobs: list[Job] = []
    for tool in tools:
        for name in ("cell", "ideal"):
            jobs += [(tool, name, s, f, -1.0) for s in range(sets) for f in range(seeds)]
    if "wrench" not in tools:
        return jobs
    for name in (*DEVIATIONS, EXECUTION):
        jobs += [("wrench", name, s, 0, -1.0) for s in range(deviation_sets)]
    for mm in SWEEP_MM:
        jobs += [("wrench", "cell", s, 0, mm) for s in range(deviation_sets)]
    return jobs


def run_cell_protocol(
    summarise: Summarise,
    tools: Sequence[str],
    sets: int = 10,
    seeds: int = 3,
    deviation_sets: int = 10,
    **runner: Any,
) -> dict[str, Any]:
    """``protocols.cell`` (the module docstring); ``runner``: ``run_two_stage``'s scheduler, workers, in_process."""
    jobs = plan_jobs(tools, sets, seeds, deviation_sets)
    _, records = run_two_stage(cell_trial, jobs, _keep, [(job, i) for i, job in enumerate(jobs)], desc="cell", **runner)
    return summarise_cell(summarise, records)


def summarise_cell(summarise: Summarise, records: list[dict[str, Any]]) -> dict[str, Any]:
    """``protocols.cell`` from its trials' records (``cell_trial``): per tool, per deviation, the sweep."""
    tools = list(dict.fromkeys(r["tool"] for r in records))
    deviations = (*DEVIATIONS, EXECUTION)
    deviation_sets = len({r["sim_seed"] for r in records if r["group"] in deviations}) or 0

    def group(tool: str, name: str) -> list[dict[str, Any]]:
        return [r for r in records if r["tool"] == tool and r["group"] == name]

    def summary(recs: list[dict[str, Any]]) -> dict[str, Any]:
        out = summarise(recs)
        planned = [r for r in recs if r["planned"]]
        if planned:
            out["update_s_median"] = statistics.median(a["update_s"] for r in planned for a in r["per_action"])
            out["planner_fallbacks_mean"] = statistics.fmean(r.get("planner_fallbacks", 0) for r in planned)
        executed = [r for r in recs if r.get("execution") == "executor"]
        if executed:  # what the executor met: lines that missed, pokes it could not plan, the prior's lines
            for key in ("executor_misses", "executor_unplanned", "executor_prior_fallbacks"):
                out[f"{key}_mean"] = statistics.fmean(r.get(key, 0) for r in executed)
        return out

    def brief(recs: list[dict[str, Any]]) -> dict[str, Any]:
        s = summary(recs)
        keys = ("trials", "tool_trans_cm_mean", "tool_trans_cm_median", "tool_abs_rot_deg_mean", "task_success_rate",
                "probe_trans_cm_mean", "null_probe_trans_cm_mean", "update_s_median", "planning_success_rate",
                "executor_misses_mean")  # fmt: skip
        return {k: s.get(k) for k in keys}

    doc: dict[str, Any] = {
        "description": "random truth for both objects, the active policy in the loop, the simulated cell at "
        "'cell' fidelity (every deviation of panda_sim_bridge.core.fidelity on); 'ideal' the same trials on the "
        "estimator's own model",
        "tools": {t: summary(group(t, "cell")) for t in tools},
        "ideal": {t: summary(group(t, "ideal")) for t in tools},
        "records": records,
    }
    if "wrench" in tools:
        doc["deviations"] = {d: {"wrench": brief(group("wrench", d))} for d in deviations}
        doc["base_residual_sweep"] = [
            {"residual_mm": mm, "rotation_deg": mm * SWEEP_DEG_PER_MM, **brief(group("wrench", f"sweep:{mm:g}"))}
            for mm in SWEEP_MM
        ]
        # the ideal on the deviations' own trials (sim seeds 0..deviation_sets-1, filter seed 0): the 2x rule's base
        ideal_same = [r for r in group("wrench", "ideal") if r["seed"] == 0 and r["sim_seed"] < deviation_sets]
        doc["deviations_ideal"] = {"wrench": brief(ideal_same)}
    return doc
