"""The line of action of a measured wrench: a point's distance to it and the tolerance of that distance.

A point force ``f`` at ``r`` gives the torque ``r x f``, so a contact at ``q`` explains a wrench ``(f, tau)`` to
``|tau - q x f| / |f|`` m. The per-point maths is written once, as scalar kernels (``distance_at``, ``sigma_at``) that
the polish's compiled residuals (``polish/contact_errors.py``) call per sample; ``line_distance`` and ``line_sigma``
broadcast them over numpy arrays for everything else.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.common.jit import contiguous, kernel

Array = NDArray[np.float64]
MIN_FORCE_N = 1e-6  # |F| is clamped at this so that dividing by it never divides by zero


@kernel("float64(float64[::1])")
def force_at(wrench: Array) -> float:
    """|F| of one wrench (6,), N, clamped at ``MIN_FORCE_N``."""
    return max(float(np.sqrt(wrench[0] * wrench[0] + wrench[1] * wrench[1] + wrench[2] * wrench[2])), MIN_FORCE_N)


@kernel("float64(float64, float64, float64, float64[::1])")
def distance_at(qx: float, qy: float, qz: float, wrench: Array) -> float:
    """Distance of the point ``q`` to the line of action of ``wrench`` (6,) in the same frame, m."""
    fx, fy, fz = wrench[0], wrench[1], wrench[2]
    rx = wrench[3] - (qy * fz - qz * fy)
    ry = wrench[4] - (qz * fx - qx * fz)
    rz = wrench[5] - (qx * fy - qy * fx)
    return float(np.sqrt(rx * rx + ry * ry + rz * rz)) / force_at(wrench)


@kernel("float64(float64, float64, float64, float64[::1], float64, float64)")
def sigma_at(qx: float, qy: float, qz: float, wrench: Array, sigma_m: float, rel: float) -> float:
    """Tolerance of the point ``q``'s distance to the line of ``wrench`` (6,), m (``line_sigma``'s maths)."""
    if rel == 0.0:
        return sigma_m
    lever = np.sqrt(wrench[3] * wrench[3] + wrench[4] * wrench[4] + wrench[5] * wrench[5]) / force_at(wrench)
    spread = np.sqrt(2.0) * rel * np.hypot(lever, np.sqrt(qx * qx + qy * qy + qz * qz))
    return float(np.hypot(sigma_m, spread))


@kernel("void(float64[:, ::1], float64[:, ::1], float64, float64, boolean, float64[::1])")
def _lines(points: Array, wrenches: Array, sigma_m: float, rel: float, sigma: bool, out: Array) -> None:
    """Row i: ``sigma_at`` (``sigma``) or ``distance_at`` of point i and wrench i."""
    for i in range(points.shape[0]):
        q, w = points[i], wrenches[i]
        out[i] = sigma_at(q[0], q[1], q[2], w, sigma_m, rel) if sigma else distance_at(q[0], q[1], q[2], w)


def _rows(x: Array, shape: tuple[int, ...], k: int) -> Array:
    """``x`` (..., k) broadcast to ``shape`` as flat rows (n, k), C-contiguous and writeable (as the kernel's type)."""
    rows = contiguous(np.broadcast_to(x, (*shape, k)).reshape(-1, k))
    return rows if rows.flags.writeable else rows.copy()


def _broadcast(points: Array, wrench: Array) -> tuple[tuple[int, ...], Array, Array]:
    """The broadcast shape of points (..., 3) and wrenches (..., 6), and both as flat rows of it."""
    points, wrench = np.asarray(points, dtype=np.float64), np.asarray(wrench, dtype=np.float64)
    shape = np.broadcast_shapes(points.shape[:-1], wrench.shape[:-1])
    return shape, _rows(points, shape, 3), _rows(wrench, shape, 6)


def line_distance(points: Array, wrench: Array) -> Array:
    """Distance (...,) of ``points`` (..., 3) to the line of action of ``wrench`` (6,) in the same frame, m.

    A stack of wrenches (..., 1, 6) broadcasts against the points' leading axes: one line per poke.
    """
    shape, flat_points, flat_wrenches = _broadcast(points, wrench)
    out = np.empty(len(flat_points))
    _lines(flat_points, flat_wrenches, 0.0, 0.0, False, out)
    return out.reshape(shape)


def line_sigma(wrench: Array, points: Array, sigma_m: float, rel: float) -> Array:
    """Tolerance (...,) of the distance of contact ``points`` (..., 3) to the line of action of ``wrench`` (6,), m.

    ``sigma_m`` and, in quadrature, the line's shift at the point under a relative wrench offset ``rel``
    (``problem.line_offset_share``): at a point q a torque offset dT and a force offset dF move the line by
    |dT - q x dF| / |F|, whose two components across F have a mean square of 2 rel^2 (|T|^2 / |F|^2 + |q|^2) under
    the offset model of ``sensor.relative_offset``: the lever arm |T| / |F| and the point's own distance both count
    (a push along the probe's axis has no lever, but a force turned by dF swings the line about the EE by |q| dF).
    A stack of wrenches (..., 1, 6) broadcasts as in ``line_distance``.
    """
    shape, flat_points, flat_wrenches = _broadcast(points, wrench)
    out = np.empty(len(flat_points))
    _lines(flat_points, flat_wrenches, float(sigma_m), float(rel), True, out)
    return out.reshape(shape)
