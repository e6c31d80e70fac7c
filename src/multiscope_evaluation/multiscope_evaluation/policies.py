"""Policy comparison on the random-truth protocol: ``active``, ``spread`` and ``random`` next-poke selection.

``active``: the estimator chooses (``core/policy/ranking.py``); ``spread``: the simulator's planner of novel directions;
``random``: any reachable poke.

Each trial is one simulated run of up to ``MAX_POKES`` pokes whose truths are the random-truth protocol's draw for
its seed (``trials.random_truth_run``); the estimator runs inside the loop, so an ``active`` poke is chosen from the
estimate after the previous one and executed on the true geometry (``sim_pipeline.run_sim_demo``). Errors and task
success are recorded after every poke; ``auto`` is ``active`` with the stopping rule.
"""

from __future__ import annotations

import dataclasses
import re
import statistics
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from multiscope_bringup.sim_pipeline import DemoRow, run_sim_demo
from multiscope_evaluation.runner import run_two_stage
from multiscope_evaluation.task import task_success
from multiscope_evaluation.trials import random_truth_run

POLICIES = ("active", "spread", "random")
MAX_POKES = 8


def policy_run(job: tuple[str, str, int, int]) -> list[dict[str, Any]]:
    """One trial ``(tool, policy, sim seed, filter seed)``: a row per poke (errors, estimate, stop decision).

    ``policy`` may name the ranking's objective after a colon (``active:design``, tuning), else the default's,
    and other ``PolicyConfig`` fields after commas (``active:design,novelty_bin=0.1``); a ``DemoSettings`` field
    there sets how the cell executes (``actions=3``), ``refine.<field>`` the estimator's ``RefineConfig``
    (``refine.answer_starts=32``). A row carries the competing answers' tool poses and costs where they were searched.
    """
    tool, name, seed, filter_seed = job
    policy, _, spec = name.partition(":")
    objective, *fields = spec.split(",")
    run = random_truth_run(tool, seed)
    auto = policy == "auto"
    settings = dataclasses.replace(
        run.settings(),
        actions=MAX_POKES,
        policy="active" if auto else policy,
        auto_stop=auto,
        filter_seed=filter_seed,
    )
    if objective:
        settings = dataclasses.replace(settings, policy_objective=objective)
    if fields:
        # a DemoSettings field (how the cell executes a recommendation) is set there; any other is a PolicyConfig's
        values = [(k, field_value(v)) for k, _, v in (f.partition("=") for f in fields)]
        # ``refine.<field>``: the estimator's polish (``RefineConfig``)
        demo = {f.name for f in dataclasses.fields(settings)}
        execution: dict[str, Any] = {k: v for k, v in values if k in demo}
        polish: dict[str, Any] = {k.removeprefix("refine."): v for k, v in values if k.startswith("refine.")}
        policy_fields = tuple((k, v) for k, v in values if k not in demo and not k.startswith("refine."))
        if polish:
            est = settings.estimator
            execution["estimator"] = dataclasses.replace(est, refine=dataclasses.replace(est.refine, **polish))
        settings = dataclasses.replace(settings, policy_overrides=policy_fields, **execution)  # type: ignore[arg-type]
    rows: list[DemoRow] = []
    run_sim_demo(settings, None, rows.append)
    out = []
    for r in rows:
        success = bool(task_success(np.asarray(r.tool_mean), np.asarray(run.truth))) if tool == "wrench" else None
        out.append(
            {
                "tool_trans_cm": r.tool_trans_err_cm,
                "tool_rot_deg": r.tool_rot_err_deg,
                "probe_trans_cm": r.probe_trans_err_cm,
                "task_success": success,
                "stop": r.stop,
                "tool_mean": r.tool_mean,
                "refine_cost": r.refine_cost,
                "update_s": r.update_s,
                **({"tool_answers": r.tool_answers, "answer_costs": r.answer_costs} if r.tool_answers else {}),
            }
        )
    return out


def field_value(text: str) -> int | float | str | tuple[float, ...]:
    """An override from the policy's name: an int, else a float, a tuple of floats (``a/b/c``), else the text."""
    if "/" in text:
        return tuple(float(v) for v in text.split("/"))
    if text.lstrip("-").isdigit():
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text


def _record(job: tuple[str, str, int, int], rows: Any) -> dict[str, Any]:
    return {"tool": job[0], "policy": job[1], "seed": job[2], "filter_seed": job[3], "rows": rows}


