"""From joint-state pairs of a coupled motion to a calibration: FK of both arms, the fit, and its outputs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from multiscope_calibration.core.icp import (
    CalibrationConfig,
    CalibrationFit,
    corrected_base,
    fit_correction,
)
from multiscope_estimator.core.geometry.se3 import base_values
from multiscope_estimator.core.sensing.kinematics import ArmKinematics

Array = NDArray[np.float64]


def attachment_matrix(xyz_rpy: list[float] | tuple[float, ...]) -> Array:
    """(4, 4) ``ee1_T_ee2`` of the attachment from x, y, z (m) and extrinsic roll, pitch, yaw (rad)."""
    out = np.eye(4)
    out[:3, :3] = Rotation.from_euler("xyz", list(xyz_rpy[3:])).as_matrix()
    out[:3, 3] = list(xyz_rpy[:3])
    return out


def attachment_poses(
    kin1: ArmKinematics, kin2: ArmKinematics, q1: Array, q2: Array, ee1_T_ee2: Array
) -> tuple[Array, Array]:
    """The attachment frame (arm 1's EE) through each arm: ``w_T_a1 = FK1(q1)``, ``w_T_a2 = FK2(q2) ee2_T_ee1``."""
    a1 = np.stack([kin1.fk(q) for q in q1])
    ee2_T_ee1 = np.linalg.inv(ee1_T_ee2)
    a2 = np.stack([kin2.fk(q) @ ee2_T_ee1 for q in q2])
    return a1, a2


def calibrate(
    kin1: ArmKinematics,
    kin2: ArmKinematics,
    q1: Array,
    q2: Array,
    ee1_T_ee2: Array,
    config: CalibrationConfig | None = None,
) -> CalibrationFit:
    """Fit the correction of arm 2's base from paired joint positions (N, 7) of a coupled motion."""
    a1, a2 = attachment_poses(kin1, kin2, q1, q2, ee1_T_ee2)
    return fit_correction(a1, a2, config)


def write_outputs(
    out: Path, fit: CalibrationFit, world_T_base2_nominal: Array, arm: str, extra: dict[str, Any]
) -> None:
    """``calibration.json`` and ``calibration.yaml`` (ROS 2 parameter file for sim_node and estimator_node)."""
    corrected = corrected_base(world_T_base2_nominal, fit)
    data = {
        **extra,
        "rms_before_m": fit.rms_before_m,
        "rms_after_m": fit.rms_after_m,
        "samples": fit.samples,
        "inliers": fit.inliers,
        "estimated_correction": {
            "translation_m": fit.translation.tolist(),
            "rotation_rad": fit.rotation_vector.tolist(),
            "matrix": fit.correction.tolist(),
            "direction": "sends arm 2's nominal frame onto the truth: world_T_base2 = C @ nominal",
        },
        "corrected_base": base_values(corrected),
    }
    out.mkdir(parents=True, exist_ok=False)
    (out / "calibration.json").write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    # every node of the cell reads the cell's parameters (``/**``); the simulator is the truth and is not given it
    doc = {"/**": {"ros__parameters": {"probe_arm_base": base_values(corrected)}}}
    (out / "calibration.yaml").write_text(
        f"# Calibrated base of {arm}: x, y, z (m), roll, pitch, yaw (rad, fixed axes). Load after the cell's\n"
        "# parameter file: --ros-args --params-file cell.yaml --params-file this file.\n"
        + yaml.safe_dump(doc, sort_keys=False),
        encoding="utf-8",
    )
