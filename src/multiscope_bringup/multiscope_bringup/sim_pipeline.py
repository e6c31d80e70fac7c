"""The simulated main job without DDS: PandaSim -> per-arm streams -> poke detection -> MultiSCOPE, recorded to MCAP.

The estimator sees only what it would see on the real cell: joint positions (EE poses by forward kinematics from
the URDF and the nominal base poses) and libfranka-convention wrenches with weight, noise and bias. The ground
truth is used only to report errors.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from multiscope_bringup.bag import LATCHED_QOS, RELIABLE_QOS, SENSOR_QOS, BagRecorder, Messages
from multiscope_bringup.chooser import Chooser
from multiscope_bringup.demo_settings import DemoRow, DemoSettings
from multiscope_bringup.truth import errors_cm_deg
from multiscope_estimator.core.geometry.objects import load_object
from multiscope_estimator.core.pipeline import EstimationPipeline, PipelineConfig
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from multiscope_estimator.core.sensing.poke_detector import DetectedPoke
from panda_sim_bridge.core.actions import (
    poke_geometry,
    start_poke,
)
from panda_sim_bridge.core.cell_effects import arm_as_it_stands
from panda_sim_bridge.core.config import ArmConfig, SimConfig
from panda_sim_bridge.core.coupled import base_matrix, error_transform
from panda_sim_bridge.core.fidelity import CELL_STREAM, control_rate_hz
from panda_sim_bridge.core.observability import observability
from panda_sim_bridge.core.sim import PandaSim
from panda_sim_bridge.core.urdf import WRENCH_TOPIC, ee_frame, joint_names, prefixed_urdf

Array = NDArray[np.float64]
__all__ = ["DemoRow", "DemoSettings", "run_sim_demo", "simulate_pokes"]  # the settings' home is demo_settings


def _true_probe_arm(settings: DemoSettings, cell_rng: np.random.Generator) -> ArmConfig:
    """The probe arm as it truly stands: its nominal base with ``probe_base_error`` and the fidelity's residual."""
    nominal = SimConfig().arms[1]
    true_probe = error_transform(settings.probe_base_error) @ base_matrix(nominal)
    xyz = (float(true_probe[0, 3]), float(true_probe[1, 3]), float(true_probe[2, 3]))
    told = ArmConfig(nominal.name, xyz, nominal.base_yaw + settings.probe_base_error[3], nominal.home)
    return arm_as_it_stands(told, settings.fidelity.base_residual, cell_rng)


def simulate_pokes(settings: DemoSettings, report: dict[str, Any] | None = None) -> list[DetectedPoke]:
    """The pokes the estimator's detector finds in a simulated run, without running the filter.

    For benchmarks that estimate one simulated run many times (seeds, ablations); ``report`` as ``run_sim_demo``.
    """
    detected: list[DetectedPoke] = []
    run_sim_demo(settings, None, lambda r: None, detected, report)
    return detected


