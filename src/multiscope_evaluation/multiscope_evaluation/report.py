"""BENCHMARKS.md, generated from ``benchmarks/results/*.json`` (never typed by hand), beside the paper's numbers."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from multiscope_estimator.bench.provenance import read_stamped
from multiscope_evaluation import paper
from multiscope_evaluation.tables import RANDOM_HEAD, mean_std, random_truth_rows, stat_cells

HEAD = (
    "| {key} | tool trans (cm) | median | no data | tool rot (deg) | mean abs | no data | probe trans (cm) | median "
    "| no data | task success | no data | trials |"
)
COLUMNS = 13
OBJ = ("tool", "probe")


def _ours(stats: dict[str, Any]) -> str:
    return " | ".join([*stat_cells(stats), str(stats["trials"])])


def _paper(row: paper.Row | None) -> str:
    if row is None:
        return " | ".join(["-"] * (COLUMNS - 1))
    t, r, p = (mean_std(float(row[i] or 0.0), float(row[i + 1] or 0.0)) for i in (0, 2, 4))
    success = "-" if row[8] is None else f"{row[8]:.0%}"
    return " | ".join([t, "-", "-", r, "-", "-", p, "-", "-", success, "-", "paper"])


def _table(title: str, key: str, ours: dict[str, Any], theirs: dict[str, paper.Row], source: str) -> list[str]:
    lines = [f"### {title}", "", f"Paper values: {source}.", "", HEAD.format(key=key), "|---" * COLUMNS + "|"]
    for name, stats in ours.items():
        lines.append(f"| {name} (ours) | {_ours(stats)} |")
        if name in theirs:
            lines.append(f"| {name} (paper) | {_paper(theirs[name])} |")
    return [*lines, ""]


def random_truth_table(doc: dict[str, Any]) -> list[str]:
    """The random-truth table: both objects, every tool, with baselines and diagnosis counts."""
    proto = doc.get("protocols", {}).get("random_truth", {}).get("tools", {})
    return [RANDOM_HEAD, "|---" * 18 + "|", *random_truth_rows(proto)]


def _planner_extras(run: dict[str, Any]) -> str:
    """The planner settings a tuning run recorded beyond ``turn_tool`` (runs from before have none)."""
    if "flank_every" not in run:
        return ""
    flank = f"; every {run['flank_every']}th poke with the probe's flank" if run["flank_every"] else ""
    return flank + "; degenerate sequences re-planned"


def accuracy_summary(doc: dict[str, Any]) -> list[str]:
    """What ``benchmark accuracy`` prints: provenance, the random-truth table and the paper-protocol table."""
    return [
        f"accuracy at {_provenance(doc)}; {doc['wall_s']:.0f} s wall on {doc.get('scheduler')}",
        "",
        "random truth (headline): both true poses drawn inside the prior, trials = action sets x filter seeds",
        *random_truth_table(doc),
        "",
        *_table(
            "paper protocol: truth [0, 0, 0]_EE, one action set", "tool", doc["tools"], paper.TABLE_III, "Table III"
        ),
    ]


def _provenance(doc: dict[str, Any]) -> str:
    return f"commit `{doc.get('commit')}`, {doc.get('machine')}, {doc.get('date')}"


def _calibration(doc: dict[str, Any]) -> list[str]:
    """The calibration benchmark: recovery of a known base error, and the wrench benchmark end to end."""
    lines = [
        "## Calibration (EE-to-EE ICP of the probe arm's base)",
        "",
        f"{_provenance(doc)}; base error {doc['base_error']['translation_m']} m, yaw {doc['base_error']['yaw_rad']:.4f}"
        f" rad; {doc['trials']} coupled motions of 60 samples each. Medians (max).",
        "",
        "| case | RMS before (mm) | RMS after (mm) | translation error (mm) | rotation error (deg) | target |",
        "|---|---|---|---|---|---|",
    ]
    targets = {"noise_free": "within 0.5 mm and 0.05 deg", "encoder_1e-4rad_links_0.5mm": "RMS after <= 3 mm"}
    for case, target in targets.items():
        c = doc.get(case)
        if c:
            cells = [
                f"{c[k]['median']:.4g} ({c[k]['max']:.4g})"
                for k in ("rms_before_mm", "rms_after_mm", "translation_error_mm", "rotation_error_deg")
            ]
            lines.append(f"| {case} | {' | '.join(cells)} | {target} |")
    e2e = doc.get("end_to_end")
    if e2e and "no_error" in e2e:
        lines += [
            "",
            f"End to end (wrench benchmark, probe base 1 cm off; {e2e.get('sim_seeds')} action sets x "
            f"{e2e.get('filter_seeds')} filter seeds per condition; mean ± standard error):",
            "",
            "| condition | tool trans (cm) | probe trans (cm) | task success |",
            "|---|---|---|---|",
        ]
        for name in ("no_error", "uncalibrated", "calibrated"):
            r = e2e[name]
            lines.append(
                f"| {name} | {r['tool_trans_cm_mean']:.2f} ± {r['tool_trans_cm_sem']:.2f} | "
                f"{r['probe_trans_cm_mean']:.2f} ± {r['probe_trans_cm_sem']:.2f} | {r['task_success_rate']:.0%} |"
            )
        ratios = {o: e2e["calibrated"][f"{o}_trans_cm_mean"] / e2e["no_error"][f"{o}_trans_cm_mean"] for o in OBJ}
        uncal = {o: e2e["uncalibrated"][f"{o}_trans_cm_mean"] / e2e["no_error"][f"{o}_trans_cm_mean"] for o in OBJ}
        lines += [
            "",
            "Calibrated over the no-error baseline, each object judged alone (target <= 1.20): "
            + "; ".join(
                f"{o} {ratios[o]:.2f} ({'met' if ratios[o] <= 1.2 else 'missed'}; uncalibrated {uncal[o]:.2f})"
                for o in OBJ
            )
            + ".",
        ]
    return [*lines, ""]


def write_benchmarks_md(results: Path, out: Path) -> Path:
    """Write ``out`` from the JSON files in ``results``; returns ``out``."""
    lines = [
        "# Benchmarks",
        "",
        "Generated from `benchmarks/results/*.json` by `./multiscope benchmark NAME` (each run rewrites this file);",
        "do not edit by hand.",
        "Errors: translation in the EE x-z plane (cm), signed rotation estimate minus truth (deg), mean ± sample std",
        "over trials, median beside; *no data* columns: the same trials answered with the estimator's initial",
        "particle mean. Task success: the wrench planned onto an 8.9 mm square screw head with the estimate and",
        "swept with the true pose, FCL collision checks along the approach (`multiscope_evaluation/task.py`).",
        "",
    ]
    from multiscope_evaluation.targets import targets_section  # noqa: PLC0415

    lines += targets_section(results)
    acc_path = results / "accuracy.json"
    if acc_path.exists():
        acc = json.loads(acc_path.read_text())
        lines += [
            "## Accuracy (simulation)",
            "",
            f"{_provenance(acc)}; {acc['processes']} processes, {acc['wall_s']:.0f} s wall.",
            "",
        ]
        from multiscope_evaluation.cell_report import cell_section  # noqa: PLC0415

        lines += cell_section(acc)
        lines += [
            "### Random truth for both objects at the ideal simulator, the planner's pokes (side-by-side)",
            "",
            "Per trial both true in-hand poses are drawn uniformly among the valid grasps inside the estimator's",
            "prior (tool +-3 cm, +-45 deg; probe +-1 cm, +-45 deg); each action set is its own simulation (sim seeds",
            "0-9), estimated with 3 filter seeds. *No data*: the mean of the estimator's own initial particles on the",
            "same trials (what a do-nothing estimator reports). Diagnosis: `converged` both objects under 0.3 cm and",
            "1.5 deg; `search_failure` the true pose pair scores better (S_OPP, last poke) than the estimate: the",
            "filter did not find it; `ambiguity` the estimate scores as well or better: the data cannot tell them",
            "apart. *Tool observability*: the median over runs of the tool's linearised standard deviation in its",
            "least observable direction (the probe marginalised; `panda_sim_bridge/core/observability.py`, the pokes",
            "at the true grasps, 0.01 N / 0.001 N m wrench noise, rotations at 0.1 m); sequences worse than 1 mm are",
            "re-planned. Far below the errors: what is left is global (other poses explain the data), not local.",
            "",
            *random_truth_table(acc),
            "",
        ]
        lines += _table(
            "Paper protocol: truth [0, 0, 0]_EE, one action set (sim seed 0), 10 filter seeds",
            "tool",
            acc["tools"],
            paper.TABLE_III,
            "Table III, wrench task success from Sec. VI-A2",
        )
        lines += _table("Noise injection (wrench)", "noise %", acc["noise"], paper.NOISE, "Sec. VI-A3, 5 trials each")
        lines += _table(
            "Loss ablation (wrench)",
            "losses",
            acc["loss_ablation"],
            paper.TABLE_I,
            "Table I, 5 trials. Ours: the filter alone, the polish off (with it on every row ends within 0.01 cm: it "
            "refits the pokes whatever losses the filter used), beside the defaults (`full, polish on`, the paper "
            "protocol's 10 trials); L_M is the filter's memory term at its defaults, which with `past_pokes` "
            "re-scores the earlier pokes (L_C, L_F, L_Gamma of their mean contacts) instead of the paper's contact "
            "clouds",
        )
        lines += _table(
            "Action ablation (wrench, one action alone)", "action", acc["action_ablation"], paper.TABLE_II, "Table II"
        )
        from multiscope_evaluation.policies import policies_section, policy_figure  # noqa: PLC0415

        lines += policies_section(acc)
        lines += ["### Figures", ""] + [f"![{f}](benchmarks/results/{f})" for f in acc.get("figures", [])] + [""]
        if "policies" in acc:
            lines += [f"![policies](benchmarks/results/{policy_figure('policies', acc['policies_meta']['tool'])})", ""]
    for name, title in (("clp_init", "Tool segmentation versus random CLP initialisation (paper Fig. 7)"),):
        path = results / f"{name}.json"
        if path.exists():
            doc = json.loads(path.read_text())
            lines += [f"## {title}", "", _provenance(doc), "", *doc["markdown"], ""]
    cal_path = results / "calibration.json"
    if cal_path.exists():
        lines += _calibration(json.loads(cal_path.read_text()))
    lines += [
        "## Tuning runs",
        "",
        "Every run of the tuning scripts (sim seeds >= 1000 only), and how each tuned default was chosen from them:",
        "`docs/TUNING.md`.",
        "",
    ]
    answers_path = results / "competing_answers.jsonl"
    if answers_path.exists():
        from multiscope_evaluation.answers import answers_section  # noqa: PLC0415

        lines += answers_section(read_stamped(answers_path))
    oracle_path = results / "poke_oracle.jsonl"
    if oracle_path.exists():
        from multiscope_evaluation.oracle import oracle_section  # noqa: PLC0415

        lines += oracle_section(read_stamped(oracle_path))
    mesh_path = results / "mesh.json"
    if mesh_path.exists():
        mesh = json.loads(mesh_path.read_text())
        t = mesh["targets"]
        lines += [
            "## Object models from meshes (build time and peak memory)",
            "",
            f"{_provenance(mesh)}; the wrench subdivided, closed or with 2 % of its triangles removed, loaded from STL",
            f"in a fresh process, SDF cache off. Target: <= {t['build_s']:g} s and {t['peak_gib']:g} GiB up to "
            f"{t['up_to_triangles']:,} triangles.",
            "",
            "| triangles | watertight | build (s) | peak memory (GiB) | target |",
            "|---|---|---|---|---|",
            *[
                f"| {c['triangles']:,} | {c['watertight']} | {c['build_s']:.2f} | {c['peak_gib']:.3f} | "
                f"{'met' if c['target_met'] else 'MISSED'} |"
                for c in mesh["cases"]
            ],
            "",
        ]
    for name in ("speed", "latency"):
        path = results / f"{name}.json"
        if path.exists():
            doc = json.loads(path.read_text())
            flat = {k: v for k, v in doc.items() if isinstance(v, int | float | bool | str)}
            lines += [f"## {name}", "", _provenance(doc), "", "```json", json.dumps(flat, indent=1), "```", ""]
    out.write_text("\n".join(lines), encoding="utf-8")
    return out


def filter_tuning_section(runs: list[dict[str, Any]], anchor: Callable[[int, str], str]) -> list[str]:
    """The section of ``tuning.jsonl`` (``multiscope diagnose tune``), oldest run first.

    ``anchor(index, commit)`` names each run's HTML anchor.
    """
    from multiscope_evaluation.seeds import TUNING_SEED_BASE  # noqa: PLC0415
    from multiscope_evaluation.tuning import tuning_table  # noqa: PLC0415

    if not runs:
        return []
    lines = [
        "## Tuning runs (sim seeds >= 1000 only; `multiscope diagnose tune`)",
        "",
        "Every run of the tuning script, oldest first: random truth for both objects, the candidates on the same",
        "simulated runs. The benchmark's seeds (0-9) are never used for tuning. A commit marked -dirty measured",
        "uncommitted code (e.g. the flank-contact planner trial at a60faf5, which was not adopted).",
        "",
    ]
    for i, run in enumerate(runs):
        head, *rows = tuning_table(run["result"])
        planner: dict[Any, str] = {True: "; the planner turns the tool", False: "; the planner never turns the tool"}
        lines += [
            f'<a id="{anchor(i, str(run["commit"]))}"></a>',
            "",
            f"{_provenance(run)}; {run['sets']} action sets (sim seeds from "
            f"{TUNING_SEED_BASE + run.get('first_set', 0)}) x "
            f"{run['seeds']} filter seeds per tool"
            f"{planner.get(run.get('turn_tool'), '')}{_planner_extras(run)}:",
            "",
            f"| {head} |",
            "|---" * (head.count("|") + 1) + "|",
            *[f"| {r} |" for r in rows],
            "",
        ]
    return lines
