"""Sensor model: zeroing and noise fit from the static window before a contact (paper Section V-B).

Wrench convention of the core: ``wrench_ee`` is the external wrench the environment applies to the held object,
about the EE origin in EE axes, [F (N); T (N m)]. libfranka reports the opposite sign ("forces applied by the robot
to the environment are positive"), so ``from_franka`` negates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SensorModel:
    """Bias (6,) to subtract and Gaussian noise covariance Sigma_m (6, 6) of a wrench signal."""

    bias: Array
    covariance: Array

    def zero(self, wrenches: Array) -> Array:
        """Subtract the bias from wrenches (..., 6)."""
        return np.asarray(wrenches - self.bias, dtype=np.float64)


def fit_static_window(wrenches: Array, min_samples: int = 10) -> SensorModel:
    """Fit bias and covariance from (N, 6) samples of a static window; raises ``ValueError`` if unusable."""
    w = np.asarray(wrenches, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != 6:
        raise ValueError(f"static window must be (N, 6), got {w.shape}")
    if len(w) < min_samples:
        raise ValueError(f"static window has {len(w)} samples, fewer than {min_samples}")
    if not np.isfinite(w).all():
        raise ValueError("static window contains NaN or Inf")
    return SensorModel(bias=w.mean(axis=0), covariance=np.cov(w, rowvar=False))


def from_franka(wrench_franka: Array) -> Array:
    """Libfranka ``K_F_ext_hat_K`` (robot-on-environment positive) to the core's environment-on-object wrench."""
    return np.asarray(-np.asarray(wrench_franka, dtype=np.float64), dtype=np.float64)


def weight_matrix(covariance: Array, sigma_floor: tuple[float, float]) -> Array:
    """W = (Sigma_m + diag(floor^2))^-1 for (..., 6, 6) covariances; the floor keeps W finite for clean signals."""
    floor = np.diag(np.repeat(np.square(np.asarray(sigma_floor, dtype=np.float64)), 3))
    return np.asarray(np.linalg.inv(np.asarray(covariance) + floor), dtype=np.float64)


def relative_offset(wrenches: Array, covariances: Array, rotations: Array) -> float:
    """Share n of a per-contact wrench offset that the two arms' contact wrenches show beyond the sensor noise.

    The offset model is the paper's Sec. V-C: each axis of F off by N(0, (n |F|)^2), each of T by N(0, (n |T|)^2),
    once per contact and arm. Two identities of a point contact between the two held objects need no pose:
    the forces on them are equal and opposite in the world (R1 F1 + R2 F2 = 0, off by R1 dF1 + R2 dF2: a mean
    square of 3 n^2 (|F1|^2 + |F2|^2) plus the sensors' traces), and each wrench is a pure force (its pitch
    F . T = 0 about any origin, friction included; off by about F . dT + dF . T: 2 n^2 |F|^2 |T|^2 plus g^T Sigma_m g,
    g = [T; F]). Each gives a moment estimate of n^2 (its excess over the noise pooled over the contacts, over its
    scale); the two are averaged by their components (3 and 2 per contact), 0 where the noise explains the data.
    No library has this (identities of this contact model), so it is here.

    Args:
        wrenches: (k, 2, 6) both arms' contact wrenches [F; T] about their EE origins in EE axes, N and N m.
        covariances: (k, 2, 6, 6) each wrench's sensor noise covariance Sigma_m.
        rotations: (k, 2, 3, 3) each arm's world-from-EE rotation at the contact.

    """
    w = np.asarray(wrenches, dtype=np.float64).reshape(-1, 2, 6)
    cov = np.asarray(covariances, dtype=np.float64).reshape(-1, 2, 6, 6)
    rot = np.asarray(rotations, dtype=np.float64).reshape(-1, 2, 3, 3)
    f, t = w[..., :3], w[..., 3:]
    f_world = np.einsum("kaij,kaj->kai", rot, f)
    total = f_world.sum(axis=1)  # (k, 3): the forces' imbalance
    floor_total = np.einsum("kaij,kaji->k", rot @ cov[..., :3, :3], np.swapaxes(rot, -1, -2))  # trace per contact
    ff, tt = np.einsum("kai,kai->ka", f, f), np.einsum("kai,kai->ka", t, t)
    g = np.concatenate([t, f], axis=-1)
    pitch = np.einsum("kai,kai->ka", f, t)
    floor_pitch = np.einsum("kai,kaij,kaj->ka", g, cov, g)
    estimates = []
    for excess, scale in (
        (np.sum(np.square(total)) - np.sum(floor_total), 3.0 * np.sum(ff)),
        (np.sum(np.square(pitch) - floor_pitch), 2.0 * np.sum(ff * tt)),
    ):
        estimates.append(float(excess / scale) if scale > 0 else 0.0)
    share2 = (3.0 * estimates[0] + 2.0 * estimates[1]) / 5.0
    return float(np.sqrt(share2)) if share2 > 0 else 0.0
