"""``multiscope benchmark cell``: the cell protocol (``cell.py``) run, judged, merged into ``accuracy.json``.

Targets (issue 49), judged on what the run measured: the wrench at ``cell`` within 0.30 cm, 1.5 deg and 27 of 30
tasks; the other tools within the paper's simulated Table III means; every tool's probe within half its no-data
baseline; planning success (every touching poke made) >= 95 %; each deviation alone within 2x the wrench's ``ideal``
mean on the same trials; the update's median wall time <= 1.0 s per poke at ``cell`` (beside the other worker).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from multiscope_evaluation import paper
from multiscope_evaluation.cell import Summarise, summarise_cell
from multiscope_evaluation.tables import RANDOM_HEAD, random_truth_rows

WRENCH_CM, WRENCH_DEG, WRENCH_TASK = 0.30, 1.5, 27 / 30
PLANNING = 0.95
DEVIATION_FACTOR = 2.0
UPDATE_S = 1.0


def judge_cell(cell: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Each target: ``{"figure": str, "target": str, "met": bool}``; only those whose trials ran."""
    out: dict[str, dict[str, Any]] = {}
    for tool, st in cell["tools"].items():
        if not st.get("tool_trans_cm_mean"):
            continue
        cm = st["tool_trans_cm_mean"]
        if tool == "wrench":
            rot, task = st["tool_abs_rot_deg_mean"], st["task_success_rate"]
            out["wrench"] = {
                "figure": f"cell, wrench: tool {cm:.3f} cm, abs rot {rot:.2f} deg, task {task:.0%} of {st['trials']}",
                "target": f"<= {WRENCH_CM} cm, <= {WRENCH_DEG} deg, >= 27/30",
                "met": cm <= WRENCH_CM and rot <= WRENCH_DEG and task >= WRENCH_TASK,
            }
        else:
            theirs = paper.TABLE_III[tool][0]
            out[tool] = {
                "figure": f"cell, {tool}: tool {cm:.3f} cm (no data {st['null_tool_trans_cm_mean']:.2f})",
                "target": f"<= the paper's simulated {theirs:.2f} cm",
                "met": cm <= theirs,
            }
        probe, null = st["probe_trans_cm_mean"], st["null_probe_trans_cm_mean"]
        out[f"{tool}_probe"] = {
            "figure": f"cell, {tool}: probe {probe:.3f} cm (no data {null:.3f})",
            "target": "<= half the no-data baseline",
            "met": probe <= 0.5 * null,
        }
        rate = st["planning_success_rate"]
        out[f"{tool}_planning"] = {
            "figure": f"cell, {tool}: planning success {rate:.0%} (planner fallbacks "
            f"{st.get('planner_fallbacks_mean', 0):.2f} per run)",
            "target": f">= {PLANNING:.0%}",
            "met": rate >= PLANNING,
        }
        out[f"{tool}_update"] = {
            "figure": f"cell, {tool}: update median {st['update_s_median']:.2f} s per poke",
            "target": f"<= {UPDATE_S} s",
            "met": st["update_s_median"] <= UPDATE_S,
        }
    ideal = cell.get("deviations_ideal", {}).get("wrench", {}).get("tool_trans_cm_mean")
    for name, dev in cell.get("deviations", {}).items():
        cm = dev["wrench"].get("tool_trans_cm_mean")
        if cm is None or ideal is None:
            continue
        out[f"deviation_{name}"] = {
            "figure": f"{name} alone, wrench: {cm:.3f} cm against ideal {ideal:.3f} cm ({cm / ideal:.1f}x)",
            "target": f"<= {DEVIATION_FACTOR:g}x ideal",
            "met": cm <= DEVIATION_FACTOR * ideal,
        }
    return out


