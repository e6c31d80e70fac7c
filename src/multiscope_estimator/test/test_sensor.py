"""The sensor model's wrench-offset estimate (``core/sensing/sensor.py``) against offsets drawn with a known share."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from multiscope_estimator.core.sensing.sensor import relative_offset


def _contacts(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """``n`` contacts between two held objects: wrenches (n, 2, 6) and world-from-EE rotations (n, 2, 3, 3).

    A world force of 2-6 N on the first object and its opposite on the second, each in its own EE axes, at points
    5-20 cm from each EE origin (torque = p x F: pure forces).
    """
    rot = Rotation.random(2 * n, random_state=rng).as_matrix().reshape(n, 2, 3, 3)
    force_w = rng.normal(size=(n, 3))
    force_w *= rng.uniform(2.0, 6.0, size=(n, 1)) / np.linalg.norm(force_w, axis=1, keepdims=True)
    force = np.stack([np.einsum("kji,kj->ki", rot[:, 0], force_w), -np.einsum("kji,kj->ki", rot[:, 1], force_w)], 1)
    point = rng.normal(size=(n, 2, 3))
    point *= rng.uniform(0.05, 0.2, size=(n, 2, 1)) / np.linalg.norm(point, axis=2, keepdims=True)
    return np.concatenate([force, np.cross(point, force)], axis=2), rot


def _offset(wrenches: np.ndarray, share: float, rng: np.random.Generator) -> np.ndarray:
    """The paper's Sec. V-C offset: each axis of F off by N(0, (share |F|)^2), each of T by N(0, (share |T|)^2)."""
    f = np.linalg.norm(wrenches[..., :3], axis=-1, keepdims=True)
    t = np.linalg.norm(wrenches[..., 3:], axis=-1, keepdims=True)
    shape = (*wrenches.shape[:-1], 3)
    return np.concatenate([rng.normal(size=shape) * share * f, rng.normal(size=shape) * share * t], axis=-1)


@pytest.mark.parametrize("share", [0.02, 0.05, 0.08])
def test_relative_offset_recovers_the_drawn_share(share: float) -> None:
    """Over 200 contacts with offsets of a known share and sensor noise of a known covariance, the estimate is
    within 10 % of the share (a constant answer cannot pass all three)."""
    rng = np.random.default_rng(3)
    clean, rot = _contacts(200, rng)
    cov = np.diag([0.01**2] * 3 + [0.001**2] * 3)
    noise = rng.multivariate_normal(np.zeros(6), cov, size=clean.shape[:2])
    covs = np.broadcast_to(cov, (*clean.shape[:2], 6, 6))
    assert relative_offset(clean + _offset(clean, share, rng) + noise, covs, rot) == pytest.approx(share, rel=0.1)


def test_relative_offset_is_zero_where_the_sensor_noise_explains_the_wrenches() -> None:
    """Balanced pure forces with only the sensor's own noise (its covariance given) show no offset; 5 % of it
    shows; an imbalance alone (one arm's force 5 % too large, pitch still 0) shows too; no force gives 0."""
    rng = np.random.default_rng(4)
    clean, rot = _contacts(200, rng)
    cov = np.diag([0.02**2] * 3 + [0.005**2] * 3)
    noisy = clean + rng.multivariate_normal(np.zeros(6), cov, size=clean.shape[:2])
    covs = np.broadcast_to(cov, (*clean.shape[:2], 6, 6))
    assert relative_offset(noisy, covs, rot) < 0.005
    assert relative_offset(noisy + _offset(clean, 0.05, rng), covs, rot) > 0.04
    scaled = noisy.copy()
    scaled[:, 0] *= 1.05
    assert relative_offset(scaled, covs, rot) > 0.01
    assert relative_offset(np.zeros((3, 2, 6)), np.zeros((3, 2, 6, 6)), np.broadcast_to(np.eye(3), (3, 2, 3, 3))) == 0.0
