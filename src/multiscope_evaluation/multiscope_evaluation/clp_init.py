"""Tool segmentation versus random CLP initialisation (paper Fig. 7), on Poke 4 of the wrench benchmark run.

CPFGrasp alone, with the tool at its true in-hand pose, fits the measured contact wrench of the poke. The true
contact point is independent of the estimator: the probe tip (``PROBE_TIP_OBJ``) at the contact, carried into the
tool frame through both arms' recorded EE poses and the true in-hand poses. Per method and CLP count, over
``seeds`` seeds: the position error of the best-weighted CLP (mm), the wrench error of its fit (N, N m norm), and
the steps until that error first falls below ``converged_mm``.
"""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.cpf import ClpSet, measure, move
from multiscope_estimator.core.filter.resample import low_variance_resample
from multiscope_estimator.core.filter.segmentation import init_clps_by_face, init_clps_uniform, segment_tool
from multiscope_estimator.core.geometry.objects import ObjectModel, load_object
from multiscope_estimator.core.geometry.se3 import invert, se2_to_matrix, transform_points
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.sensor import weight_matrix

Array = NDArray[np.float64]


def true_contact_obj(poke: Poke, tool_truth: Array, probe_truth: Array) -> Array:
    """The probe tip at the contact, in the tool's object frame (m)."""
    w_T_tool = poke.w_T_ee[0] @ se2_to_matrix(tool_truth)
    w_T_probe = poke.w_T_ee[1] @ se2_to_matrix(probe_truth)
    tip_w = transform_points(w_T_probe, PROBE_TIP_OBJ[None, :])
    return np.asarray(transform_points(invert(w_T_tool), tip_w)[0], dtype=np.float64)


def _run(
    clps: ClpSet,
    model: ObjectModel,
    cfg: MultiScopeConfig,
    poke: Poke,
    steps: int,
    rng: np.random.Generator,
    truth: Array,
) -> list[tuple[float, float]]:
    ee_T_obj = se2_to_matrix(np.zeros((1, 3)))
    weight = weight_matrix(poke.wrench_cov[0], cfg.wrench_sigma_floor)
    out = []
    for k in range(steps):
        meas = measure(clps, ee_T_obj, poke.wrench_ee[0], weight, cfg.cpf)
        best = int(np.argmax(meas.weights[0]))
        err_mm = float(np.linalg.norm(clps.points_obj[0, best] - truth) * 1e3)
        out.append((err_mm, float(np.linalg.norm(meas.wrenches_ee[0, best] - poke.wrench_ee[0]))))
        idx = low_variance_resample(meas.weights, rng)
        clps = ClpSet(clps.points_obj[:, idx[0]], clps.normals_obj[:, idx[0]])
        clps = move(clps, model, cfg.cpf.step * max(cfg.cpf.step_min_scale, cfg.cpf.step_decay**k), rng)
    return out


def run_clp_study(poke: Poke, seeds: int = 20, steps: int = 30, converged_mm: float = 3.0) -> dict[str, Any]:
    """Both initialisations at matched CLP counts; returns the table (and a Markdown rendering) as a dict."""
    model = load_object("wrench")
    cfg = MultiScopeConfig()
    truth = true_contact_obj(poke, np.zeros(3), np.zeros(3))
    seg = segment_tool(model, cfg.segmentation_tool, np.random.default_rng(0))
    counts = [seg.n_faces * k for k in (1, 2, 4)]
    rows = []
    for method in ("segmentation", "random"):
        for i, n in enumerate(counts + ([counts[-1] * 2, counts[-1] * 4] if method == "random" else [])):
            errs, werrs, conv = [], [], []
            for s in range(seeds):
                rng = np.random.default_rng(s)
                if method == "segmentation":
                    p, nrm = init_clps_by_face(seg, (1, 2, 4)[i], 1, rng)
                else:
                    p, nrm = init_clps_uniform(model, n, rng)
                trace = _run(ClpSet(p[None], nrm[None]), model, cfg, poke, steps, rng, truth)
                errs.append(trace[-1][0])
                werrs.append(trace[-1][1])
                conv.append(next((k + 1 for k, (e, _) in enumerate(trace) if e < converged_mm), steps + 1))
            rows.append(
                {
                    "method": method,
                    "clps": n,
                    "position_error_mm_mean": statistics.fmean(errs),
                    "position_error_mm_std": statistics.stdev(errs),
                    "wrench_error_mean": statistics.fmean(werrs),
                    "steps_to_converge_median": statistics.median(conv),
                    "converged_fraction": sum(c <= steps for c in conv) / seeds,
                }
            )
    md = [
        f"CPFGrasp alone on Poke 4 of the wrench run, tool at its true pose; {seeds} seeds, {steps} steps; "
        f"converged: best CLP within {converged_mm} mm of the true contact (the probe tip).",
        "",
        "| init | CLPs | position error (mm) | wrench error (N, N m) | steps to converge (median) | converged |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        md.append(
            f"| {r['method']} | {r['clps']} | {r['position_error_mm_mean']:.2f} ± {r['position_error_mm_std']:.2f} | "
            f"{r['wrench_error_mean']:.3f} | {r['steps_to_converge_median']:.0f} | {r['converged_fraction']:.0%} |"
        )
    return {"faces": seg.n_faces, "rows": rows, "markdown": md, "true_contact_obj_m": truth.tolist()}


def write_clp_figure(study: dict[str, Any], path: Path, commit: str) -> Path:
    """Position error and steps to converge against the CLP count, both methods."""
    import matplotlib as mpl  # noqa: PLC0415

    mpl.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig, axes = plt.subplots(1, 2, figsize=(8, 3.2))
    for c, method in enumerate(("segmentation", "random")):
        rows = [r for r in study["rows"] if r["method"] == method]
        xs = [r["clps"] for r in rows]
        axes[0].errorbar(
            xs,
            [r["position_error_mm_mean"] for r in rows],
            yerr=[r["position_error_mm_std"] for r in rows],
            fmt="o-",
            color=f"C{c}",
            label=method,
        )
        axes[1].plot(xs, [r["steps_to_converge_median"] for r in rows], "o-", color=f"C{c}", label=method)
    axes[0].set_xlabel("CLPs")
    axes[0].set_ylabel("position error (mm)")
    axes[1].set_xlabel("CLPs")
    axes[1].set_ylabel("steps to converge (median)")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"tool segmentation vs random CLP initialisation (commit {commit})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