def plot_sweep(cell: dict[str, Any], path: Path, commit: str) -> Path:
    """Tool error (mean, median) and task success against the base residual: how well a user must calibrate."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    sweep = [s for s in cell["base_residual_sweep"] if s.get("tool_trans_cm_mean") is not None]
    mm = [s["residual_mm"] for s in sweep]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(mm, [s["tool_trans_cm_mean"] for s in sweep], "o-", label="tool error, mean")
    ax.plot(mm, [s["tool_trans_cm_median"] for s in sweep], "s--", label="tool error, median")
    ax.axhline(0.19, color="grey", lw=0.8, ls=":", label="the task's 1.9 mm")
    ax.set_xlabel("probe-arm base residual (mm; 0.1 deg per mm)")
    ax.set_ylabel("wrench error (cm)")
    right = ax.twinx()
    right.plot(mm, [s["task_success_rate"] for s in sweep], "^-", color="tab:green", label="task success")
    right.set_ylim(0, 1.05)
    right.set_ylabel("task success")
    ax.legend(loc="upper left", fontsize=8)
    right.legend(loc="upper right", fontsize=8)
    ax.set_title(f"wrench at cell fidelity, active policy, random truth ({commit[:7]})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def merge(old: dict[str, Any] | None, new: dict[str, Any], summarise: Summarise) -> dict[str, Any]:
    """``protocols.cell`` from a run of some tools over an earlier one: the others' trials kept, all re-summarised."""
    if not old:
        return new
    ran = set(new["tools"])
    records = [r for r in old.get("records", []) if r["tool"] not in ran] + new["records"]
    out = summarise_cell(summarise, records)
    out["runs"] = [*[r for r in old.get("runs", []) if not set(r["tools"]) <= ran], *new["runs"]]
    return out


def run_cell_benchmark(args: argparse.Namespace, out_dir: Path) -> int:
    """Run the protocol for ``args.tools``, merge it into ``accuracy.json``, judge it, draw the sweep."""
    import time  # noqa: PLC0415

    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415
    from multiscope_evaluation.accuracy import TOOLS, summarise  # noqa: PLC0415
    from multiscope_evaluation.cell import run_cell_protocol  # noqa: PLC0415

    tools = tuple(args.tools.split(",")) if args.tools else TOOLS
    unknown = [t for t in tools if t not in TOOLS]
    if unknown:
        print(f"multiscope benchmark: error: unknown tools {unknown} (of {', '.join(TOOLS)})", file=sys.stderr)
        return 2
    sets, seeds, dev_sets = (2, 1, 1) if args.quick else (args.trials, args.filter_seeds, args.trials)
    prov = provenance()  # the code that runs the trials (a stamp at the end would read a later HEAD)
    t0 = time.monotonic()
    new = run_cell_protocol(
        summarise, tools, sets, seeds, dev_sets, scheduler=args.scheduler, workers=args.workers,
        in_process=args.in_process,
    )  # fmt: skip
    new["runs"] = [{**prov, "tools": list(tools), "action_sets": sets, "filter_seeds": seeds, "execution": "executor",
                    "wall_s": round(time.monotonic() - t0, 1)}]  # fmt: skip
    name = "accuracy_quick.json" if args.quick else "accuracy.json"
    path = out_dir / name
    doc = json.loads(path.read_text()) if path.exists() else {}
    protocols = doc.setdefault("protocols", {})
    protocols["cell"] = merge(protocols.get("cell"), new, summarise)
    cell = protocols["cell"]
    cell["targets"] = judge_cell(cell)
    out_dir.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    if "wrench" in tools:
        plot_sweep(cell, out_dir / ("base_residual_sweep_quick.png" if args.quick else "base_residual_sweep.png"),
                   prov["commit"])  # fmt: skip
    for key, t in cell["targets"].items():
        print(f"{key}: {t['figure']}; target {t['target']}: {'met' if t['met'] else 'MISSED'}")
    for s in cell["base_residual_sweep"]:
        cm, task = s["tool_trans_cm_mean"], s["task_success_rate"]
        print(f"base residual {s['residual_mm']:g} mm: tool {cm} cm, task success {task}")
    print(f"wrote {path}")
    return 0


