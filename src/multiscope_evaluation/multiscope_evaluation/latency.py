"""End-to-end latency benchmark: release of a poke to the published update, over DDS, at default settings.

Runs the live system (sim_node, estimator_node, recorder_node as processes, ``multiscope sim``) for a few seeds and
collects, per poke, the wall time from the arrival of the estimator's PokeEvent (published when it detects the
release) to the arrival of the later of the two pose updates, as a subscriber beside the operator's tools sees it.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import statistics
import tempfile
from pathlib import Path
from typing import Any

from multiscope_estimator.bench.provenance import provenance
from multiscope_evaluation.runner import progress

TARGET_S = 1.5


def run_latency_benchmark(out_dir: Path, trials: int = 3) -> dict[str, Any]:
    """Run ``trials`` seeds of the 5-poke wrench demo; write and return ``latency.json``."""
    from multiscope_bringup.verbs.sim import run as run_sim  # noqa: PLC0415

    latencies: list[float] = []
    updates: list[float] = []
    live: list[float] = []  # the estimator's own wall time per update in the live run (EstimatorStatus)
    outside: list[float] = []  # latency minus that: detection to the update's start, and the way back
    per_trial = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in progress(range(trials), "latency (live runs)"):
            run_dir = Path(tmp) / f"seed{seed}"
            args = argparse.Namespace(
                tool="wrench",
                probe="probe",
                random_gt=False,
                gt_offset=None,
                probe_gt_offset=None,
                actions=5,
                seed=seed,
                noise=0.0,
                rate=1.0,
                out=run_dir,
            )
            with contextlib.redirect_stdout(io.StringIO()):
                rc = run_sim(args)
            if rc != 0:
                raise RuntimeError(f"multiscope sim failed for seed {seed} (rc {rc})")
            res = json.loads((run_dir / "results.json").read_text())
            lat = [float(a["latency_s"]) for a in res["actions"] if "latency_s" in a]
            lat += [float("inf")] * (len(res["actions"]) - len(lat))  # a poke without its update is a miss
            lat += [float("inf")] * max(0, 5 - len(res["actions"]))  # ... as is a poke never estimated
            latencies += lat
            updates += [float(a["update_s"]) for a in res["actions"]]
            for a in res["actions"]:
                if "live_update_s" in a:
                    live.append(float(a["live_update_s"]))
                    if "latency_s" in a:  # a poke whose poses never arrived has no latency (counted as a miss above)
                        outside.append(float(a["latency_s"] - a["live_update_s"]))
            per_trial.append({"seed": seed, "latency_s": lat, "pokes": len(res["actions"])})
    result: dict[str, Any] = {
        **provenance(),
        "what": "wall time from the PokeEvent (release detected) to both pose updates received, live DDS demo",
        "target_s": TARGET_S,
        "pokes": len(latencies),
        "latency_median_s": statistics.median(latencies),
        "latency_max_s": max(latencies),
        "update_median_s": statistics.median(updates),
        "update_what": "update_median_s: offline re-estimation of the bags (alone on the machine); live_update: the "
        "estimator node's own wall time per update during the live run, beside the simulator and the recorder",
        "live_update_median_s": statistics.median(live) if live else None,
        "live_update_max_s": max(live) if live else None,
        "outside_update_max_s": max(outside) if outside else None,
        "met_at_demo_rate": max(latencies) <= TARGET_S,
        "trials": per_trial,
    }
    # the hardest condition is the 1 kHz load run (``benchmark load``): the target holds only if it holds there too
    load_path = out_dir / "load.json"
    if load_path.exists():
        load = json.loads(load_path.read_text())
        worst = load.get("targets", {}).get("latency_max_s", {}).get("worst", load["latency_s"]["max"])
        result["at_1khz_load"] = {"commit": load["commit"], "latency_max_s": worst, "met": worst <= TARGET_S}
    result["met"] = result["met_at_demo_rate"] and result.get("at_1khz_load", {}).get("met", False)
    if live:
        rest = f"; latency minus the live update at most {max(outside) * 1e3:.0f} ms" if outside else ""
        print(
            f"live update median {statistics.median(live):.2f} s, max {max(live):.2f} s (offline median "
            f"{statistics.median(updates):.2f} s){rest}"
        )
    print(
        f"latency max {max(latencies):.2f} s at the demo's 100 Hz (target {TARGET_S} s): "
        f"{'met' if result['met_at_demo_rate'] else 'MISSED'}; at 1 kHz load: "
        + (
            f"{result['at_1khz_load']['latency_max_s']:.2f} s ({'met' if result['at_1khz_load']['met'] else 'MISSED'})"
            if "at_1khz_load" in result
            else "not measured (run benchmark load): not judged met"
        )
    )
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "latency.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return result
