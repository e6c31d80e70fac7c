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
