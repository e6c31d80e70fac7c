"""Analytic pokes for tests, demos and benchmarks without a physics engine.

A poke presses the probe's tip along the tool's inward surface normal with a given force at a tool surface point.
Statics only: the wrench of a point force ``F`` at ``r`` about the EE origin is ``[F; r x F]`` in EE axes. The
ground-truth in-hand poses place the objects; the estimator never sees them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import (
    from_rotation_translation,
    invert,
    rot_y,
    se2_to_matrix,
    transform_points,
)
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.sensing.poke import Poke

Array = NDArray[np.float64]

W_T_EE_TOOL = from_rotation_translation(np.eye(3), np.array([0.45, 0.0, 0.35]))
"""Default world pose of the tool arm's EE during pokes (m)."""


def frame_with_z(z_axis: Array, rng: np.random.Generator) -> Array:
    """A rotation matrix whose third column is ``z_axis`` (unit), with a random roll about it."""
    z = z_axis / np.linalg.norm(z_axis)
    a = rng.normal(size=3)
    x = a - (a @ z) * z
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def in_plane_angle(normal_out: Array) -> Array:
    """The turn about y (...,), rad, of a probe held in the tool's plane pushing along inward normals.

    ``normal_out`` (..., 3): outward normals. The probe's y is along the tool's, as the simulated cell and
    ``make_poke(tilt=0)`` hold it.
    """
    inward = -np.asarray(normal_out, dtype=np.float64)
    return np.asarray(np.arctan2(inward[..., 0], inward[..., 2]), dtype=np.float64)


def probe_depth(tool: ObjectModel, probe: ObjectModel, tool_T_probe: Array, stride: int = 1) -> Array:
    """How deep the probe's body is in the tool (...,), m (<= 0: out of it), placed by ``tool_T_probe`` (..., 4, 4).

    The deepest of its surface samples (every ``stride``-th) by the tool's SDF. A poke whose probe is in the tool
    elsewhere than at the touch cannot be made (its body would pass through the tool, in a slot narrower than the
    probe or across the jaw in front of the point): the truth explains it badly, and the polish then searches the
    whole prior for an explanation.
    """
    return -np.asarray(tool.sdf(transform_points(tool_T_probe, probe.surface_points[::stride])).min(axis=-1))


def probe_clear(
    tool: ObjectModel,
    probe: ObjectModel,
    points_obj: Array,
    normal_out_obj: Array,
    probe_tip_obj: Array,
    tolerance_m: float = 3e-4,
    stride: int = 8,
) -> NDArray[np.bool_]:
    """Whether the probe can touch each of ``points_obj`` (n, 3) without passing through the tool, (n,).

    The probe is held in the plane with its tip's end at the point and its axis along the inward normal; it is clear
    where its ``probe_depth`` (every ``stride``-th sample) is at most ``tolerance_m``.
    """
    rot = rot_y(in_plane_angle(normal_out_obj))
    tip = rot @ np.asarray(probe_tip_obj, dtype=np.float64)
    tool_T_probe = from_rotation_translation(rot, np.asarray(points_obj, dtype=np.float64) - tip)
    return np.asarray(probe_depth(tool, probe, tool_T_probe, stride) <= tolerance_m)


def poke_points(
    tool: ObjectModel,
    n: int,
    rng: np.random.Generator,
    min_z: float = 0.01,
    diverse: bool = True,
    probe: tuple[ObjectModel, Array] | None = None,
) -> tuple[Array, Array]:
    """``n`` tool surface points (object frame) on side faces clear of the gripper, and their outward normals.

    With ``diverse`` the normals are spread by farthest-point sampling on the unit sphere from a random start, as the
    paper picks actions that are "advantageous" (a poke along a direction already poked adds little information:
    a shift of both objects along the line of action leaves every wrench unchanged). With ``probe`` (its model and
    tip), only points it can touch held in the plane (``probe_clear``), among 400 drawn.
    """
    outward = -tool.surface_normals
    ok = np.flatnonzero((np.abs(outward[:, 1]) < 0.3) & (tool.surface_points[:, 2] > min_z))
    if probe is not None:
        ok = rng.choice(ok, size=min(len(ok), 400), replace=False)
        ok = ok[probe_clear(tool, probe[0], tool.surface_points[ok], outward[ok], probe[1])]
    if len(ok) < n:
        which = "side points a probe can touch" if probe is not None else "side points"
        raise ValueError(f"{n} poke points asked of a tool with {len(ok)} {which}")
    if not diverse:
        idx = rng.choice(ok, size=n, replace=False)
        return tool.surface_points[idx], outward[idx]
    pool = rng.choice(ok, size=min(len(ok), 400), replace=False)
    chosen = [int(pool[0])]
    for _ in range(n - 1):
        cos = outward[pool] @ outward[chosen].T  # (pool, chosen)
        chosen.append(int(pool[np.argmin(cos.max(axis=1))]))
    idx = np.array(chosen)
    return tool.surface_points[idx], outward[idx]


