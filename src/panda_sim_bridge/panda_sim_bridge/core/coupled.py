"""Coupled motion for calibration: both EEs rigidly attached and moved together through the workspace.

Kinematic only (the joint states are the data): arm 1's EE visits random poses; arm 2, at its *true* base pose
(the nominal one composed with ``base_error``), follows through the attachment by IK. The recorded joint states get
encoder noise; the URDF given to the calibration may carry link-length errors (``perturbed_urdf``), so the data
look like the paper's real cell (1-1.5 cm RMS between the arms before calibration).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import NDArray
from pybullet_utils import bullet_client
from scipy.spatial.transform import Rotation

from multiscope_estimator.core.geometry.se3 import xyz_yaw_matrix
from panda_sim_bridge.core.config import ArmConfig, SimConfig
from panda_sim_bridge.core.ik import solve_ik
from panda_sim_bridge.core.kinematics import pose_matrix
from panda_sim_bridge.core.urdf import PANDA_URDF

Array = NDArray[np.float64]
# arm 2's EE faces arm 1's: rotated pi about x, 2 cm apart along arm 1's EE z (the attachment's thickness)
EE1_T_EE2 = np.array([[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, -1.0, 0.02], [0, 0, 0, 1.0]])


@dataclass(frozen=True)
class CoupledMotion:
    """Joint positions of both arms (N, 7) per sample, the true and nominal base of arm 2 (4, 4) and the attachment."""

    q1: Array
    q2: Array
    world_T_base1: Array
    world_T_base2_nominal: Array
    world_T_base2_true: Array
    ee1_T_ee2: Array


def error_transform(base_error: tuple[float, float, float, float]) -> Array:
    """(4, 4) world-frame error: translation (dx, dy, dz) m and yaw (rad) about the world z."""
    return xyz_yaw_matrix(base_error)


def base_matrix(arm: ArmConfig) -> Array:
    """(4, 4) world pose of an arm's base from its configuration."""
    out = xyz_yaw_matrix([*arm.base_xyz, arm.base_yaw])
    if any(arm.base_roll_pitch):
        out[:3, :3] = Rotation.from_euler("xyz", [*arm.base_roll_pitch, arm.base_yaw]).as_matrix()
    return out


def simulate_coupled_motion(
    n_samples: int,
    base_error: tuple[float, float, float, float],
    rng: np.random.Generator,
    encoder_noise: float = 0.0,
    arms: tuple[ArmConfig, ArmConfig] | None = None,
    max_tries: int = 2000,
) -> CoupledMotion:
    """Sample ``n_samples`` reachable coupled configurations (capped tries); noise is added to the joint readings."""
    arms = arms or SimConfig().arms
    base1, base2_nom = base_matrix(arms[0]), base_matrix(arms[1])
    base2_true = error_transform(base_error) @ base2_nom
    client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
    try:
        bodies = []
        for base in (base1, base2_true):
            quat = Rotation.from_matrix(base[:3, :3]).as_quat().tolist()
            bodies.append(int(client.loadURDF(str(PANDA_URDF), base[:3, 3].tolist(), quat, useFixedBase=True)))
        centre = (base1[:3, 3] + base2_nom[:3, 3]) / 2 + np.array([0.0, 0.0, 0.45])
        toward2 = base2_nom[:3, 3] - base1[:3, 3]
        toward2 /= np.linalg.norm(toward2)
        q1s: list[Array] = []
        q2s: list[Array] = []
        for _ in range(max_tries):
            if len(q1s) == n_samples:
                break
            # arm 1's EE z points toward arm 2 (rotated by up to 30 deg), position in a 20 cm box at mid-table
            z_axis = toward2
            x_axis = np.cross([0.0, 0.0, 1.0], z_axis)
            x_axis /= np.linalg.norm(x_axis)
            nominal = np.stack([x_axis, np.cross(z_axis, x_axis), z_axis], axis=1)
            tilt = Rotation.from_rotvec(rng.uniform(-1, 1, 3) * np.deg2rad(30.0)).as_matrix()
            w_T_ee1 = np.eye(4)
            w_T_ee1[:3, :3] = tilt @ nominal
            w_T_ee1[:3, 3] = centre - 0.01 * toward2 + rng.uniform(-0.1, 0.1, 3)
            q1, e1 = solve_ik(client, bodies[0], w_T_ee1, arms[0].home)
            if e1 > 1e-5:
                continue
            st = client.getLinkState(bodies[0], 11, computeForwardKinematics=True)
            q2, e2 = solve_ik(client, bodies[1], pose_matrix(st[4], st[5]) @ EE1_T_EE2, arms[1].home)
            if e2 > 1e-5:
                continue
            q1s.append(q1)
            q2s.append(q2)
        if len(q1s) < n_samples:
            raise RuntimeError(f"only {len(q1s)} of {n_samples} coupled configurations reachable in {max_tries} tries")
    finally:
        client.disconnect()
    q1a, q2a = np.array(q1s), np.array(q2s)
    if encoder_noise > 0:
        q1a = q1a + rng.normal(0.0, encoder_noise, q1a.shape)
        q2a = q2a + rng.normal(0.0, encoder_noise, q2a.shape)
    return CoupledMotion(q1a, q2a, base1, base2_nom, base2_true, EE1_T_EE2)


def perturbed_urdf(text: str, link_error: float, rng: np.random.Generator) -> str:
    """The URDF with every joint origin's ``xyz`` perturbed by up to ``link_error`` (m) per component."""

    def jitter(match: re.Match[str]) -> str:
        values = [float(v) for v in match.group(2).split()]
        values = [v + float(rng.uniform(-link_error, link_error)) if abs(v) > 0 else v for v in values]
        return f'{match.group(1)}xyz="{" ".join(f"{v:.6f}" for v in values)}"'

    out: list[str] = []
    in_joint = False
    for line in text.splitlines():
        if "<joint" in line:
            in_joint = True
        if "</joint>" in line:
            in_joint = False
        in_origin = in_joint and "<origin" in line
        out.append(re.sub(r'(<origin[^>]*?)xyz="([^"]*)"', jitter, line) if in_origin else line)
    return "\n".join(out)