def run_policy_comparison(
    tool: str = "wrench",
    seeds: Sequence[int] = range(10),
    policies: tuple[str, ...] = (*POLICIES, "auto"),
    filter_seeds: range = range(3),
    **runner: Any,
) -> dict[str, Any]:
    """``policies.<policy>.<tool>`` of ``accuracy.json``: means and task success after each of 1..MAX_POKES pokes.

    Each action set (sim seed) runs with each filter seed, as the accuracy headline's trials (3 by default): the
    filter seed changes the estimate, and with it every later active poke.
    """
    # the policies interleaved: the arms of a run share the machine's load alike (their update times compare)
    jobs = [(tool, p, s, f) for s in seeds for f in filter_seeds for p in policies]
    _, records = run_two_stage(
        policy_run, jobs, _record, [(job, i) for i, job in enumerate(jobs)], desc=f"policies ({tool})", **runner
    )
    out: dict[str, Any] = {}
    for policy in policies:
        recs = [r["rows"] for r in records if r["policy"] == policy]
        by_pokes: dict[str, list[Any]] = {"trans": [], "success": [], "median": [], "probe": [], "probe_median": []}
        for k in range(MAX_POKES):
            # a trial that stopped (auto) or ran out of reachable pokes keeps its last estimate
            at_k = [rows[min(k, len(rows) - 1)] for rows in recs if rows]
            by_pokes["trans"].append(statistics.fmean(r["tool_trans_cm"] for r in at_k))
            by_pokes["median"].append(statistics.median(r["tool_trans_cm"] for r in at_k))
            by_pokes["probe"].append(statistics.fmean(r["probe_trans_cm"] for r in at_k))
            by_pokes["probe_median"].append(statistics.median(r["probe_trans_cm"] for r in at_k))
            if tool == "wrench":
                by_pokes["success"].append(statistics.fmean(float(r["task_success"]) for r in at_k))
        entry: dict[str, Any] = {
            "trials": len(recs),
            "tool_trans_cm_mean_by_pokes": by_pokes["trans"],
            "tool_trans_cm_median_by_pokes": by_pokes["median"],
            "task_success_rate_by_pokes": by_pokes["success"],
            # the probe's in-hand pose is estimated beside the tool's: a policy must not buy the tool with the probe
            "probe_trans_cm_mean_by_pokes": by_pokes["probe"],
            "probe_trans_cm_median_by_pokes": by_pokes["probe_median"],
            "tool_trans_cm_by_trial_by_pokes": [[r["tool_trans_cm"] for r in rows] for rows in recs],
            # what a stopping rule reads, per trial and poke (the rule's tuning replays these)
            "tool_mean_by_trial_by_pokes": [[[round(v, 6) for v in r["tool_mean"]] for r in rows] for rows in recs],
            "refine_cost_by_trial_by_pokes": [[r["refine_cost"] for r in rows] for rows in recs],
            "task_success_by_trial_by_pokes": [[r["task_success"] for r in rows] for rows in recs],
            # the estimator's wall time per update, beside the other trials' workers (compare arms of one run)
            "update_s_by_trial_by_pokes": [[round(r["update_s"], 3) for r in rows] for rows in recs],
            "update_s_median": statistics.median(r["update_s"] for rows in recs for r in rows),
            "update_s_max": max(r["update_s"] for rows in recs for r in rows),
        }
        if policy.startswith("auto"):
            used = [len(rows) for rows in recs]
            entry["pokes_used_mean"] = statistics.fmean(used)
            entry["final_tool_trans_cm_mean"] = statistics.fmean(rows[-1]["tool_trans_cm"] for rows in recs)
            if tool == "wrench":
                entry["final_task_success_rate"] = statistics.fmean(float(rows[-1]["task_success"]) for rows in recs)
        out[policy] = {tool: entry}
    return out


