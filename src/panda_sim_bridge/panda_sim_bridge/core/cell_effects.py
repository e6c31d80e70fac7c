"""The per-run state of a ``cell`` simulation's deviations (``fidelity``), kept apart from the physics in ``sim.py``.

Every draw a deviation needs (friction coefficient, wrench offsets, mesh offsets, slips, noise) comes from its own
generator, so an ``ideal`` run draws exactly what it always did.
"""

from __future__ import annotations

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from panda_sim_bridge.core.config import ArmConfig
from panda_sim_bridge.core.coupled import base_matrix
from panda_sim_bridge.core.fidelity import BaseResidual, Fidelity
from panda_sim_bridge.core.wrench_model import FrankaWrench

Array = NDArray[np.float64]


def offset_surface(mesh: trimesh.Trimesh, offset_m: float) -> trimesh.Trimesh:
    """``mesh`` with every vertex moved ``offset_m`` along its (area-weighted) normal.

    A face moves by the offset where its vertices' normals are its own (a smooth or finely meshed surface), by
    less at a sharp edge or corner, whose vertex normals average the faces' (a box's face moves 1/sqrt(3) of it).
    """
    out = mesh.copy()
    out.vertices = np.asarray(mesh.vertices) + offset_m * np.asarray(mesh.vertex_normals)
    return out


class GraspSpring:
    """One object's compliant grasp: its deflection (EE frame, about the EE origin) under the contact load.

    Quasi-static spring (``stiffness_n_per_m``, ``stiffness_nm_per_rad``) with a first-order lag (the damper).
    """

    def __init__(self, k_trans: float, k_rot: float, time_constant_s: float) -> None:
        self.k_trans, self.k_rot, self.tau = k_trans, k_rot, time_constant_s
        self.state = np.zeros(6)  # (translation m, rotation vector rad), EE frame

    def step(self, wrench_on_object_ee: Array, dt_s: float) -> Array:
        """Advance by ``dt_s`` under ``wrench_on_object_ee`` (6,) [N; N m at the EE origin]; the (4, 4) deflection."""
        target = np.r_[wrench_on_object_ee[:3] / self.k_trans, wrench_on_object_ee[3:] / self.k_rot]
        self.state = self.state + min(1.0, dt_s / max(self.tau, 1e-9)) * (target - self.state)
        out = np.eye(4)
        out[:3, :3] = Rotation.from_rotvec(self.state[3:]).as_matrix()
        out[:3, 3] = self.state[:3]
        return out


class CellEffects:
    """What ``PandaSim`` needs of the fidelity for one run: per-arm wrench models, grasp springs, mu, meshes."""

    def __init__(self, fidelity: Fidelity, rng: np.random.Generator, control_rate: int) -> None:
        self.fidelity = fidelity
        self.rng = rng
        self.dt_s = 1.0 / control_rate
        f = fidelity
        self.mu = float(rng.uniform(*f.friction.mu)) if f.friction.enabled else 0.0
        self.wrench = [FrankaWrench(f.wrench_sensing, rng) for _ in range(2)] if f.wrench_sensing.enabled else None
        g = f.grasp
        self.springs = (
            [GraspSpring(g.stiffness_n_per_m, g.stiffness_nm_per_rad, g.time_constant_s) for _ in range(2)]
            if g.enabled
            else None
        )
        m = f.mesh_tolerance
        self.mesh_offsets_m = (
            [float(rng.uniform(-m.offset_max_m, m.offset_max_m)) for _ in range(2)] if m.enabled else [0.0, 0.0]
        )
        self.slips: list[tuple[int, int, Array]] = []  # (poke index, object, (dx, dz, dtheta) added)
        # the contact force follows the tool and ramps (friction) or the tool moves under it (grasp): per step
        self.moving_contact = f.friction.enabled or g.enabled

    def meshes(self, meshes: list[trimesh.Trimesh]) -> list[trimesh.Trimesh]:
        """The objects as made (``MeshTolerance``): each offset by its draw; the given meshes where it is off."""
        return [offset_surface(mesh, o) if o else mesh for mesh, o in zip(meshes, self.mesh_offsets_m, strict=True)]

    def joints(self, q: Array) -> Array:
        """Measured joint positions (``Encoders``)."""
        e = self.fidelity.encoders
        return q + self.rng.normal(0.0, e.sigma_rad, q.shape) if e.enabled else q

    def slip(self, poke: int, in_hand: list[Array]) -> list[Array]:
        """The in-hand poses after poke ``poke`` (the ``slip`` fault: each object may slip, up to its maximum)."""
        g = self.fidelity.grasp
        out = [p.copy() for p in in_hand]
        if g.slip_probability <= 0:
            return out
        for i in range(2):
            if self.rng.uniform() < g.slip_probability:
                step = np.r_[self.rng.uniform(-g.slip_max_m, g.slip_max_m, 2), self.rng.uniform(-1, 1) * g.slip_max_rad]
                out[i] = out[i] + step
                self.slips.append((poke, i, step))
        return out


def base_residual_transform(residual: BaseResidual, rng: np.random.Generator) -> Array:
    """(4, 4) world-frame error of a base, drawn: ``translation_m`` and ``rotation_rad`` in random directions.

    The translation's direction and the rotation's axis are uniform on the sphere; the identity where the residual is
    off (nothing drawn).
    """
    out = np.eye(4)
    if not residual.enabled:
        return out
    t_dir, r_axis = rng.normal(size=3), rng.normal(size=3)
    out[:3, 3] = residual.translation_m * t_dir / np.linalg.norm(t_dir)
    out[:3, :3] = Rotation.from_rotvec(residual.rotation_rad * r_axis / np.linalg.norm(r_axis)).as_matrix()
    return out


def arm_as_it_stands(told: ArmConfig, residual: BaseResidual, rng: np.random.Generator) -> ArmConfig:
    """The arm whose base the estimator is told is ``told``, as it truly stands: the residual drawn and composed.

    ``told`` itself (nothing drawn) where the residual is off.
    """
    if not residual.enabled:
        return told
    error, told_base = base_residual_transform(residual, rng), base_matrix(told)
    true = np.eye(4)  # the error's rotation about the base itself (not the world origin a metre away)
    true[:3, :3] = error[:3, :3] @ told_base[:3, :3]
    true[:3, 3] = told_base[:3, 3] + error[:3, 3]
    roll, pitch, yaw = Rotation.from_matrix(true[:3, :3]).as_euler("xyz")
    xyz = (float(true[0, 3]), float(true[1, 3]), float(true[2, 3]))
    return ArmConfig(told.name, xyz, float(yaw), told.home, (float(roll), float(pitch)))
