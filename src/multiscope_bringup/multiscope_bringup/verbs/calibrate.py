"""``multiscope calibrate --sim | BAG``: EE-to-EE ICP calibration of the probe arm's base.

``--sim`` simulates a coupled motion with a known base error; ``BAG`` calibrates from a recorded session (joint
states of both arms, their robot_description and base_pose, and ``/calibration/attachment`` or ``--attachment``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from multiscope_bringup.verbs.args import float_list


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the calibrate verb's arguments."""
    parser.add_argument("bag", nargs="?", type=Path, default=None, help="session bag (rosbag2 MCAP directory)")
    parser.add_argument("--sim", action="store_true", help="simulate the coupled motion instead of reading a bag")
    parser.add_argument("--arms", default=None, help="reference (tool) arm and calibrated (probe) arm of a bag")
    parser.add_argument("--params", type=Path, default=None, help="the cell's ROS 2 parameter file (bag input)")
    parser.add_argument(
        "--attachment",
        type=float_list(6, "X,Y,Z,ROLL_DEG,PITCH_DEG,YAW_DEG"),
        default=None,
        help="probe EE in the tool EE frame while attached (bag input; default: the bag's /calibration/attachment)",
    )
    parser.add_argument(
        "--base-error",
        type=float_list(4, "X,Y,Z,YAW_DEG (m, m, m, deg)"),
        default=(0.008, -0.006, 0.004, 0.5),
        help="true error of arm 2's base, X,Y,Z (m), YAW (deg); default 0.008,-0.006,0.004,0.5",
    )
    parser.add_argument("--samples", type=int, default=60, help="coupled-motion samples (default 60)")
    parser.add_argument("--encoder-noise", type=float, default=0.0, help="joint encoder noise sigma, deg")
    parser.add_argument("--link-error", type=float, default=0.0, help="URDF joint-origin error bound, m")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    parser.add_argument("--out", type=Path, default=Path("runs/calibration"), help="new output directory")


def run(args: argparse.Namespace) -> int:
    """Simulate, calibrate, write ``calibration.json`` and ``calibration.yaml``."""
    import numpy as np  # noqa: PLC0415

    from multiscope_calibration.core.icp import CalibrationError  # noqa: PLC0415
    from multiscope_calibration.core.session import calibrate, write_outputs  # noqa: PLC0415
    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415
    from multiscope_estimator.core.sensing.kinematics import ArmKinematics  # noqa: PLC0415
    from panda_sim_bridge.core.coupled import perturbed_urdf, simulate_coupled_motion  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import ee_frame, prefixed_urdf  # noqa: PLC0415

    if args.sim == (args.bag is not None):
        print("multiscope calibrate: error: give either --sim or a BAG", file=sys.stderr)
        return 2
    if args.out.exists():
        print(f"multiscope calibrate: error: output directory {args.out} exists", file=sys.stderr)
        return 2
    if args.samples < 1 or args.encoder_noise < 0 or args.link_error < 0:
        print("multiscope calibrate: error: --samples must be >= 1, noise and link error >= 0", file=sys.stderr)
        return 2
    if args.bag is not None:
        return _from_bag(args)
    rng = np.random.default_rng(args.seed)
    x, y, z, yaw_deg = args.base_error
    noise_rad = float(np.deg2rad(args.encoder_noise))
    motion = simulate_coupled_motion(args.samples, (x, y, z, float(np.deg2rad(yaw_deg))), rng, noise_rad)
    urdf2 = (
        perturbed_urdf(prefixed_urdf("panda_2"), args.link_error, rng)
        if args.link_error > 0
        else prefixed_urdf("panda_2")
    )
    kin1 = ArmKinematics(prefixed_urdf("panda_1"), ee_frame("panda_1"), motion.world_T_base1)
    kin2 = ArmKinematics(urdf2, ee_frame("panda_2"), motion.world_T_base2_nominal)
    try:
        fit = calibrate(kin1, kin2, motion.q1, motion.q2, motion.ee1_T_ee2)
    except CalibrationError as err:
        print(f"multiscope calibrate: error: {err}", file=sys.stderr)
        return 1
    truth = motion.world_T_base2_true @ np.linalg.inv(motion.world_T_base2_nominal)
    extra = {
        **provenance(),
        "seed": args.seed,
        "encoder_noise_rad": noise_rad,
        "link_error_m": args.link_error,
        "true_error": {
            "translation_m": [x, y, z],
            "rotation_rad": [0.0, 0.0, float(np.deg2rad(yaw_deg))],
            "yaw_rad": float(np.deg2rad(yaw_deg)),
            "matrix": truth.tolist(),
        },
    }
    write_outputs(args.out, fit, motion.world_T_base2_nominal, "panda_2", extra)
    print(_report(fit, truth))
    print(f"wrote {args.out / 'calibration.json'} and {args.out / 'calibration.yaml'}")
    return 0


def _report(fit: Any, truth: Any) -> str:
    """One line: samples, RMS before/after and, when the truth is known, the correction's error."""
    import numpy as np  # noqa: PLC0415

    text = f"samples {fit.samples}  rms before {fit.rms_before_m * 1e3:.2f} mm  after {fit.rms_after_m * 1e3:.3f} mm"
    if truth is not None:
        t_err = float(np.linalg.norm(fit.translation - truth[:3, 3]))
        r_err = float(np.rad2deg(np.linalg.norm(fit.correction[:3, :3] @ truth[:3, :3].T - np.eye(3))))
        text += f"  correction error {t_err * 1e3:.4f} mm / {r_err:.4f} deg"
    return text


def _from_bag(args: argparse.Namespace) -> int:
    """Calibrate from a recorded session bag."""
    import numpy as np  # noqa: PLC0415
    from scipy.spatial.transform import Rotation  # noqa: PLC0415

    from multiscope_bringup.bag import BagError  # noqa: PLC0415
    from multiscope_bringup.bag_cell import CellError  # noqa: PLC0415
    from multiscope_bringup.calibration_bag import calibrate_bag  # noqa: PLC0415
    from multiscope_bringup.verbs.estimate import cell_from_args  # noqa: PLC0415
    from multiscope_calibration.core.icp import CalibrationError  # noqa: PLC0415
    from multiscope_calibration.core.session import attachment_matrix, write_outputs  # noqa: PLC0415
    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415

    try:
        cell = cell_from_args(args)
    except CellError as err:
        print(f"multiscope calibrate: error: {err}", file=sys.stderr)
        return 2
    attachment = None
    if args.attachment is not None:
        attachment = attachment_matrix([*args.attachment[:3], *np.deg2rad(args.attachment[3:])])
    try:
        cal = calibrate_bag(args.bag, cell, attachment)
    except (BagError, CalibrationError, ValueError) as err:
        print(f"multiscope calibrate: error: {err}", file=sys.stderr)
        return 2 if isinstance(err, BagError) else 1
    truth = None if cal.true_base is None else cal.true_base @ np.linalg.inv(cal.nominal_base)
    extra: dict[str, Any] = {**provenance(), "bag": str(args.bag), "rejected": cal.rejected}
    if truth is not None:
        extra["true_error"] = {
            "translation_m": truth[:3, 3].tolist(),
            "rotation_rad": Rotation.from_matrix(truth[:3, :3]).as_rotvec().tolist(),
            "matrix": truth.tolist(),
        }
    write_outputs(args.out, cal.fit, cal.nominal_base, cal.arms[1], extra)
    print(_report(cal.fit, truth))
    print(f"wrote {args.out / 'calibration.json'} and {args.out / 'calibration.yaml'}")
    return 0