def cell_section(acc: dict[str, Any]) -> list[str]:
    """BENCHMARKS.md's headline: the cell protocol per tool beside ideal, the deviations, the sweep."""
    cell = acc.get("protocols", {}).get("cell")
    if not cell:
        return []
    runs = "; ".join(
        f"{', '.join(r['tools'])} at commit `{r['commit']}`, {r['machine']}, {r['date']} ({r['wall_s']:.0f} s wall; "
        f"{r.get('action_sets', '?')} x {r.get('filter_seeds', '?')} trials, pokes by the "
        f"{r.get('execution', 'oracle')})"
        for r in cell.get("runs", [])
    )
    lines = [
        "### Headline: the simulated cell (cell fidelity, the active policy, random truth)",
        "",
        f"Measured by `./multiscope benchmark cell`: {runs}.",
        "Every deviation of `panda_sim_bridge/core/fidelity.py` on: Coulomb friction (mu 0.2-0.6) with a 2-5 N",
        "guarded-move threshold ramped over 0.15 s, a compliant grasp (8000 N/m, 25 N m/rad), a Franka's 1 kHz wrench",
        "estimate (0.035 N noise, a 0.2-0.8 N configuration- and motion-dependent bias, 100 Hz low-pass), 1e-4 rad",
        "encoder noise, the probe arm's base 2 mm and 0.2 deg off what the estimator is told, objects offset by up",
        "to 0.3 mm. The pokes are the estimator's recommendations after each update (what a real cell runs); each",
        "trial is its own in-loop run (sim seeds x filter seeds: *trials*). Runs that name `executor` had the poke",
        "executor's core plan each poke from the estimates (`multiscope_bringup/executor`; the simulator runs the",
        "command against the truth, and a line that misses is spent); earlier runs, and *ideal* (the same trials on",
        "the estimator's own model) and the deviations alone, ray-cast each recommended line on the true mesh and",
        "made the planner's poke where none hit (*fallbacks* per run). The deviation *execution* is the executor on",
        "the ideal simulator.",
        "",
        "| fidelity | " + RANDOM_HEAD.removeprefix("| "),
        "|---" * 19 + "|",
    ]
    for name in ("tools", "ideal"):
        label = "cell" if name == "tools" else "ideal"
        lines += [f"| {label} | {row.removeprefix('| ')}" for row in random_truth_rows(cell[name])]
    lines += ["", "Update wall time (median per poke, two trials at once) and planner fallbacks per run:", ""]
    lines += [
        "| tool | cell update (s) | ideal update (s) | cell fallbacks | ideal fallbacks |",
        "|---|---|---|---|---|",
    ]
    for tool, st in cell["tools"].items():
        idl = cell["ideal"].get(tool, {})
        figures = [st.get("update_s_median"), idl.get("update_s_median")]
        figures += [st.get("planner_fallbacks_mean"), idl.get("planner_fallbacks_mean")]
        lines.append(f"| {tool} | " + " | ".join(_num(v, 2) for v in figures) + " |")
    ideal = cell.get("deviations_ideal", {}).get("wrench", {})
    lines += [
        "",
        "#### Which deviation costs what (wrench, each alone, sim seeds 0-9, filter seed 0)",
        "",
        "| deviation | tool trans (cm) | median | abs rot (deg) | task success | x ideal | probe trans (cm) |",
        "|---|---|---|---|---|---|---|",
        f"| ideal | {_num(ideal.get('tool_trans_cm_mean'))} | {_num(ideal.get('tool_trans_cm_median'))} | "
        f"{_num(ideal.get('tool_abs_rot_deg_mean'))} | {_num(ideal.get('task_success_rate'))} | 1.0 | "
        f"{_num(ideal.get('probe_trans_cm_mean'))} |",
    ]
    for dev, entry in cell.get("deviations", {}).items():
        w = entry["wrench"]
        ratio = w["tool_trans_cm_mean"] / ideal["tool_trans_cm_mean"] if ideal.get("tool_trans_cm_mean") else None
        lines.append(f"| {dev} | {_num(w.get('tool_trans_cm_mean'))} | {_num(w.get('tool_trans_cm_median'))} | "
                     f"{_num(w.get('tool_abs_rot_deg_mean'))} | {_num(w.get('task_success_rate'))} | "
                     f"{_num(ratio, 1)} | {_num(w.get('probe_trans_cm_mean'))} |")  # fmt: skip
    lines += [
        "",
        "#### How well a user must calibrate: the probe arm's base residual (wrench at cell, 0.1 deg per mm)",
        "",
        "| residual (mm) | tool trans (cm) | median | abs rot (deg) | task success | probe trans (cm) | trials |",
        "|---|---|---|---|---|---|---|",
    ]
    for s in cell.get("base_residual_sweep", []):
        lines.append(f"| {s['residual_mm']:g} | {_num(s.get('tool_trans_cm_mean'))} | "
                     f"{_num(s.get('tool_trans_cm_median'))} | {_num(s.get('tool_abs_rot_deg_mean'))} | "
                     f"{_num(s.get('task_success_rate'))} | {_num(s.get('probe_trans_cm_mean'))} | "
                     f"{s.get('trials')} |")  # fmt: skip
    return [*lines, "", "![base residual sweep](benchmarks/results/base_residual_sweep.png)", ""]


def _num(v: float | None, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}f}"
