"""The simulated pokes against the estimator's contact model: how far off the sim, how far off the sensor noise.

    ./multiscope diagnose poke_consistency [--first 1000] [--sets 3] [--pokes 3]

Tuning seeds only (>= 1000). Per poke of a random-truth ``active`` run (wrench, the estimator in the loop), over the
contact (without its first ``DetectorConfig.transient_fraction``, as the detector averages):

- ``tip_um``: the probe's touching point (the action's ``probe_point`` placed by the probe's true pose) from the
  point where the simulator applies the force (the estimator's model: they are one point);
- ``sensed_um``: the line of action of the noise-free sensed wrench (``PandaSim.true_wrench_franka``, zeroed at
  the last sample before contact), per arm, from that point;
- ``measured_mm``: the line of action of the wrench the estimator got (the detector's ``Poke``, noise included)
  from the true contact point, per arm in its EE frame;
- ``predicted_mm``: what the sensor noise alone predicts for it, per arm: the RMS line offset of a mean over the
  contact's samples less its zeroing bias, sqrt(2 (sigma_T^2 + (sigma_F |r|)^2) (1/n_contact + 1/n_static)) / |F|
  with r the contact from the EE origin (the force's noise moves the line by its moment), from
  ``SimConfig.noise_floor`` and the sampling rate.

The sim is instrumented for the run by wrapping ``PandaSim.step_control`` (restored after). Prints a row per poke
and appends the run, stamped, to ``benchmarks/results/poke_consistency.jsonl``. About 10 s per run.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from multiscope_bringup import sim_pipeline
from multiscope_estimator.bench.provenance import append_stamped
from multiscope_estimator.core.geometry.lines import line_distance
from multiscope_estimator.core.pipeline import EstimationPipeline
from multiscope_estimator.core.sensing.poke_detector import DetectorConfig
from multiscope_evaluation.seeds import add_first_seed, check_first_seed
from multiscope_evaluation.trials import random_truth_run
from panda_sim_bridge.core.config import PokeTiming, SimConfig
from panda_sim_bridge.core.sim import PandaSim


@contextmanager
def instrumented(contacts: list[list[tuple[Any, ...]]]) -> Iterator[None]:
    """While active, each poke's contact appends its steps to ``contacts``.

    Per step: the probe tip's offset from the applied force, both arms' sensed-line offsets (m), the force's point.
    """
    step = PandaSim.step_control
    state: dict[str, Any] = {"rest": None, "touch": None, "steps": None}  # touch: set by poke_geometry's wrapper

    def step_control(self: PandaSim) -> None:
        step(self)
        sensed = [-self.true_wrench_franka(i) for i in (0, 1)]
        if self._force is None:
            if state["steps"]:
                contacts.append(state["steps"])
            state["rest"], state["steps"] = sensed, None
            return
        point, _ = self._force
        rows = state["steps"] = state["steps"] or []
        w_T_probe = self.object_pose(1)
        touch = state["touch"] if state["touch"] is not None else self.probe_tip_obj
        tip = w_T_probe[:3, :3] @ touch + w_T_probe[:3, 3]
        lines = []
        for i in (0, 1):
            r = np.linalg.solve(self.ee_pose(i), np.append(point, 1.0))[:3]
            lines.append(float(line_distance(r, sensed[i] - state["rest"][i])))
        rows.append((float(np.linalg.norm(tip - point)), *lines, point.copy()))

    names = vars(sim_pipeline)  # the name the pipeline calls (imported there from panda_sim_bridge)
    geometry = names["poke_geometry"]

    def poke_geometry(sim: PandaSim, action: Any) -> Any:
        state["touch"] = None if action.probe_point is None else np.asarray(action.probe_point, dtype=np.float64)
        return geometry(sim, action)

    PandaSim.step_control = step_control  # type: ignore[method-assign]
    names["poke_geometry"] = poke_geometry
    try:
        yield
    finally:
        PandaSim.step_control = step  # type: ignore[method-assign]
        names["poke_geometry"] = geometry


def predicted_line_mm(force_n: float, lever_m: float) -> float:
    """The RMS line offset (mm) the sensor noise floor alone gives a detector's poke (see the docstring)."""
    sim, timing, det = SimConfig(), PokeTiming(), DetectorConfig()
    n_contact = timing.contact * (1.0 - det.transient_fraction) * sim.control_rate
    n_static = (det.static_window_s - det.guard_s) * sim.control_rate
    sigma_f, sigma_t = sim.noise_floor
    moment = sigma_t**2 + (sigma_f * lever_m) ** 2
    return float(np.sqrt(2.0 * moment * (1.0 / n_contact + 1.0 / n_static)) / force_n * 1e3)