def make_poke(
    point_obj: Array,
    normal_out_obj: Array,
    tool_pose: Array,
    probe_pose: Array,
    probe_tip_obj: Array,
    rng: np.random.Generator,
    force: float = 3.0,
    w_T_ee_tool: Array = W_T_EE_TOOL,
    sigma: tuple[float, float] = (0.01, 0.001),
    tilt: float | None = None,
    tip_radius: float = 1e-3,
) -> Poke:
    """The exact zeroed wrenches of both arms for the probe tip pressing ``force`` N into the tool at ``point_obj``.

    ``tilt`` None: the probe's axis along the push, with a random roll about it. A turn (rad): the probe in the tool
    arm's plane (its y along the tool EE's y), touching with the point of its rounded tip (radius ``tip_radius``,
    its end at ``probe_tip_obj``) whose outward normal is turned by ``tilt`` from its axis about y.
    """
    ee_T_tool = se2_to_matrix(tool_pose)
    ee_T_probe = se2_to_matrix(probe_pose)
    w_T_tool = w_T_ee_tool @ ee_T_tool
    contact_w = w_T_tool[:3, :3] @ point_obj + w_T_tool[:3, 3]
    normal_w = w_T_tool[:3, :3] @ normal_out_obj
    touch = np.asarray(probe_tip_obj, dtype=np.float64)
    if tilt is None:
        rot_probe_obj = frame_with_z(-normal_w, rng)  # probe axis pushes into the tool
    else:  # in the plane: rot_y(beta - tilt) turns the touch's outward normal onto the inward one, angle beta
        rot_probe_obj = w_T_ee_tool[:3, :3] @ rot_y(in_plane_angle(w_T_ee_tool[:3, :3].T @ normal_w) - tilt)
        touch = touch + tip_radius * (rot_y(tilt)[:, 2] - np.array([0.0, 0.0, 1.0]))  # from the end to the turned point
    w_T_probe = from_rotation_translation(rot_probe_obj, contact_w - rot_probe_obj @ touch)
    w_T_ee_probe = w_T_probe @ np.linalg.inv(ee_T_probe)
    f_tool_w = -force * normal_w
    wrenches = []
    for w_T_ee, f_w in ((w_T_ee_tool, f_tool_w), (w_T_ee_probe, -f_tool_w)):
        r_ee = np.linalg.solve(w_T_ee, np.append(contact_w, 1.0))[:3]
        f_ee = w_T_ee[:3, :3].T @ f_w
        wrenches.append(np.concatenate([f_ee, np.cross(r_ee, f_ee)]))
    cov = np.diag(np.repeat(np.square(sigma), 3))
    return Poke(
        w_T_ee=np.stack([w_T_ee_tool, w_T_ee_probe]),
        wrench_ee=np.stack(wrenches),
        wrench_cov=np.stack([cov, cov]),
    )


def feasible_pokes(
    tool: ObjectModel, probe: ObjectModel, n: int, rng: np.random.Generator, tool_truth: Array, probe_truth: Array
) -> list[Poke]:
    """``n`` analytic pokes at the true poses whose probe does not pass through the tool elsewhere.

    ``make_poke`` places the probe along the contact normal without a collision check, so a poke near a concave
    corner can put the probe's body inside the tool (3 mm deep for two of the first five of seed 0 on the wrench): no
    cell can make such a poke, and its data are inconsistent with any pose. Those are skipped (deeper than 0.5 mm).
    Raises ``ValueError`` where fewer than ``n`` of ``4 n`` candidates are feasible.
    """
    pts, nrm = poke_points(tool, 4 * n, rng)
    out = []
    for k in range(len(pts)):
        poke = make_poke(pts[k], nrm[k], tool_truth, probe_truth, PROBE_TIP_OBJ, rng)
        w_T_tool = poke.w_T_ee[0] @ se2_to_matrix(tool_truth)
        w_T_probe = poke.w_T_ee[1] @ se2_to_matrix(probe_truth)
        if probe_depth(tool, probe, invert(w_T_tool) @ w_T_probe) < 5e-4:
            out.append(poke)
        if len(out) == n:
            return out
    raise ValueError("too few feasible analytic pokes")


def offset_wrenches(pokes: Sequence[Poke], share: float, rng: np.random.Generator) -> list[Poke]:
    """``pokes`` with the paper's Sec. V-C per-poke offset: each axis of F off by N(0, (share |F|)^2), of T by |T|."""
    out = []
    for poke in pokes:
        norms = [np.linalg.norm(poke.wrench_ee[:, part], axis=1) for part in (slice(0, 3), slice(3, 6))]
        size = np.repeat(np.stack(norms, axis=1), 3, axis=1)  # (2, 6): |F| thrice, |T| thrice per arm
        out.append(dataclasses.replace(poke, wrench_ee=poke.wrench_ee + share * size * rng.normal(size=(2, 6))))
    return out
