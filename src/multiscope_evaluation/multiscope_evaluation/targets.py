"""Every target the benchmarks judge, in one table: the figure, the target, met or not, and the commit that measured it.

Read from the benchmarks' own JSON files (``benchmarks/results``): each benchmark states its targets and judges them
when it runs; this collects those judgements (and, for the accuracy headline, compares the random-truth means with
the paper's simulated Table III) so that BENCHMARKS.md opens with them. A benchmark that has not run is listed as
"not run".
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from multiscope_evaluation import paper

Row = tuple[str, str, str, str, str]  # benchmark, figure, target, met, commit


def _load(results: Path, name: str) -> dict[str, Any] | None:
    path = results / name
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else None


def _met(flag: object) -> str:
    return "met" if flag else "**missed**"


def _speed(doc: dict[str, Any]) -> list[Row]:
    rows = []
    for name, t in doc["targets"].items():
        bound = name.rsplit("_le_", 1)[-1].replace("_s", " s")
        rows.append(("speed", f"{name.split('_le_')[0].replace('_', ' ')}: {t['value']:.2f} s", f"<= {bound}",
                     _met(t["met"]), doc["commit"]))  # fmt: skip
    return rows


def _latency(doc: dict[str, Any]) -> list[Row]:
    return [("latency", f"poke -> pose, max {doc['latency_max_s']:.2f} s (median {doc['latency_median_s']:.2f} s)",
             f"<= {doc['target_s']:g} s", _met(doc["met"]), doc["commit"])]  # fmt: skip


def _load_targets(doc: dict[str, Any]) -> list[Row]:
    rows: list[Row] = []
    for t in doc["targets"].values():
        figure = f"{t['what']}: {t['worst']:.3g} {t['unit']}".rstrip()
        rows.append(("load (1 kHz)", figure, f"<= {t['target']:g} {t['unit']}".rstrip(), _met(t["met"]), doc["commit"]))
    return rows


def _mesh(doc: dict[str, Any]) -> list[Row]:
    t = doc["targets"]
    worst_s = max(c["build_s"] for c in doc["cases"] if c["triangles"] <= t["up_to_triangles"])
    worst_gib = max(c["peak_gib"] for c in doc["cases"] if c["triangles"] <= t["up_to_triangles"])
    return [("mesh", f"model build up to {t['up_to_triangles']:,} triangles: {worst_s:.1f} s, {worst_gib:.2f} GiB",
             f"<= {t['build_s']:g} s, {t['peak_gib']:g} GiB", _met(doc["all_targets_met"]), doc["commit"])]  # fmt: skip


def _calibration(doc: dict[str, Any]) -> list[Row]:
    e2e = doc["end_to_end"]
    within = ", ".join(f"{k} {'yes' if v else 'no'}" for k, v in e2e["target_within_20_percent"].items())
    return [("calibration", f"calibrated error within 20 % of the no-error baseline: {within}", "both",
             _met(e2e["target_met"]), doc["commit"])]  # fmt: skip


def _accuracy(doc: dict[str, Any]) -> list[Row]:
    rows: list[Row] = []
    for tool, st in doc["protocols"]["random_truth"]["tools"].items():
        ours, theirs = st["tool_trans_cm_mean"], paper.TABLE_III[tool][0]
        figure = f"random truth, {tool}: tool {ours:.2f} cm (no data {st['null_tool_trans_cm_mean']:.2f})"
        rows.append(
            ("accuracy", figure, f"<= the paper's simulated {theirs:.2f} cm", _met(ours <= theirs), doc["commit"])
        )
    cell = doc["protocols"].get("cell")
    if cell:
        # each target's commit: the run that measured its tool (the deviations are the wrench's)
        by_tool = {tool: run["commit"] for run in cell.get("runs", []) for tool in run["tools"]}
        for key, t in cell.get("targets", {}).items():
            tool = "wrench" if key.startswith("deviation_") else next((k for k in by_tool if key.startswith(k)), "")
            rows.append(("accuracy at the cell", t["figure"], t["target"], _met(t["met"]), by_tool.get(tool, "-")))
    for key in ("policies_meta", "policies_30x1_meta"):
        meta = doc.get(key)
        if not meta:
            continue
        protocol = "10 x 3" if key == "policies_meta" else "30 x 1"
        for name, t in meta.get("targets", {}).items():
            figures = ", ".join(f"{k} {v:.2f}" for k, v in t.items() if k != "met" and isinstance(v, float))
            rows.append(("next-poke policies", f"{protocol}: {figures}", name.replace("_", " "), _met(t["met"]),
                         meta["commit"]))  # fmt: skip
    return rows


def targets_rows(results: Path) -> list[Row]:
    """Every target of the benchmarks whose results are in ``results``, and a row per benchmark not run."""
    rows: list[Row] = []
    for name, read in (
        ("accuracy.json", _accuracy),
        ("speed.json", _speed),
        ("latency.json", _latency),
        ("load.json", _load_targets),
        ("mesh.json", _mesh),
        ("calibration.json", _calibration),
    ):
        doc = _load(results, name)
        rows += read(doc) if doc is not None else [(name.removesuffix(".json"), "-", "-", "not run", "-")]
    return rows


def targets_section(results: Path) -> list[str]:
    """BENCHMARKS.md's opening table: every target, met or missed, with the commit that measured it."""
    rows = targets_rows(results)
    missed = sum(r[3] != "met" for r in rows)
    return [
        "## Targets",
        "",
        f"{len(rows) - missed} of {len(rows)} targets met; each measured by its benchmark at the commit named (the",
        "machine and date in its section below).",
        "",
        "| benchmark | figure | target | met | commit |",
        "|---|---|---|---|---|",
        *[f"| {' | '.join(r[:4])} | `{r[4]}` |" for r in rows],
        "",
    ]
