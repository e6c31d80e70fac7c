"""``multiscope calibrate --sim``: EE-to-EE ICP calibration of the probe arm's base on a simulated coupled motion."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from multiscope_bringup.verbs.args import float_list


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the calibrate verb's arguments."""
    parser.add_argument("--sim", action="store_true", help="simulate the coupled motion (bag input: not yet)")
    parser.add_argument(
        "--base-error",
        type=float_list(4, "X,Y,Z,YAW_DEG (m, m, m, deg)"),
        default=(0.008, -0.006, 0.004, 0.5),
        help="true error of arm 2's base, X,Y,Z (m), YAW (deg); default 0.008,-0.006,0.004,0.5",
    )
    parser.add_argument("--samples", type=int, default=60, help="coupled-motion samples (default 60)")
    parser.add_argument("--encoder-noise", type=float, default=0.0, help="joint encoder noise sigma, rad")
    parser.add_argument("--link-error", type=float, default=0.0, help="URDF joint-origin error bound, m")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    parser.add_argument("--out", type=Path, default=Path("runs/calibration"), help="new output directory")


def run(args: argparse.Namespace) -> int:
    """Simulate, calibrate, write ``calibration.json`` and ``calibration.yaml``."""
    import numpy as np  # noqa: PLC0415

    from multiscope_calibration.core.icp import CalibrationError  # noqa: PLC0415
    from multiscope_calibration.core.session import calibrate, write_outputs  # noqa: PLC0415
    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415
    from multiscope_estimator.core.kinematics import ArmKinematics  # noqa: PLC0415
    from panda_sim_bridge.core.coupled import perturbed_urdf, simulate_coupled_motion  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import ee_frame, prefixed_urdf  # noqa: PLC0415

    if not args.sim:
        print(
            "multiscope calibrate: error: only --sim is available in this version (bag input comes later)",
            file=sys.stderr,
        )
        return 3
    if args.out.exists():
        print(f"multiscope calibrate: error: output directory {args.out} exists", file=sys.stderr)
        return 2
    if args.samples < 1 or args.encoder_noise < 0 or args.link_error < 0:
        print("multiscope calibrate: error: --samples must be >= 1, noise and link error >= 0", file=sys.stderr)
        return 2
    rng = np.random.default_rng(args.seed)
    x, y, z, yaw_deg = args.base_error
    motion = simulate_coupled_motion(args.samples, (x, y, z, float(np.deg2rad(yaw_deg))), rng, args.encoder_noise)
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
        "encoder_noise_rad": args.encoder_noise,
        "link_error_m": args.link_error,
        "true_error": {"translation_m": [x, y, z], "yaw_rad": float(np.deg2rad(yaw_deg)), "matrix": truth.tolist()},
    }
    write_outputs(args.out, fit, motion.world_T_base2_nominal, "panda_2", extra)
    t_err = float(np.linalg.norm(fit.translation - truth[:3, 3]))
    r_err = float(np.rad2deg(np.linalg.norm(fit.correction[:3, :3] @ truth[:3, :3].T - np.eye(3))))
    print(
        f"samples {fit.samples}  rms before {fit.rms_before_m * 1e3:.2f} mm  after {fit.rms_after_m * 1e3:.3f} mm  "
        f"correction error {t_err * 1e3:.4f} mm / {r_err:.4f} deg"
    )
    print(f"wrote {args.out / 'calibration.json'} and {args.out / 'calibration.yaml'}")
    return 0
