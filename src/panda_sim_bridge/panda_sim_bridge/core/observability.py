"""Observability of a planned poke sequence: the linearised wrench and contact model at the true grasps (issue 13).

Each poke is executed as a cell would: the probe moves along its approach line until it touches the tool. Its
outcome is what the estimator is given: the tool arm's and the probe arm's wrench (a frictionless point contact,
``force`` N along the tool's inward normal at the hit, about each EE origin in EE axes) and where along the line the
probe stopped (the probe arm's kinematics, which the contact losses compare with the tool). The six grasp parameters
(tool x, z, theta; probe x, z, theta, each in its EE x-z plane) are perturbed one at a time by central differences
on the meshes (ray casts), the Jacobian is whitened by the measurement noise, and the Fisher information ``J^T J``
is summed over the pokes. The normal at a hit is the face normals' mean over ``normal_radius_m`` around it (rim faces
only, weights falling smoothly to zero at the radius): a slide along a curved rim turns it as the geometry does, and
the hit crossing from one facet to the next does not make it jump (a jump would be read as information; with raw
facet normals a probe turned about its own tip, which no tip poke can see, looked observable to 0.8 mm).

``worst_std_m = 1 / sqrt(lambda_min)`` is the linearised standard deviation of the pose pair in its least observable
direction, a rotation counted as the displacement it causes ``lever_m`` from the grasp (what using the tool needs).
Pokes along one direction leave the shift of both objects along it unobserved, pokes within millimetres of each other
on one flank leave the tool's slide along it, pokes all on a round wheel its rotation: each gives a large value.

Written here rather than taken from a library: the model is the simulator's own contact (applied force along the
planned face's normal, the probe stopping where its line meets the tool), and only trimesh's ray casts are needed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from panda_sim_bridge.core.raycast import facing_against, first_hit

Array = NDArray[np.float64]
PARAMETERS = ("tool_x", "tool_z", "tool_theta", "probe_x", "probe_z", "probe_theta")


@dataclass(frozen=True)
class PokeGeometry:
    """One planned poke: both EE poses at contact (world, (4, 4)), the probe's approach (world unit) and contact.

    ``probe_point``: the point of the probe that touches (probe object frame, m): its tip, or a flank point.
    """

    w_T_tool_ee: Array
    w_T_probe_ee: Array
    approach_w: Array
    probe_point: Array


@dataclass(frozen=True)
class NoiseModel:
    """Measurement noise of one poke (standard deviations): wrench per axis (N, N m) and stop depth (m)."""

    force_n: float = 3.0  # the poke's normal force, N
    sigma_force: float = 0.01
    sigma_torque: float = 0.001
    sigma_depth: float = 5e-4
    lever_m: float = 0.1  # a rotation counts as the displacement it causes this far from the grasp
    step_m: float = 5e-4  # central-difference step (rotations: step_m / lever_m)
    normal_radius_m: float = 3e-3  # the contact normal is the mean over this radius (see the module docstring)


@dataclass(frozen=True)
class Observability:
    """Fisher information (6, 6) of the pose pair (units m, rotations times ``lever_m``) and what it says.

    ``worst_std_m``: standard deviation in the least observable direction ``worst_direction`` (unit, over
    ``PARAMETERS``); ``std_m``: each parameter's marginal standard deviation (inf where unobservable);
    ``tool_worst_std_m``: the tool's alone, the probe marginalised (the re-planning criterion: a probe that only
    ever touches with its tip cannot show its rotation about the tip, so ``worst_std_m`` is then inf);
    ``missed``: pokes whose line missed the tool under a perturbation (their outcome is left out).
    """

    information: Array
    worst_std_m: float
    worst_direction: Array
    std_m: Array
    tool_worst_std_m: float
    missed: int

    def summary(self) -> dict[str, object]:
        """JSON-ready: the worst standard deviation (mm), its direction and the per-parameter ones (mm)."""
        return {
            "worst_std_mm": _mm(self.worst_std_m),
            "tool_worst_std_mm": _mm(self.tool_worst_std_m),
            "worst_direction": {p: round(float(v), 3) for p, v in zip(PARAMETERS, self.worst_direction, strict=True)},
            "std_mm": {p: _mm(v) for p, v in zip(PARAMETERS, self.std_m, strict=True)},
            "missed": self.missed,
        }


def _mm(v: float) -> float | None:
    return round(float(v) * 1000.0, 4) if np.isfinite(v) else None


class _SmoothNormals:
    """Rim-face normals averaged over a radius around a point (object frame), kernel ``(1 - d / r)^2``."""

    def __init__(self, mesh: trimesh.Trimesh, radius: float, max_normal_y: float = 0.5) -> None:
        normals = np.asarray(mesh.face_normals, dtype=np.float64)
        rim = np.abs(normals[:, 1]) <= max_normal_y
        self.normals = normals[rim] * np.asarray(mesh.area_faces, dtype=np.float64)[rim, None]
        self.tree = cKDTree(np.asarray(mesh.triangles_center, dtype=np.float64)[rim])
        self.radius = radius
        self.face_normals = normals

    def at(self, point: Array, face: int) -> Array:
        idx = self.tree.query_ball_point(point, self.radius)
        fallback: Array = self.face_normals[face]
        if not idx:
            return fallback
        d = np.linalg.norm(self.tree.data[idx] - point, axis=1)
        n: Array = ((1.0 - d / self.radius) ** 2) @ self.normals[idx]
        norm = float(np.linalg.norm(n))
        return n / norm if norm > 0 else fallback


def _outcome(
    tool: trimesh.Trimesh,
    smooth: _SmoothNormals,
    tool_pose: Array,
    contact_ee: Array,
    poke: PokeGeometry,
    noise: NoiseModel,
    standoff: float,
) -> Array | None:
    """Whitened outcome (13,) of one poke; None when the line misses the tool.

    Inputs: the tool grasp ``tool_pose`` (x, z, theta) and the probe's touching point ``contact_ee`` (probe EE frame).

    The probe enters only through that point: the force is along the tool's normal, so a probe turned about the
    point it touches with changes nothing (``observability`` applies the chain rule to the probe's grasp).
    """
    w_T_tool = poke.w_T_tool_ee @ se2_to_matrix(tool_pose)
    tip_w = poke.w_T_probe_ee[:3, :3] @ contact_ee + poke.w_T_probe_ee[:3, 3]
    a = poke.approach_w
    tool_T_w = np.linalg.inv(w_T_tool)
    origin = tool_T_w[:3, :3] @ (tip_w - standoff * a) + tool_T_w[:3, 3]
    direction = tool_T_w[:3, :3] @ a
    hit = first_hit(tool, origin, direction)
    if hit is None:
        return None
    normal = facing_against(smooth.at(*hit), direction)
    hit_w = w_T_tool[:3, :3] @ hit[0] + w_T_tool[:3, 3]
    depth = float((hit_w - tip_w) @ a)  # how much further than planned the probe travels before it touches
    f_tool_w = -noise.force_n * (w_T_tool[:3, :3] @ normal)
    r_tool = poke.w_T_tool_ee[:3, :3].T @ (hit_w - poke.w_T_tool_ee[:3, 3])
    f_tool = poke.w_T_tool_ee[:3, :3].T @ f_tool_w
    f_probe = -(poke.w_T_probe_ee[:3, :3].T @ f_tool_w)  # the probe's EE moves with it along the line
    s = np.array([noise.sigma_force] * 3 + [noise.sigma_torque] * 3)
    return np.concatenate(
        [f_tool / s[:3], np.cross(r_tool, f_tool) / s[3:], f_probe / s[:3], np.cross(contact_ee, f_probe) / s[3:],
         [depth / noise.sigma_depth]]
    )  # fmt: skip


def _central(f: object, x: Array, steps: Array) -> Array | None:
    """Central-difference Jacobian of ``f`` (vector -> vector or None) at ``x``; None if any evaluation is None."""
    columns = []
    for i, h in enumerate(steps):
        e = np.zeros(len(x))
        e[i] = h
        plus, minus = f(x + e), f(x - e)  # type: ignore[operator]
        if plus is None or minus is None:
            return None
        columns.append((plus - minus) / (2 * h))
    return np.stack(columns, axis=1)


def observability(
    tool: trimesh.Trimesh,
    truths: tuple[Array, Array],
    pokes: list[PokeGeometry],
    noise: NoiseModel | None = None,
    standoff: float = 0.01,
) -> Observability:
    """Fisher information of the pose pair from ``pokes`` at the true grasps ``truths`` ((x, z, theta) each)."""
    noise = noise or NoiseModel()
    tool_pose = np.asarray(truths[0], dtype=np.float64)
    probe_pose = np.asarray(truths[1], dtype=np.float64)
    steps = np.array([noise.step_m, noise.step_m, noise.step_m / noise.lever_m])
    smooth = _SmoothNormals(tool, noise.normal_radius_m)
    info = np.zeros((6, 6))
    missed = 0
    for poke in pokes:
        jac = _poke_jacobian(tool, smooth, tool_pose, probe_pose, poke, noise, standoff, steps)
        if jac is None:
            missed += 1
            continue
        info += jac.T @ jac
    return _summarise(info, missed)


def _poke_jacobian(
    tool: trimesh.Trimesh,
    smooth: _SmoothNormals,
    tool_pose: Array,
    probe_pose: Array,
    poke: PokeGeometry,
    noise: NoiseModel,
    standoff: float,
    steps: Array,
) -> Array | None:
    """Whitened Jacobian (13, 6) of one poke's outcome over ``PARAMETERS`` (rotations times the lever)."""
    point = np.asarray(poke.probe_point, dtype=np.float64)
    ee_T_probe = se2_to_matrix(probe_pose)
    contact = ee_T_probe[:3, :3] @ point + ee_T_probe[:3, 3]
    j_tool = _central(lambda x: _outcome(tool, smooth, x, contact, poke, noise, standoff), tool_pose, steps)
    j_contact = _central(
        lambda x: _outcome(tool, smooth, tool_pose, np.array([x[0], contact[1], x[1]]), poke, noise, standoff),
        contact[[0, 2]],
        steps[:2],
    )
    if j_tool is None or j_contact is None:
        return None
    # chain rule: the touching point moves with the probe's x and z, and as R'(theta) point with its theta
    c, s = np.cos(probe_pose[2]), np.sin(probe_pose[2])
    moved = np.array([[-s, 0.0, c], [0.0, 0.0, 0.0], [-c, 0.0, -s]]) @ point  # d R_y(theta) / d theta @ point
    d_contact = np.array([[1.0, 0.0, moved[0]], [0.0, 1.0, moved[2]]])
    jac: Array = np.concatenate([j_tool, j_contact @ d_contact], axis=1)
    scaled: Array = jac * np.array([1.0, 1.0, 1.0 / noise.lever_m] * 2)
    return scaled


def _summarise(info: Array, missed: int) -> Observability:
    values, vectors = np.linalg.eigh(info)
    tiny = 1e-9 * max(float(values[-1]), 1e-300)
    worst = float(1.0 / np.sqrt(values[0])) if values[0] > tiny else float("inf")
    direction = vectors[:, 0] * np.sign(vectors[np.argmax(np.abs(vectors[:, 0])), 0])
    # marginal standard deviations; a parameter with a share in an unobservable direction has none (inf)
    cov = np.linalg.pinv(info, rcond=1e-9, hermitian=True)
    std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    null = vectors[:, values <= tiny]
    std[np.abs(null).max(axis=1) > 1e-6 if null.size else np.zeros(6, dtype=bool)] = np.inf
    tool_block = info[:3, :3] - info[:3, 3:] @ np.linalg.pinv(info[3:, 3:], rcond=1e-9, hermitian=True) @ info[3:, :3]
    tool_min = float(np.linalg.eigvalsh(tool_block)[0])
    tool_worst = float(1.0 / np.sqrt(tool_min)) if tool_min > tiny else float("inf")
    return Observability(info, worst, direction, std, tool_worst, missed)
