"""End-to-end-effector calibration of the second arm's base (paper Sec. V-B).

The two EEs are rigidly attached and moved together. Each sample maps a few points of the shared attachment frame
into the world twice: through arm 1's forward kinematics (taken as the reference) and through arm 2's forward
kinematics with its *nominal* base pose. If the base pose were right the two clouds would coincide; the correction
``C`` (4x4, world frame) **sends arm 2's cloud onto arm 1's**: ``cloud_1 ~ C @ cloud_2``, and the corrected base is
``world_T_base2 = C @ world_T_base2_nominal``.

Fit: ``trimesh.registration.procrustes`` on the time-paired points (closed form), refined by
``trimesh.registration.icp`` seeded with it, then outlier rejection (pairs beyond ``outlier_sigma`` robust standard
deviations are dropped and the closed form refitted on the rest).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

Array = NDArray[np.float64]


class CalibrationError(ValueError):
    """Calibration data are degenerate: too few samples, no rotation excited, arms not moving together."""


@dataclass(frozen=True)
class CalibrationConfig:
    """Thresholds: samples, rotation excitation (rad), rigidity of the coupling (m), outlier rejection."""

    min_samples: int = 20
    min_rotation_spread: float = float(np.deg2rad(10.0))
    max_coupling_change: float = 0.05
    outlier_sigma: float = 3.0
    icp_iterations: int = 30

    def __post_init__(self) -> None:
        if self.min_samples < 3 or self.min_rotation_spread < 0 or self.max_coupling_change <= 0:
            raise ValueError("min_samples >= 3, min_rotation_spread >= 0, max_coupling_change > 0 required")


@dataclass(frozen=True)
class CalibrationFit:
    """The correction ``C`` (sends arm 2's nominal cloud onto arm 1's), RMS before/after (m), samples, inliers."""

    correction: Array
    rms_before_m: float
    rms_after_m: float
    samples: int
    inliers: int

    @property
    def translation(self) -> Array:
        """Translation of ``C``, m."""
        return np.asarray(self.correction[:3, 3], dtype=np.float64)

    @property
    def rotation_vector(self) -> Array:
        """Rotation of ``C`` as a rotation vector, rad."""
        return np.asarray(Rotation.from_matrix(self.correction[:3, :3]).as_rotvec(), dtype=np.float64)


def attachment_points(spread: float = 0.05) -> Array:
    """(4, 3) non-coplanar points of the attachment frame (m), so rotation is observable from each sample."""
    return np.array([[0.0, 0.0, 0.0], [spread, 0.0, 0.0], [0.0, spread, 0.0], [0.0, 0.0, spread]])


def clouds(w_T_a1: Array, w_T_a2: Array, points: Array) -> tuple[Array, Array]:
    """World clouds (N * P, 3) of the attachment ``points`` through each arm's estimate of the attachment frame."""
    c1 = np.einsum("nij,pj->npi", w_T_a1[:, :3, :3], points) + w_T_a1[:, None, :3, 3]
    c2 = np.einsum("nij,pj->npi", w_T_a2[:, :3, :3], points) + w_T_a2[:, None, :3, 3]
    return c1.reshape(-1, 3), c2.reshape(-1, 3)


def _check(w_T_a1: Array, w_T_a2: Array, config: CalibrationConfig) -> None:
    n = len(w_T_a1)
    if n < config.min_samples:
        raise CalibrationError(f"too few samples: {n} < {config.min_samples}")
    rel = np.einsum("nji,njk->nik", w_T_a1[:, :3, :3], w_T_a2[:, :3, :3])  # a1_R_a2 per sample
    rel_t = np.einsum("nji,nj->ni", w_T_a1[:, :3, :3], w_T_a2[:, :3, 3] - w_T_a1[:, :3, 3])
    change = np.linalg.norm(rel_t - np.median(rel_t, axis=0), axis=1).max()
    if change > config.max_coupling_change:
        raise CalibrationError(f"arms not moving together: attachment frames drift by {change:.3f} m")
    del rel
    rots = Rotation.from_matrix(w_T_a1[:, :3, :3])
    spread = (rots * rots.mean().inv()).magnitude().max()
    if spread < config.min_rotation_spread:
        raise CalibrationError(f"motion does not excite rotation: spread {np.rad2deg(spread):.1f} deg")


def fit_correction(
    w_T_a1: Array, w_T_a2: Array, config: CalibrationConfig | None = None, points: Array | None = None
) -> CalibrationFit:
    """Estimate ``C`` from time-paired attachment-frame poses of both arms.

    Args:
        w_T_a1: (N, 4, 4) attachment frame through arm 1 (reference) per sample.
        w_T_a2: (N, 4, 4) attachment frame through arm 2 with its nominal base, same samples.
        config: thresholds; defaults when None.
        points: attachment points (P, 3); ``attachment_points()`` when None.

    Returns:
        ``CalibrationFit``; raises ``CalibrationError`` on degenerate data.

    """
    cfg = config or CalibrationConfig()
    a1, a2 = np.asarray(w_T_a1, dtype=np.float64), np.asarray(w_T_a2, dtype=np.float64)
    if a1.shape != a2.shape or a1.ndim != 3 or a1.shape[1:] != (4, 4):
        raise CalibrationError("need two (N, 4, 4) pose arrays of the same N")
    if not (np.isfinite(a1).all() and np.isfinite(a2).all()):
        raise CalibrationError("poses contain NaN or Inf")
    _check(a1, a2, cfg)
    pts = attachment_points() if points is None else points
    c1, c2 = clouds(a1, a2, pts)
    rms_before = float(np.sqrt(np.mean(np.sum((c1 - c2) ** 2, axis=1))))
    seed, _, _ = trimesh.registration.procrustes(
        c2, c1, reflection=False, translation=True, scale=False, return_cost=True
    )
    refined, _, _ = trimesh.registration.icp(  # type: ignore[no-untyped-call]
        c2, c1, initial=seed, threshold=1e-9, max_iterations=cfg.icp_iterations, reflection=False, scale=False
    )

    # ICP pairs by nearest neighbour; keep it only if it does not worsen the paired residual
    def paired_rms(t: Array, mask: Array) -> float:
        moved = c2[mask] @ t[:3, :3].T + t[:3, 3]
        return float(np.sqrt(np.mean(np.sum((c1[mask] - moved) ** 2, axis=1))))

    everyone = np.ones(len(c1), dtype=bool)
    best = refined if paired_rms(refined, everyone) <= paired_rms(seed, everyone) else seed
    resid = np.linalg.norm(c1 - (c2 @ best[:3, :3].T + best[:3, 3]), axis=1)
    mad = np.median(np.abs(resid - np.median(resid))) * 1.4826
    inliers = resid <= np.median(resid) + cfg.outlier_sigma * max(mad, 1e-9)
    if inliers.sum() < 3 * len(pts):
        inliers = everyone
    final, _, _ = trimesh.registration.procrustes(
        c2[inliers], c1[inliers], reflection=False, translation=True, scale=False, return_cost=True
    )
    return CalibrationFit(
        correction=np.asarray(final, dtype=np.float64),
        rms_before_m=rms_before,
        rms_after_m=paired_rms(final, everyone),
        samples=len(a1),
        inliers=int(inliers.sum()),
    )


def corrected_base(world_T_base_nominal: Array, fit: CalibrationFit) -> Array:
    """``C @ world_T_base2_nominal``: the corrected base pose of arm 2."""
    return np.asarray(fit.correction @ world_T_base_nominal, dtype=np.float64)