def consistency_run(seed: int, pokes: int) -> list[dict[str, Any]]:
    """One run's per-poke rows (see the docstring)."""
    run = random_truth_run("wrench", seed)
    settings = dataclasses.replace(run.settings(), actions=pokes, policy="active")
    contacts: list[list[tuple[Any, ...]]] = []
    held: list[EstimationPipeline] = []
    with instrumented(contacts):
        sim_pipeline.run_sim_demo(settings, None, lambda _row: None, pipeline_out=held)
    rows = []
    skip = DetectorConfig().transient_fraction
    for k, (contact, detected) in enumerate(zip(contacts, held[0].pokes, strict=False)):
        steps = contact[int(len(contact) * skip) :]
        tip, tool_line, probe_line = (float(np.mean([s[j] for s in steps])) for j in range(3))
        point_w, poke = steps[-1][3], detected.poke
        contact_ee = [np.linalg.solve(poke.w_T_ee[i], np.append(point_w, 1.0))[:3] for i in (0, 1)]
        measured = [float(line_distance(contact_ee[i], poke.wrench_ee[i])) for i in (0, 1)]
        force = float(np.linalg.norm(poke.wrench_ee[0, :3]))
        rows.append(
            {
                "seed": seed,
                "poke": k,
                "tip_um": tip * 1e6,
                "sensed_um": [tool_line * 1e6, probe_line * 1e6],
                "measured_mm": [m * 1e3 for m in measured],
                "predicted_mm": [predicted_line_mm(force, float(np.linalg.norm(r))) for r in contact_ee],
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    """Run the active policy on ``--sets`` tuning seeds and print each poke's consistency."""
    parser = argparse.ArgumentParser(prog="multiscope diagnose poke_consistency", description=__doc__.splitlines()[0])
    add_first_seed(parser)
    parser.add_argument("--sets", type=int, default=3, help="runs (sim seeds first..)")
    parser.add_argument("--pokes", type=int, default=3, help="pokes per run")
    args = parser.parse_args(argv)
    check_first_seed(parser, args.first)
    rows: list[dict[str, Any]] = []
    for seed in range(args.first, args.first + args.sets):
        for row in consistency_run(seed, args.pokes):
            rows.append(row)
            print(
                f"seed {seed} poke {row['poke']}: probe tip {row['tip_um']:.1f} um from the force; noise-free sensed"
                f" lines {row['sensed_um'][0]:.1f} / {row['sensed_um'][1]:.1f} um; measured lines (tool / probe arm)"
                f" {row['measured_mm'][0]:.3f} / {row['measured_mm'][1]:.3f} mm, the noise predicts"
                f" {row['predicted_mm'][0]:.3f} / {row['predicted_mm'][1]:.3f} mm RMS",
                flush=True,
            )
    measured = np.array([r["measured_mm"] for r in rows]).ravel()
    summary = {
        "pokes": len(rows),
        "tip_um_max": max(r["tip_um"] for r in rows),
        "sensed_um_max": max(max(r["sensed_um"]) for r in rows),
        "measured_mm_rms": float(np.sqrt(np.mean(np.square(measured)))),
        "predicted_mm_rms": float(np.sqrt(np.mean(np.square([r["predicted_mm"] for r in rows])))),
    }
    s = summary
    print(
        f"{s['pokes']} pokes: probe tip at most {s['tip_um_max']:.1f} um from the force, noise-free lines at most"
        f" {s['sensed_um_max']:.1f} um off; measured lines {s['measured_mm_rms']:.3f} mm RMS, the noise floor alone"
        f" {s['predicted_mm_rms']:.3f} mm"
    )
    out = Path("benchmarks/results/poke_consistency.jsonl")
    doc = append_stamped(out, {"first": args.first, "sets": args.sets, "pokes": args.pokes, "summary": summary})
    print(f"appended {out} at {doc['commit']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
