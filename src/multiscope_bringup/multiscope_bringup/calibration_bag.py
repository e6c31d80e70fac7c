"""Calibration sessions as bags: a simulated coupled motion written to MCAP, and calibration from a recording.

A session bag holds, per arm, ``/<arm>/joint_states``, ``/<arm>/robot_description`` and ``/<arm>/base_pose`` (the
nominal base, latched), plus ``/calibration/attachment`` (``PoseStamped``: the probe EE in the tool EE frame while
attached). Simulated sessions also hold ``/sim/ground_truth/<probe arm>/base_pose`` (the true base). The coupled
configurations are held for ``hold_s`` each, as an operator pauses at each pose of a guided motion; arm 2's driver
stamps 1 ms after arm 1's, so pairing is exercised.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rosbags.highlevel import AnyReader

from multiscope_bringup.bag import (
    LATCHED_QOS,
    BagError,
    BagRecorder,
    Messages,
    first_message,
    pose_to_matrix,
    typestore,
)
from multiscope_bringup.bag_cell import BagCell, CellError, arm_models, read_cell_topics
from multiscope_calibration.core.icp import CalibrationConfig, CalibrationFit
from multiscope_calibration.core.samples import JointSampleLog
from multiscope_calibration.core.session import calibrate
from multiscope_estimator.core.sensing.kinematics import ArmKinematics
from multiscope_estimator.node.boundary import InputRejectedError, joint_positions, stamp_ns
from panda_sim_bridge.core.coupled import perturbed_urdf, simulate_coupled_motion
from panda_sim_bridge.core.urdf import ee_frame, joint_names, prefixed_urdf

Array = NDArray[np.float64]
ATTACHMENT_TOPIC = "/calibration/attachment"


@dataclass(frozen=True)
class CoupledSessionSettings:
    """A simulated session: configurations, true base error of arm 2, encoder noise and URDF error, timing."""

    configurations: int = 60
    base_error: tuple[float, float, float, float] = (0.008, -0.006, 0.004, float(np.deg2rad(0.5)))
    encoder_noise: float = 1e-4
    link_error: float = 5e-4
    seed: int = 0
    hold_s: float = 0.25
    rate_hz: float = 20.0
    arms: tuple[str, str] = ("panda_1", "panda_2")


def write_coupled_bag(path: Path, settings: CoupledSessionSettings) -> dict[str, int]:
    """Simulate the coupled motion and record it as a session bag; returns message counts per topic."""
    rng = np.random.default_rng(settings.seed)
    motion = simulate_coupled_motion(settings.configurations, settings.base_error, rng, settings.encoder_noise)
    arms = settings.arms
    # the probe arm's model carries link errors: the recorded robot_description is what the cell believes
    urdfs = (prefixed_urdf(arms[0]), perturbed_urdf(prefixed_urdf(arms[1]), settings.link_error, rng))
    with BagRecorder(path) as rec:
        m = Messages(rec.store)
        for arm, urdf, base in zip(arms, urdfs, (motion.world_T_base1, motion.world_T_base2_nominal), strict=True):
            rec.write(f"/{arm}/robot_description", m.string(urdf), 0, LATCHED_QOS)
            rec.write(f"/{arm}/base_pose", m.pose_stamped(0, "world", base), 0, LATCHED_QOS)
        rec.write(f"/sim/ground_truth/{arms[1]}/base_pose", m.pose_stamped(0, "world", motion.world_T_base2_true), 0)
        rec.write(ATTACHMENT_TOPIC, m.pose_stamped(0, ee_frame(arms[0]), motion.ee1_T_ee2), 0, LATCHED_QOS)
        per_pose = max(1, round(settings.hold_s * settings.rate_hz))
        dt = int(1e9 / settings.rate_hz)
        t = 1_000_000_000
        zeros = np.zeros(9)
        for q1, q2 in zip(motion.q1, motion.q2, strict=True):
            for _ in range(per_pose):
                for k, (arm, q) in enumerate(zip(arms, (q1, q2), strict=True)):
                    stamp = t + k * 1_000_000
                    full = np.concatenate([q, [0.04, 0.04]])
                    rec.write(f"/{arm}/joint_states", m.joint_state(stamp, joint_names(arm), full, zeros, zeros), stamp)
                t += dt
        return dict(rec.counts)


@dataclass(frozen=True)
class BagCalibration:
    """The fit of a session bag, the nominal base it corrects, the true base when the bag has it, the arm names."""

    fit: CalibrationFit
    nominal_base: Array
    true_base: Array | None
    arms: tuple[str, str]
    rejected: dict[str, int]


def calibrate_bag(
    bag: Path,
    cell: BagCell | None = None,
    attachment: Array | None = None,
    tolerance_ns: int = 2_000_000,
    max_pairs: int = 400,
    config: CalibrationConfig | None = None,
) -> BagCalibration:
    """Calibrate arm 2's base from a session bag; ``attachment`` overrides ``/calibration/attachment``.

    ``cell`` (default: the simulated one) names the joint-state topics, EE frames, URDFs and nominal bases, resolved
    from the bag as offline estimation resolves them (``bag_cell``): a real drivers' recording works the same way.
    """
    cell = cell or BagCell()
    arms = cell.arms
    if not bag.exists():
        raise BagError(f"bag not found: {bag}")
    try:
        reader = AnyReader([bag], default_typestore=typestore())
        reader.open()
    except Exception as err:  # rosbags raises several types for corrupt input
        raise BagError(f"cannot read bag {bag}: {err}") from err
    try:
        by_topic = {c.topic: c for c in reader.connections}
        js_topics, _ = cell.topics()
        needed = [*js_topics] + ([ATTACHMENT_TOPIC] if attachment is None else [])
        missing = [t for t in needed if t not in by_topic]
        if missing:
            raise BagError(f"bag {bag} lacks required topic(s): {', '.join(missing)}")
        latched, statics = read_cell_topics(reader, by_topic, cell)
        try:
            urdfs, bases = arm_models(cell, latched, statics)
        except CellError as err:
            raise BagError(f"bag {bag}: {err}") from err
        kin = [ArmKinematics(u, cell.ee_frame.format(arm=a), b) for u, a, b in zip(urdfs, arms, bases, strict=True)]
        if attachment is None:
            attachment = pose_to_matrix(first_message(reader, by_topic[ATTACHMENT_TOPIC]).pose)
        truth_conn = by_topic.get(f"/sim/ground_truth/{arms[1]}/base_pose")
        true_base = pose_to_matrix(first_message(reader, truth_conn).pose) if truth_conn is not None else None
        log = JointSampleLog()
        rejected: dict[str, int] = {}
        streams = {t: i for i, t in enumerate(js_topics)}
        conns = [by_topic[t] for t in streams]
        for conn, _, raw in reader.messages(connections=conns):
            arm = streams[conn.topic]
            msg: Any = reader.deserialize(raw, conn.msgtype)
            try:
                log.add(arm, stamp_ns(msg), joint_positions(msg, kin[arm].joint_names))
            except InputRejectedError as rej:
                rejected[rej.reason] = rejected.get(rej.reason, 0) + 1
        stamps, q1, q2 = log.pairs(tolerance_ns, max_pairs)
        if len(stamps) == 0:
            raise BagError(f"bag {bag}: no joint-state pairs within {tolerance_ns * 1e-6:.1f} ms")
        fit = calibrate(kin[0], kin[1], q1, q2, attachment, config)
        return BagCalibration(fit, kin[1].world_T_base, true_base, arms, {**rejected, **log.rejected})
    finally:
        reader.close()