def run_sim_demo(
    settings: DemoSettings,
    bag_path: Path | None,
    on_row: Callable[[DemoRow], None],
    detect_only: list[DetectedPoke] | None = None,
    report: dict[str, Any] | None = None,
    pipeline_out: list[EstimationPipeline] | None = None,
) -> list[DemoRow]:
    """Run the simulated pokes through the estimator; record every topic to ``bag_path`` (rosbag2 MCAP) if given.

    With ``detect_only`` (a list), detected pokes are appended to it and the filter is not run (no rows).
    ``report`` (a dict) gets the run's ``observability`` (``panda_sim_bridge.core.observability``, of the pokes
    executed, at the true grasps) and ``sequence_attempts`` (sequences the planner made to avoid a degenerate one).
    ``pipeline_out`` (a list) gets the run's estimation pipeline, its pokes and results (diagnostics that need them).
    """
    rng = np.random.default_rng(settings.seed)
    sim_rng, plan_rng = (np.random.default_rng(s) for s in rng.integers(2**31, size=2))
    # the fidelity's own draws: an ideal run draws from the generators above exactly what it always did
    cell_rng = np.random.default_rng([settings.seed, CELL_STREAM])
    fidelity = settings.fidelity
    sim = PandaSim(
        SimConfig(
            arms=(SimConfig().arms[0], _true_probe_arm(settings, cell_rng)),
            tool=settings.tool,
            probe=settings.probe,
            tool_pose=settings.tool_pose,
            probe_pose=settings.probe_pose,
            noise_percent=settings.noise_percent,
            control_rate=control_rate_hz(fidelity),
            fidelity=fidelity,
        ),
        sim_rng,
        cell_rng=cell_rng,
    )
    nominal = SimConfig().arms
    arms = [a.name for a in sim.config.arms]
    frames = (ee_frame(arms[0]), ee_frame(arms[1]))
    believed = (
        np.array(settings.estimator_probe_base).reshape(4, 4)
        if settings.estimator_probe_base is not None
        else base_matrix(nominal[1])
    )
    bases = (base_matrix(nominal[0]), believed)
    kin = tuple(ArmKinematics(prefixed_urdf(a), ee_frame(a), bases[i]) for i, a in enumerate(arms))
    names = [joint_names(a) for a in arms]
    chain = [[names[i].index(n) for n in kin[i].joint_names] for i in range(2)]  # the joints FK reads
    pipeline = EstimationPipeline(
        load_object(settings.tool),
        load_object(settings.probe),
        (kin[0], kin[1]),
        PipelineConfig(
            filter=settings.estimator, seed=settings.seed if settings.filter_seed is None else settings.filter_seed
        ),
    )
    if pipeline_out is not None:
        pipeline_out.append(pipeline)
    truth = [np.array(settings.tool_pose), np.array(settings.probe_pose)]
    rows: list[DemoRow] = []
    recorder = BagRecorder(bag_path) if bag_path is not None else None
    msgs = Messages(recorder.store) if recorder is not None else None

    def record(topic: str, msg: Any, t_ns: int, qos: Any = SENSOR_QOS) -> None:
        if recorder is not None:
            recorder.write(topic, msg, t_ns, qos)

    def on_step(s: PandaSim) -> None:
        t_ns = s.time_ns
        samples = [s.sample(0), s.sample(1)]
        if msgs is not None:
            record("/clock", msgs.clock(t_ns), t_ns)
            for i, a in enumerate(arms):
                smp = samples[i]
                record(
                    f"/{a}/joint_states", msgs.joint_state(t_ns, names[i], smp.position, smp.velocity, smp.effort), t_ns
                )
                record(WRENCH_TOPIC.format(arm=a), msgs.wrench_stamped(t_ns, frames[i], smp.wrench_franka), t_ns)
        detected = []
        for i in (1, 0):  # the tool wrench last: it completes the pair (any order works, see StreamPairer)
            detected += pipeline.feed_joint_state(i, t_ns, samples[i].position[chain[i]])
        detected += pipeline.feed_wrench(1, t_ns, samples[1].wrench_franka)
        detected += pipeline.feed_wrench(0, t_ns, samples[0].wrench_franka)
        for done in detected:
            handle(done)

    def handle(done: DetectedPoke) -> None:
        if detect_only is not None:
            detect_only.append(done)
            return
        res = pipeline.update(done)
        te, tr, pe, pr = errors_cm_deg(res, truth)
        row = DemoRow(
            len(rows),
            te,
            tr,
            pe,
            pr,
            res.duration_s,
            res.memory_dropped,
            res.tool.mean.tolist(),
            res.probe.mean.tolist(),
            refine_cost=res.refinement.get("cost"),
            tool_answers=res.answers[:, :3].tolist(),
            answer_costs=res.answer_costs.tolist(),
        )
        rows.append(row)
        on_row(row)
        if msgs is not None:
            franka = -np.asarray(done.poke.wrench_ee)
            record(
                "/multiscope/poke",
                msgs.poke_event(
                    done.end_ns, row.action, done.start_ns, done.end_ns, frames, franka, done.poke.wrench_cov
                ),
                done.end_ns,
                RELIABLE_QOS,
            )
            for obj, est_obj, frame in (("tool", res.tool, frames[0]), ("probe", res.probe, frames[1])):
                record(
                    f"/multiscope/{obj}/particles",
                    msgs.particle_cloud(done.end_ns, frame, obj, est_obj.poses, est_obj.weights),
                    done.end_ns,
                )
                record(
                    f"/multiscope/{obj}/pose",
                    msgs.pose_with_covariance(done.end_ns, frame, est_obj.mean, est_obj.covariance),
                    done.end_ns,
                    LATCHED_QOS,
                )

    try:
        if recorder is not None:
            recorder.__enter__()
        if msgs is not None:
            for obj, frame, pose in (("tool", frames[0], truth[0]), ("probe", frames[1], truth[1])):
                record(f"/sim/ground_truth/{obj}", msgs.pose_stamped_se2(0, frame, pose), 0, LATCHED_QOS)
            for i, a in enumerate(arms):
                record(f"/{a}/robot_description", msgs.string(prefixed_urdf(a)), 0, LATCHED_QOS)
                # what the cell is told (a real cell's bag holds its calibration, not the truth)
                record(f"/{a}/base_pose", msgs.pose_stamped(0, "world", bases[i]), 0, LATCHED_QOS)
        sim.settle(0.5)
        chooser = Chooser(sim, pipeline, settings, plan_rng)
        executed = []
        for k in range(settings.actions):
            action = chooser.next(k, rows)
            if action is None:
                break
            executed.append(poke_geometry(sim, action))
            start_poke(sim, action)
            while sim.busy:
                sim.step_control()
                on_step(sim)
            for p in sim.pokes[-1:]:
                if msgs is not None:
                    record(
                        "/sim/poke",
                        msgs.poke_event(
                            p.end_ns,
                            p.index,
                            p.contact_start_ns,
                            p.contact_end_ns,
                            frames,
                            np.zeros((2, 6)),
                            np.zeros((2, 36)),
                        ),
                        p.end_ns,
                        RELIABLE_QOS,
                    )
        if report is not None:
            obs = observability(sim.meshes[0], (sim.in_hand[0], sim.in_hand[1]), executed)
            log = chooser.executor.log
            report.update(
                observability=obs.summary(),
                sequence_attempts=chooser.attempts,
                planner_fallbacks=chooser.fallbacks,
                executor_pokes=log.pokes,
                executor_misses=log.misses,
                executor_prior_fallbacks=log.prior_fallbacks,
                executor_unplanned=log.unplanned,
                executor_reasons=log.reasons,
                executor_contact_beyond_m=log.contact_beyond_m,
            )
    finally:
        if recorder is not None:
            recorder.__exit__(None, None, None)
        sim.close()
    return rows
