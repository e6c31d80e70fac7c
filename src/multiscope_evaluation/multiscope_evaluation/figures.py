"""Benchmark figures: the paper's Fig. 8 view per tool and the error against the number of actions."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from multiscope_bringup.report import plot_error_planes


def write_figures(doc: dict[str, Any], out_dir: Path) -> list[Path]:
    """``accuracy_<tool>.png`` per tool of the main group and ``accuracy_vs_actions.png``; returns the paths."""
    import matplotlib as mpl  # noqa: PLC0415

    mpl.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for tool in doc["tools"]:
        recs = [r for r in doc["records"] if r["group"] == "main" and r["tool"] == tool]
        n = min(len(r["per_action"]) for r in recs)
        fig, axes = plt.subplots(3, n, figsize=(2.4 * n, 7.0), squeeze=False)
        for k in range(n):
            errs = np.array([r["per_action"][k]["tool_error_xz_theta"] for r in recs])
            plot_error_planes([axes[row][k] for row in range(3)], errs, f"after action {k + 1}", 14, alpha=0.8)
        fig.suptitle(f"{tool}: tool pose error of {len(recs)} trials after each action (commit {doc['commit']})")
        fig.tight_layout()
        path = out_dir / f"accuracy_{tool}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    for c, tool in enumerate(doc["tools"]):
        for group, style in (("tools", "-"), ("random_truth", "--")):
            stats = (doc["tools"] if group == "tools" else doc["protocols"]["random_truth"]["tools"]).get(tool)
            if not stats or "tool_trans_cm_per_action" not in stats:
                continue
            curve = stats["tool_trans_cm_per_action"]
            xs = list(range(1, len(curve) + 1))
            label = f"{tool} ({'truth at prior centre' if group == 'tools' else 'random truth'})"
            ax.plot(xs, [p["median"] for p in curve], style, color=f"C{c}", label=label)
            ax.fill_between(xs, [p["q25"] for p in curve], [p["q75"] for p in curve], color=f"C{c}", alpha=0.12)
    ax.set_xlabel("actions")
    ax.set_ylabel("tool translation error (cm), median and IQR")
    ax.set_title(f"error against actions (commit {doc['commit']})", fontsize=9)
    ax.legend(fontsize=6)
    fig.tight_layout()
    path = out_dir / "accuracy_vs_actions.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    paths.append(path)
    return paths