def judge(policies: dict[str, Any], tool: str = "wrench") -> dict[str, dict[str, Any]]:
    """The issue's targets on the comparison: active@3 vs spread@5, active >= 0.9 success within 5, auto < 5 pokes."""
    a, s = policies["active"][tool], policies["spread"][tool]
    out = {
        "active_at_3_as_accurate_as_spread_at_5": {
            "active_at_3_cm": a["tool_trans_cm_mean_by_pokes"][2],
            "spread_at_5_cm": s["tool_trans_cm_mean_by_pokes"][4],
            "active_at_3_success": a["task_success_rate_by_pokes"][2],
            "spread_at_5_success": s["task_success_rate_by_pokes"][4],
        },
        "active_9_of_10_within_5": {"best_success_within_5": max(a["task_success_rate_by_pokes"][:5])},
    }
    t1 = out["active_at_3_as_accurate_as_spread_at_5"]
    t1["met"] = t1["active_at_3_cm"] <= t1["spread_at_5_cm"] and t1["active_at_3_success"] >= t1["spread_at_5_success"]
    out["active_9_of_10_within_5"]["met"] = out["active_9_of_10_within_5"]["best_success_within_5"] >= 0.9
    if "auto" in policies:
        auto = policies["auto"][tool]
        out["auto_fewer_than_5_pokes_keeping_success"] = {
            "pokes_used_mean": auto["pokes_used_mean"],
            "final_task_success_rate": auto.get("final_task_success_rate"),
            "met": auto["pokes_used_mean"] < 5 and (auto.get("final_task_success_rate") or 0.0) >= 0.9,
        }
    return out


def plot_policies(policies: dict[str, Any], baseline_cm: float, path: Any, tool: str = "wrench") -> None:
    """Tool error against pokes, one line per policy (mean), the trials' interquartile range shaded."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    import numpy as np  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(7, 4))
    x = np.arange(1, MAX_POKES + 1)
    for policy, doc in policies.items():
        entry = doc[tool]
        per_trial = np.array(
            [
                [rows[min(k, len(rows) - 1)] for k in range(MAX_POKES)]
                for rows in entry["tool_trans_cm_by_trial_by_pokes"]
            ]
        )
        (line,) = ax.plot(x, entry["tool_trans_cm_mean_by_pokes"], marker="o", label=f"{policy} (mean)")
        lo, hi = np.percentile(per_trial, [25, 75], axis=0)
        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.15)
    ax.axhline(baseline_cm, color="grey", linestyle="--", label="no-data baseline")
    ax.set_xlabel("pokes")
    ax.set_ylabel(f"{tool} translation error (cm)")
    ax.set_title("next-poke policies, random truth (shaded: interquartile range of the trials)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _by_pokes_rows(pol: dict[str, Any], tool: str) -> list[str]:
    """Table rows (header first) of policies' tool translation mean (median) cm and task success after each poke."""
    lines = _pokes_header("policy")
    for name, entry in pol.items():
        e = entry[tool]
        cells = [
            f"{m:.2f} ({med:.2f})" + (f", {s:.0%}" if e["task_success_rate_by_pokes"] else "")
            for m, med, s in zip(
                e["tool_trans_cm_mean_by_pokes"],
                e["tool_trans_cm_median_by_pokes"],
                e["task_success_rate_by_pokes"] or [0.0] * MAX_POKES,
                strict=True,
            )
        ]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def _probe_rows(pol: dict[str, Any], tool: str) -> list[str]:
    """Table rows (header first) of policies' probe translation mean (median) cm by pokes; [] where it was not kept."""
    if not all("probe_trans_cm_mean_by_pokes" in entry[tool] for entry in pol.values()):
        return []
    lines = _pokes_header("policy (probe)")
    for name, entry in pol.items():
        means, medians = entry[tool]["probe_trans_cm_mean_by_pokes"], entry[tool]["probe_trans_cm_median_by_pokes"]
        cells = [f"{m:.2f} ({d:.2f})" for m, d in zip(means, medians, strict=True)]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def _pokes_header(label: str) -> list[str]:
    """A by-pokes table's header and rule: ``label``, then one column per number of pokes."""
    return [
        f"| {label} | " + " | ".join(f"{k} poke{'s' if k > 1 else ''}" for k in range(1, MAX_POKES + 1)) + " |",
        "|---|" + "---|" * MAX_POKES,
    ]


