"""Parallel-jaw grasp model: gripper points, grasp validity, and the prior over in-hand SE(2) poses.

The in-hand pose is ``(x, z, theta)`` in the EE x-z plane (``se3.se2_to_matrix``), y being the finger-closing axis.
A grasp is valid when
- the object holds material between the finger pads: the SDF at every gripper point (the pad centre, and points
  ``pad_half_extent`` from it along x and z, all at y = 0) is at most ``contact_tolerance`` (the reference's "surface
  within 1 mm of the gripper centre" for the centre point), and
- the object does not pass through the palm: the SDF at the palm points (the plane ``palm_z`` below the pads, over
  the hand's width) is non-negative.
Fingers close along y onto objects of constant thickness, so they cannot penetrate them by construction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.common.errors import GraspError
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import invert, se2_to_matrix, transform_points, wrap_angle

Array = NDArray[np.float64]


@dataclass(frozen=True)
class GripperModel:
    """Franka Hand geometry in the EE (grasp target) frame, m.

    Attributes:
        contact_tolerance: largest SDF at the gripper points for a valid grasp, m.
        pad_half_extent: offset of the outer gripper points from the pad centre along x and z, m.
        palm_z: z of the palm plane in the EE frame, m (the Franka Hand's palm is about 4.5 cm below the pads).
        palm_half_width: half width of the palm along x, m.

    """

    contact_tolerance: float = 1e-3
    pad_half_extent: float = 2e-3
    palm_z: float = -0.045
    palm_half_width: float = 0.03

    def __post_init__(self) -> None:
        if self.contact_tolerance < 0 or self.pad_half_extent < 0 or self.palm_half_width <= 0:
            raise ValueError("gripper tolerances and extents must be non-negative (palm width > 0)")

    def gripper_points_ee(self) -> Array:
        """(5, 3) gripper points in the EE frame: the pad centre and four points around it."""
        e = self.pad_half_extent
        return np.array([[0, 0, 0], [e, 0, 0], [-e, 0, 0], [0, 0, e], [0, 0, -e]], dtype=np.float64)

    def palm_points_ee(self) -> Array:
        """(13, 3) points across the palm plane in the EE frame."""
        x = np.linspace(-self.palm_half_width, self.palm_half_width, 13)
        return np.stack([x, np.zeros_like(x), np.full_like(x, self.palm_z)], axis=1)


def _grasp_sdfs(model: ObjectModel, poses: Array, gripper: GripperModel) -> tuple[Array, Array]:
    """The object's SDF at the gripper points (N, 5) and at the palm points (N, 13) for in-hand poses (N, 3)."""
    obj_T_ee = invert(se2_to_matrix(poses))
    grip = gripper.gripper_points_ee()
    # one look-up for both point sets: the polish calls this twice per residual evaluation (per-call overhead)
    sdf = model.sdf(transform_points(obj_T_ee, np.concatenate([grip, gripper.palm_points_ee()])[None]))
    return np.asarray(sdf[:, : len(grip)]), np.asarray(sdf[:, len(grip) :])


def valid_grasps(model: ObjectModel, poses: Array, gripper: GripperModel) -> NDArray[np.bool_]:
    """Validity of in-hand poses ``(N, 3)`` of ``model``; returns (N,) bool."""
    grip, palm = _grasp_sdfs(model, poses, gripper)
    return np.asarray((grip <= gripper.contact_tolerance).all(axis=1) & (palm >= 0.0).all(axis=1))


def grasp_violation(model: ObjectModel, poses: Array, gripper: GripperModel) -> Array:
    """How far each pose (N, 3) is from a valid grasp, per point (N, 18), m: 0 where ``valid_grasps`` holds.

    The gripper points' SDF beyond ``contact_tolerance`` and the palm points' depth inside the object; continuous,
    so a least-squares solver can be kept to valid grasps by it.
    """
    grip, palm = _grasp_sdfs(model, poses, gripper)
    return np.concatenate([np.maximum(0.0, grip - gripper.contact_tolerance), np.maximum(0.0, -palm)], axis=1)


def pair_within(models: tuple[ObjectModel, ObjectModel], pair: Array, gripper: GripperModel, tolerance: float) -> bool:
    """Whether a pose pair (6,: tool x, z, theta, probe x, z, theta) grasps both objects validly within ``tolerance``.

    Each object's largest ``grasp_violation`` at most ``tolerance`` (m): how the estimator accepts a polished pair,
    a penalty keeping it near but not exactly on the valid set.
    """
    pair = np.asarray(pair, dtype=np.float64)
    return all(
        float(grasp_violation(m, pose[None], gripper).max()) <= tolerance
        for m, pose in zip(models, (pair[:3], pair[3:]), strict=True)
    )


@dataclass(frozen=True)
class PriorRange:
    """Uniform prior box over in-hand poses around ``centre``: half-widths in m, m and rad."""

    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)
    half_x: float = 0.03
    half_z: float = 0.03
    half_theta: float = np.deg2rad(45.0)

    def __post_init__(self) -> None:
        if min(self.half_x, self.half_z, self.half_theta) < 0:
            raise ValueError("prior half-widths must be non-negative")

    @property
    def half_widths(self) -> Array:
        """(3,) the box's half-widths (x, z, theta)."""
        return np.array([self.half_x, self.half_z, self.half_theta])

    def sample(self, n: int, rng: np.random.Generator) -> Array:
        """(n, 3) uniform draws from the box (validity not checked)."""
        half = self.half_widths
        return np.asarray(np.array(self.centre) + rng.uniform(-half, half, size=(n, 3)), dtype=np.float64)

    def contains(self, poses: Array) -> NDArray[np.bool_]:
        """(N,) whether each pose ``(N, 3)`` lies in the box (the angle's offset from the centre wrapped first)."""
        off = np.asarray(poses, dtype=np.float64) - np.array(self.centre)
        off[:, 2] = wrap_angle(off[:, 2])
        return np.asarray((np.abs(off) <= self.half_widths).all(axis=1))


def sample_valid_grasps(
    model: ObjectModel,
    n: int,
    prior: PriorRange,
    gripper: GripperModel,
    rng: np.random.Generator,
    max_batches: int = 50,
) -> Array:
    """Draw ``n`` valid in-hand poses from ``prior`` by capped batched rejection; raises ``GraspError``."""
    found: list[Array] = []
    count = 0
    for _ in range(max_batches):
        cand = prior.sample(max(4 * n, 64), rng)
        ok = cand[valid_grasps(model, cand, gripper)]
        found.append(ok)
        count += len(ok)
        if count >= n:
            return np.concatenate(found)[:n]
    msg = f"no valid grasp of {model.name!r} found: {count} of {n} after {max_batches} batches (prior {prior})"
    raise GraspError(msg)
