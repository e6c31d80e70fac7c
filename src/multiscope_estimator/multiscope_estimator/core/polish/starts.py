"""Start pairs for the polish built from the pokes themselves, not drawn from the prior.

Where the filter put no particle in the truth's basin, starts drawn from the prior rarely land there either (tuning
seed 1036: 32 prior-wide pairs and 64 competing-answer starts never did; the truth sat at the prior's corner). The
pokes say where to look:

1. **The probe's tip.** The probe touches with its tip (``objects.tip_point``), so each poke's line of action in the
   probe's EE frame (its zeroed wrench, planar: ``tau_y = r_z f_x - r_x f_z``) passes within about the tip's radius
   of it. The probe poses of a grid over its prior that are valid grasps and put the tip on every line are kept, one
   per millimetre cell of the tip. When every poke pushes along one direction of the probe (the cell moves the probe
   along its own approach), the tip is pinned across the lines only and these tips form a strip along them.
2. **The contacts in the tool's EE frame.** Per tip, both arms' kinematics place every poke's contact there.
3. **The tool pose.** Two contacts ``c_i, c_j`` on the tool's outline (its section through the EE x-z plane) at
   outline points ``s_a, s_b`` with ``|s_a - s_b| = |c_i - c_j|`` fix the planar rigid transform. The outline's
   point pairs are sorted by distance once, so the candidates of a tip are one ``searchsorted``; each is kept where
   both normals hold the force within the friction cone, the pose lies in the tool's prior box, every other contact
   is on the surface and in the cone, and it is a valid grasp.

The candidates are scored by those residuals, the best kept per cell of (2 mm, 2 mm, 2 deg), best first. This is a
hypothesise-and-verify search (like RANSAC with every minimal sample of one pair of pokes) written here because no
library fits a planar outline to contact points under friction cones; the geometry comes from trimesh and the SDF.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.grasp import GripperModel, PriorRange, valid_grasps
from multiscope_estimator.core.geometry.lines import line_distance, line_sigma
from multiscope_estimator.core.geometry.objects import ObjectModel, tip_point
from multiscope_estimator.core.geometry.se3 import invert, rot_y_xz, se2_to_matrix, transform_points, wrap_angle
from multiscope_estimator.core.polish.problem import PokeData

Array = NDArray[np.float64]
OUTLINE_SPACING_M = 1e-3  # the tool's outline samples (352 on the wrench; its pair table 124k entries)
PROBE_GRID = (1e-3, np.deg2rad(1.5))  # the probe prior's grid: position step (m), angle step (rad)
PAIR_TOLERANCE_M = 1e-3  # |s_a - s_b| against |c_i - c_j|: the outline's spacing
SIGMA_SURFACE_M = 1.5e-3  # a contact's SDF tolerance (the tip point stands for a 1 mm rounded tip)
SIGMA_CONE = 0.1  # a friction-cone violation's tolerance (share of the force)
CONE_SLACK = 1.2  # the cone's half-angle is atan(slack * mu): the candidates must not miss the truth
TIP_RADIUS_M = 1e-3  # the tip point stands for the contact on a rounded tip: the line may miss it by this
NMS_CELL = (2e-3, 2e-3, np.deg2rad(2.0))  # one candidate per cell of the tool pose (m, m, rad)
# tips per batch of ``ContactStarts._tool_poses``: about 1.6k outline pairs per tip before the cone test, so a chunk's
# temporaries stay under about 100 MB. One tip at a time cost 1.4 ms each in NumPy's per-call overhead, and under
# wrench noise the widened lines keep 800+ tips: 1.2 s of a 2 s update
TIP_CHUNK = 128


def outline_xz(model: ObjectModel, spacing: float = OUTLINE_SPACING_M) -> tuple[Array, Array]:
    """The section of ``model`` through its x-z plane: points (M, 2) every ``spacing`` m and outward normals (M, 2)."""
    segments = trimesh.intersections.mesh_plane(  # type: ignore[no-untyped-call]
        model.mesh, plane_normal=[0.0, 1.0, 0.0], plane_origin=[0.0] * 3
    )
    pts = []
    for a, b in segments:
        m = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing)))
        u = (np.arange(m) + 0.5) / m
        pts.append(a + u[:, None] * (b - a))
    points = np.concatenate(pts) if pts else np.zeros((0, 3))
    points[:, 1] = 0.0
    normals = model.sdf.gradient(points)
    return points[:, [0, 2]], normals[:, [0, 2]] / np.maximum(np.linalg.norm(normals[:, [0, 2]], axis=1)[:, None], 1e-9)


def _ee_apply(rot: Array, vectors: Array) -> Array:
    """Vectors (n, ..., 2) turned by the x-z blocks ``rot`` (n, 2, 2) of ``se3.rot_y`` (``se3.rot_y_xz``)."""
    rot = rot.reshape(len(rot), *([1] * (vectors.ndim - 2)), 2, 2)
    return np.asarray(np.einsum("...ij,...j->...i", rot, vectors), dtype=np.float64)


def _ee_rotate(theta: Array, vectors: Array) -> Array:
    """Object-frame (x, z) vectors (n, ..., 2) to EE axes by ``se3.rot_y(theta)`` (n,), as ``se3.se2_to_matrix``."""
    return _ee_apply(rot_y_xz(theta), vectors)


class ContactStarts:
    """Builds the start pairs (tool x, z, theta, probe x, z, theta) of ``refine_pair``'s ``draw_contact``.

    The outline, its pair table and the probe's valid grid poses are computed once per estimator (0.1-0.3 s).
    """

    def __init__(
        self,
        tool: ObjectModel,
        probe: ObjectModel,
        gripper: GripperModel,
        prior_tool: PriorRange,
        prior_probe: PriorRange,
    ) -> None:
        self.tool, self.prior_tool, self.gripper = tool, prior_tool, gripper
        self.points, self.normals = outline_xz(tool)
        i, j = np.triu_indices(len(self.points), 1)
        dist = np.linalg.norm(self.points[j] - self.points[i], axis=1)
        order = np.argsort(np.concatenate([dist, dist]), kind="stable")
        self.pair_dist = np.concatenate([dist, dist])[order]
        self.pair_a, self.pair_b = np.concatenate([i, j])[order], np.concatenate([j, i])[order]
        step, step_theta = PROBE_GRID
        axes = [
            c + np.arange(-h, h + 1e-12, s)
            for c, h, s in zip(prior_probe.centre, prior_probe.half_widths, (step, step, step_theta), strict=True)
        ]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        grid = grid[valid_grasps(probe, grid, gripper)]
        self.probe_poses = grid
        tip = tip_point(probe.mesh)
        self.tip_ee = transform_points(se2_to_matrix(grid), tip[None])[:, 0]  # (n, 3) the tip in the probe EE

    def tips(
        self, pokes: Sequence[PokeData], probe_ref: Array, line_rel: float, sigma_line_m: float
    ) -> NDArray[np.intp]:
        """Rows of ``probe_poses`` whose tip is on every poke's probe line, one per mm of tip, nearest ``probe_ref``."""
        tips = self.tip_ee
        ok = np.ones(len(tips), dtype=bool)
        for poke in pokes:
            w = poke.wrench_ee[1]
            ok &= line_distance(tips, w) <= TIP_RADIUS_M + 2.0 * line_sigma(w, tips, sigma_line_m, line_rel)
        rows = np.flatnonzero(ok)
        turn = np.abs(wrap_angle(self.probe_poses[rows, 2] - probe_ref[2]))
        rows = rows[np.argsort(turn, kind="stable")]
        cells = np.floor(tips[rows][:, [0, 2]] / PROBE_GRID[0]).astype(np.int64)
        _, first = np.unique(cells, axis=0, return_index=True)
        return rows[np.sort(first)]

    def __call__(
        self, pokes: Sequence[PokeData], probe_ref: Array, line_rel: float, sigma_line_m: float, mu: float
    ) -> Array:
        """Start pairs (m, 6), the best-explaining first, one per cell of ``NMS_CELL`` (m may be 0)."""
        if len(pokes) < 2:
            return np.zeros((0, 6))
        cone_cos = float(np.cos(np.arctan(CONE_SLACK * mu)))
        rows = self.tips(pokes, probe_ref, line_rel, sigma_line_m)
        if len(rows) == 0:  # no tip on every line: a flank contact, or a probe outside its prior
            return np.zeros((0, 6))
        rel = np.stack([invert(p.w_T_ee[0]) @ p.w_T_ee[1] for p in pokes])  # (k, 4, 4) tool EE from probe EE
        contacts = transform_points(rel[None], self.tip_ee[rows][:, None, None])[:, :, 0]  # (n, k, 3) tool EE
        force = np.stack([p.wrench_ee[0][[0, 2]] for p in pokes])
        force /= np.maximum(np.linalg.norm(force, axis=1, keepdims=True), 1e-9)  # on the tool, EE (x, z)
        spread = np.linalg.norm(contacts[:, :, None, [0, 2]] - contacts[:, None, :, [0, 2]], axis=-1).mean(axis=0)
        i0, j0 = np.unravel_index(int(np.argmax(spread)), spread.shape)
        pose, score, owner = self._tool_poses(contacts, force, int(i0), int(j0), cone_cos)
        owner = rows[owner]
        valid = valid_grasps(self.tool, pose, self.gripper) if len(pose) else np.zeros(0, dtype=bool)
        pose, score, owner = pose[valid], score[valid], owner[valid]
        order = np.argsort(score, kind="stable")
        _, first = np.unique(np.floor(pose[order] / np.array(NMS_CELL)).astype(np.int64), axis=0, return_index=True)
        keep = order[np.sort(first)]
        return np.hstack([pose[keep], self.probe_poses[owner[keep]]])

    def _tool_poses(
        self, contacts: Array, force: Array, i: int, j: int, cone_cos: float
    ) -> tuple[Array, Array, NDArray[np.intp]]:
        """Tool poses (m, 3) putting each tip's ``contacts`` (n, k, 3, tool EE) on the outline, scores, tips (m,).

        ``force`` (k, 2): the unit force on the tool per poke (EE x, z); ``cone_cos``: the cosine of the cone's
        half-angle; ``i``, ``j``: the pokes whose contacts fix the transform. The tips are worked in chunks of
        ``TIP_CHUNK``, every candidate of a chunk in one pass, in the order of a loop over tips and pairs.
        """
        parts = [self._chunk_poses(contacts, s, force, i, j, cone_cos) for s in range(0, len(contacts), TIP_CHUNK)]
        if not parts:
            return np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=np.intp)
        poses, scores, owners = zip(*parts, strict=True)
        return np.concatenate(poses), np.concatenate(scores), np.concatenate(owners)

    def _chunk_poses(
        self, contacts: Array, first: int, force: Array, i: int, j: int, cone_cos: float
    ) -> tuple[Array, Array, NDArray[np.intp]]:
        """``_tool_poses`` of the chunk of tips from row ``first``: poses, scores and the tip (row) of each."""
        c2 = contacts[first : first + TIP_CHUNK, :, [0, 2]]  # (n, k, 2)
        v = c2[:, j] - c2[:, i]  # (n, 2)
        d = np.linalg.norm(v, axis=1)
        lo = np.searchsorted(self.pair_dist, d - PAIR_TOLERANCE_M)
        hi = np.searchsorted(self.pair_dist, d + PAIR_TOLERANCE_M)
        counts = hi - lo
        owner = np.repeat(np.arange(len(c2)), counts)  # the outline pairs of every tip, one after the other
        pair = lo[owner] + np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
        a, b = self.pair_a[pair], self.pair_b[pair]
        w = self.points[b] - self.points[a]
        # R_y(theta) turns an (x, z) vector's angle atan2(z, x) by -theta
        theta = wrap_angle(np.arctan2(w[:, 1], w[:, 0]) - np.arctan2(v[:, 1], v[:, 0])[owner])
        rot = rot_y_xz(theta)  # once for the cone test's normals and the survivors' translation
        cone = (-(_ee_apply(rot, self.normals[a]) @ force[i]) >= cone_cos) & (
            -(_ee_apply(rot, self.normals[b]) @ force[j]) >= cone_cos
        )
        owner, a, theta, rot = owner[cone], a[cone], theta[cone], rot[cone]
        t = c2[owner, i] - _ee_apply(rot, self.points[a])
        pose = np.column_stack([t, theta])
        inside = self.prior_tool.contains(pose)
        pose, owner = pose[inside], owner[inside] + first
        if len(pose) == 0:
            return np.zeros((0, 3)), np.zeros(0), owner
        q = transform_points(invert(se2_to_matrix(pose)), contacts[owner])  # (m, k, 3) in the tool's frame
        sdf = self.tool.sdf(q)
        normal = _ee_rotate(pose[:, 2], self.tool.sdf.gradient(q)[..., [0, 2]])
        violation = np.maximum(0.0, cone_cos - np.einsum("mkc,kc->mk", -normal, force))
        score = np.sum(np.square(sdf / SIGMA_SURFACE_M) + np.square(violation / SIGMA_CONE), axis=1)
        good = (np.abs(sdf).max(axis=1) < 3 * SIGMA_SURFACE_M) & (violation.max(axis=1) < 2 * SIGMA_CONE)
        return pose[good], score[good], owner[good]
