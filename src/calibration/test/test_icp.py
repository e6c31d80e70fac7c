"""Calibration: recovery of a known correction (its direction), order invariance, degenerate data, YAML round trip."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from multiscope_calibration.core.icp import CalibrationError, corrected_base, fit_correction
from multiscope_calibration.core.session import write_outputs
from multiscope_estimator.core.geometry.se3 import base_matrix


def random_poses(n: int, rng: np.random.Generator, rot_deg: float = 40.0) -> np.ndarray:
    out = np.tile(np.eye(4), (n, 1, 1))
    out[:, :3, :3] = Rotation.from_rotvec(rng.uniform(-1, 1, (n, 3)) * np.deg2rad(rot_deg)).as_matrix()
    out[:, :3, 3] = np.array([0.5, 0.0, 0.4]) + rng.uniform(-0.1, 0.1, (n, 3))
    return out


def known_correction() -> np.ndarray:
    c = np.eye(4)
    c[:3, :3] = Rotation.from_euler("zyx", [0.6, -0.2, 0.3], degrees=True).as_matrix()
    c[:3, 3] = [0.008, -0.006, 0.004]
    return c


def test_recovers_known_correction_and_its_direction() -> None:
    rng = np.random.default_rng(0)
    a1 = random_poses(40, rng)
    c = known_correction()
    a2 = np.linalg.inv(c) @ a1  # arm 2's nominal belief: the truth moved by C^-1, so C sends it back onto arm 1
    fit = fit_correction(a1, a2)
    np.testing.assert_allclose(fit.correction, c, atol=1e-9)
    assert fit.rms_before_m > 5e-3
    assert fit.rms_after_m < 1e-9
    nominal = np.eye(4)
    np.testing.assert_allclose(corrected_base(nominal, fit), c, atol=1e-9)


def test_invariant_to_sample_order_and_rejects_outliers() -> None:
    rng = np.random.default_rng(1)
    a1 = random_poses(40, rng)
    c = known_correction()
    a2 = np.linalg.inv(c) @ a1
    perm = rng.permutation(40)
    np.testing.assert_allclose(
        fit_correction(a1[perm], a2[perm]).correction, fit_correction(a1, a2).correction, atol=1e-9
    )
    a2_bad = a2.copy()
    a2_bad[3, :3, 3] += [0.02, 0.0, 0.0]  # one sample 2 cm off (a slipped coupling)
    fit = fit_correction(a1, a2_bad)
    assert fit.inliers < 40 * 4
    np.testing.assert_allclose(fit.correction[:3, 3], c[:3, 3], atol=1e-6)


def test_degenerate_data_is_refused() -> None:
    rng = np.random.default_rng(2)
    a1 = random_poses(40, rng)
    with pytest.raises(CalibrationError, match="too few samples"):
        fit_correction(a1[:5], a1[:5])
    still = random_poses(40, rng, rot_deg=0.5)
    with pytest.raises(CalibrationError, match="does not excite rotation"):
        fit_correction(still, still)
    apart = a1.copy()
    apart[:20, :3, 3] += 0.2  # the second arm did not follow the first
    with pytest.raises(CalibrationError, match="not moving together"):
        fit_correction(a1, apart)


def test_yaml_round_trip_into_node_parameters(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    a1 = random_poses(30, rng)
    c = known_correction()
    fit = fit_correction(a1, np.linalg.inv(c) @ a1)
    nominal = np.eye(4)
    nominal[:3, :3] = Rotation.from_euler("z", np.pi).as_matrix()
    nominal[:3, 3] = [1.0, 0.0, 0.0]
    write_outputs(tmp_path / "cal", fit, nominal, "panda_2", {})
    doc = yaml.safe_load((tmp_path / "cal" / "calibration.yaml").read_text())
    base = doc["/**"]["ros__parameters"]["probe_arm_base"]
    expected = c @ nominal
    assert len(base) == 6  # the full 6-DoF base: roll and pitch are not dropped
    np.testing.assert_allclose(base_matrix(base), expected, atol=1e-12)
    # the file is a valid ROS 2 parameter file for the estimator node
    import rclpy  # noqa: PLC0415
    from rclpy.context import Context  # noqa: PLC0415

    from multiscope_estimator.node.estimator_node import EstimatorNode  # noqa: PLC0415

    ctx = Context()
    rclpy.init(context=ctx, args=["--ros-args", "--params-file", str(tmp_path / "cal" / "calibration.yaml")])
    try:
        node = EstimatorNode(context=ctx)  # a ``/**`` section applies to every node name
        assert node.get_parameter("probe_arm_base").value == pytest.approx(base)
        node.destroy_node()
    finally:
        ctx.try_shutdown()
