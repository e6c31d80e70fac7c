"""Calibration benchmark: recovery of a known base error, noise-free and with encoder noise and link-length errors."""

from __future__ import annotations

import json
import statistics
from pathlib import Path
from typing import Any

import numpy as np

from multiscope_calibration.core.session import calibrate
from multiscope_estimator.bench.provenance import provenance
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from multiscope_evaluation.runner import progress
from panda_sim_bridge.core.coupled import perturbed_urdf, simulate_coupled_motion
from panda_sim_bridge.core.urdf import ee_frame, prefixed_urdf

BASE_ERROR = (0.008, -0.006, 0.004, float(np.deg2rad(0.5)))


def _trial(seed: int, encoder_noise: float, link_error: float) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    motion = simulate_coupled_motion(60, BASE_ERROR, rng, encoder_noise)
    urdf2 = perturbed_urdf(prefixed_urdf("panda_2"), link_error, rng) if link_error > 0 else prefixed_urdf("panda_2")
    kin1 = ArmKinematics(prefixed_urdf("panda_1"), ee_frame("panda_1"), motion.world_T_base1)
    kin2 = ArmKinematics(urdf2, ee_frame("panda_2"), motion.world_T_base2_nominal)
    fit = calibrate(kin1, kin2, motion.q1, motion.q2, motion.ee1_T_ee2)
    truth = motion.world_T_base2_true @ np.linalg.inv(motion.world_T_base2_nominal)
    rot = fit.correction[:3, :3] @ truth[:3, :3].T
    angle = float(np.degrees(np.arccos(np.clip((np.trace(rot) - 1) / 2, -1, 1))))
    return {
        "rms_before_mm": fit.rms_before_m * 1e3,
        "rms_after_mm": fit.rms_after_m * 1e3,
        "translation_error_mm": float(np.linalg.norm(fit.translation - truth[:3, 3]) * 1e3),
        "rotation_error_deg": angle,
    }


def _fit(seed: int, base_error: tuple[float, float, float, float]) -> Any:
    rng = np.random.default_rng(seed)
    motion = simulate_coupled_motion(60, base_error, rng, 1e-4)
    kin1 = ArmKinematics(prefixed_urdf("panda_1"), ee_frame("panda_1"), motion.world_T_base1)
    kin2 = ArmKinematics(
        perturbed_urdf(prefixed_urdf("panda_2"), 5e-4, rng), ee_frame("panda_2"), motion.world_T_base2_nominal
    )
    return calibrate(kin1, kin2, motion.q1, motion.q2, motion.ee1_T_ee2), motion.world_T_base2_nominal


def _pokes(job: tuple[int, str, tuple[float, ...] | None, tuple[float, ...] | None]) -> Any:
    """Detected pokes of one simulated wrench run: (sim seed, condition, true base error, believed probe base)."""
    from multiscope_bringup.sim_pipeline import DemoSettings, simulate_pokes  # noqa: PLC0415  (pybullet)

    seed, _, error, believed = job
    settings = DemoSettings(seed=seed)
    if error is not None:
        settings = DemoSettings(seed=seed, probe_base_error=error, estimator_probe_base=believed)  # type: ignore[arg-type]
    return simulate_pokes(settings)


def _estimate(job: tuple[int, Any]) -> dict[str, Any]:
    from multiscope_evaluation.trials import Run, Trial, estimate  # noqa: PLC0415

    seed, pokes = job
    return estimate(Trial(Run("wrench"), seed), pokes)


def end_to_end(sim_seeds: int, filter_seeds: int) -> dict[str, Any]:
    """The wrench benchmark with the probe arm's base 1 cm off: estimator told the nominal base vs the calibrated one.

    Each condition is simulated on ``sim_seeds`` action sets and estimated with ``filter_seeds`` filter seeds each (the
    accuracy benchmark's protocol); "no_error" is the same action sets without a base error. The calibration of each
    action set is fitted on its own coupled motion (encoder noise 1e-4 rad, 0.5 mm link errors).
    """
    import multiprocessing  # noqa: PLC0415
    from concurrent.futures import ProcessPoolExecutor  # noqa: PLC0415

    error = (0.008, -0.006, 0.0, float(np.deg2rad(0.3)))  # 1.0 cm and 0.3 deg
    jobs: list[tuple[int, str, tuple[float, ...] | None, tuple[float, ...] | None]] = []
    for seed in range(sim_seeds):
        fit, nominal = _fit(100 + seed, error)
        corrected = tuple(float(v) for v in (fit.correction @ nominal).reshape(16))
        jobs += [
            (seed, "no_error", None, None),
            (seed, "uncalibrated", error, None),
            (seed, "calibrated", error, corrected),
        ]
    with ProcessPoolExecutor(mp_context=multiprocessing.get_context("spawn")) as pool:
        pokes = list(pool.map(_pokes, jobs))
        est_jobs = [(s, p) for p in pokes for s in range(filter_seeds)]
        conditions = [job[1] for job in jobs for _ in range(filter_seeds)]  # the condition of each est_jobs entry
        records = list(pool.map(_estimate, est_jobs))
    out: dict[str, Any] = {
        "base_error": {"translation_m": list(error[:3]), "yaw_rad": error[3]},
        "sim_seeds": sim_seeds,
        "filter_seeds": filter_seeds,
    }
    for name in ("no_error", "uncalibrated", "calibrated"):
        rows = [r for c, r in zip(conditions, records, strict=True) if c == name]
        tool = [r["tool_trans_cm"] for r in rows]
        probe = [r["probe_trans_cm"] for r in rows]
        out[name] = {
            "trials": len(rows),
            "tool_trans_cm_mean": statistics.fmean(tool),
            "tool_trans_cm_sem": statistics.stdev(tool) / len(tool) ** 0.5,
            "probe_trans_cm_mean": statistics.fmean(probe),
            "probe_trans_cm_sem": statistics.stdev(probe) / len(probe) ** 0.5,
            "task_success_rate": statistics.fmean(float(r["task_success"]) for r in rows),
        }
    # judged per object: a sum would let a good probe hide a tool that misses (1.22 x at 725d00c)
    out["calibrated_over_baseline"] = {
        obj: out["calibrated"][f"{obj}_trans_cm_mean"] / out["no_error"][f"{obj}_trans_cm_mean"]
        for obj in ("tool", "probe")
    }
    out["target_within_20_percent"] = {obj: r <= 1.2 for obj, r in out["calibrated_over_baseline"].items()}
    out["target_met"] = all(out["target_within_20_percent"].values())
    return out


def run_calibration_benchmark(out_dir: Path, trials: int = 5) -> dict[str, Any]:
    """Run both cases over ``trials`` seeds; write ``out_dir/calibration.json``."""
    cases = {"noise_free": (0.0, 0.0), "encoder_1e-4rad_links_0.5mm": (1e-4, 5e-4)}
    result: dict[str, Any] = {
        **provenance(),
        "base_error": {"translation_m": list(BASE_ERROR[:3]), "yaw_rad": BASE_ERROR[3]},
        "trials": trials,
    }
    for name, (noise, link) in cases.items():
        rows = [_trial(s, noise, link) for s in progress(range(trials), f"calibration ({name})")]
        result[name] = {
            k: {"median": statistics.median(r[k] for r in rows), "max": max(r[k] for r in rows)} for k in rows[0]
        }
    result["end_to_end"] = end_to_end(1 if trials < 5 else 3, 2 if trials < 5 else 10)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "calibration.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return result