def policy_tuning_section(runs: list[dict[str, Any]], anchor: Callable[[int, str], str]) -> list[str]:
    """The section of ``policy_tuning.jsonl`` (``multiscope diagnose tune_policy``), oldest run first.

    ``anchor(index, commit)`` names each run's HTML anchor.
    """
    if not runs:
        return []
    lines = [
        "## Next-poke policy tuning (sim seeds >= 1000 only; `multiscope diagnose tune_policy`)",
        "",
        "Wrench, random truth, the estimator in the loop; cells as in the policy comparison. `active:<objective>`",
        "names `PolicyConfig.objective`, fields after commas other `PolicyConfig` settings. A commit marked -dirty",
        "measured uncommitted code.",
        "",
    ]
    for i, run in enumerate(runs):
        lines += [
            f'<a id="{anchor(i, str(run["commit"]))}"></a>',
            "",
            f"commit `{run['commit']}`, {run['machine']}, {run['date']}; {run['sets']} action sets (sim seeds "
            f"from {run.get('first', 1000)}) x {run['seeds']} filter seeds:",
            "",
            *_by_pokes_rows(run["result"], "wrench"),
            "",
        ]
    return lines


HEADLINE = (10, 3)  # the headline protocol: action sets (sim seeds 0..) x filter seeds
OTHER_PROTOCOL = re.compile(r"policies_\d+x\d+")  # ``protocol_key`` of a protocol other than the headline


def protocol_key(sets: int, filter_seeds: int) -> str:
    """``accuracy.json``'s key of a protocol's comparison: ``policies`` (the headline), else ``policies_<N>x<K>``."""
    return "policies" if (sets, filter_seeds) == HEADLINE else f"policies_{sets}x{filter_seeds}"


def policy_entries(doc: dict[str, Any]) -> dict[str, Any]:
    """Every policy comparison of an ``accuracy.json`` and its ``_meta``: the headline's and each other protocol's.

    What ``benchmark accuracy`` carries over from the file it rewrites (the comparisons are their own benchmark).
    """
    return {
        k: v
        for k, v in doc.items()
        if (base := k.removesuffix("_meta")) == "policies" or OTHER_PROTOCOL.fullmatch(base)
    }


def policy_figure(key: str, tool: str = "wrench") -> str:
    """The file name of a protocol's figure (``protocol_key``): ``policies_<tool>[_<N>x<K>].png``."""
    return f"policies_{tool}{key.removeprefix('policies')}.png"


def policies_section(doc: dict[str, Any]) -> list[str]:
    """The BENCHMARKS.md section of ``accuracy.json``'s ``policies`` (written by ``benchmark policies``).

    The headline protocol (``policies``: 10 action sets x 3 filter seeds) first, then any other protocol run beside
    it (``policies_<sets>x<seeds>``, ``benchmark policies --trials N --filter-seeds K``), each judged on its own.
    """
    keys = ["policies", *sorted(k for k in doc if OTHER_PROTOCOL.fullmatch(k))]
    lines: list[str] = []
    for key in keys:
        if doc.get(key):
            lines += _protocol_section(doc[key], doc.get(f"{key}_meta", {}), key)
    return lines


def _protocol_section(pol: dict[str, Any], meta: dict[str, Any], key: str) -> list[str]:
    """One protocol's table and targets (``key``: its ``protocol_key``)."""
    tool = meta.get("tool", "wrench")
    seeds = int(meta.get("filter_seeds", 1))
    per = f"{seeds} filter seed{'s' if seeds != 1 else ''}"
    title = "### Next-poke policies (random truth, issue 15)"
    if key != "policies":
        title = f"### Next-poke policies beside the headline: {meta.get('trials')} action sets x {per}"
    sets = int(meta.get("trials", 1))
    truths = "the accuracy headline's truths" if sets <= 10 else "0-9 the accuracy headline's truths"
    lines = [
        title,
        "",
        f"`./multiscope benchmark policies` at commit `{meta.get('commit')}` on {meta.get('machine')}, "
        f"{meta.get('date')}; {sets} random-truth action sets (sim seeds 0-{sets - 1}, {truths}) x "
        f"{per} per policy, the estimator in the loop; no-data baseline "
        f"{meta.get('baseline_cm', float('nan')):.2f} cm. Figure: `benchmarks/results/{policy_figure(key, tool)}`.",
        "",
        *_by_pokes_rows(pol, tool),
    ]
    lines += ["", "Cells: tool translation mean (median) cm, task success. `auto`: `active` with the stopping rule,"]
    lines += ["holding its last estimate after it stopped.", ""]
    probe = _probe_rows(pol, tool)
    if probe:
        lines += ["The probe's in-hand pose, estimated beside the tool's: translation mean (median) cm.", ""]
        lines += [*probe, ""]
    for name, t in meta.get("targets", {}).items():
        values = ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in t.items() if k != "met")
        lines.append(f"- {name}: {'met' if t['met'] else '**missed**'} ({values})")
    return [*lines, ""]
