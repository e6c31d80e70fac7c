"""The polish's per-sample contact errors (``PolishProblem``'s), one compiled pass over pairs, pokes and samples.

For pose pair i, poke p and probe sample s (placed in the tool's frame at ``q``): the tool's signed distance
there, the squared normalised error ``e`` (gap, the contact's distance to both arms' lines of action, the friction
cone's violation against the tool's normal; ``problem``'s docstring) and both lines' tolerances. A compiled
loop rather than numpy: the polish evaluates a few hundred samples per pair a few hundred times per update, and as
array programs the transforms, the two SDF lookups and the line terms made a dozen temporaries each time (a third
of a slow update was there).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.common.jit import contiguous, kernel
from multiscope_estimator.core.geometry import lines, sdf
from multiscope_estimator.core.geometry.lines import distance_at, force_at, sigma_at
from multiscope_estimator.core.geometry.sdf import SdfGrid, value_and_normal

Array = NDArray[np.float64]


@kernel(
    "void(float64[:, :, :, ::1], float64[:, :, ::1], float64[:, :, ::1], float64[:, :, ::1], float64[:, :, ::1], "
    "float64[:, :, ::1], float64[:, :, ::1], float64[:, :, ::1], float64[:, :, ::1], float64[::1], float64, "
    "float64[::1], float64[:, :, :, ::1])",
    uses=(lines, sdf),
)
def _errors(
    t_T_p: Array,
    ee_T_tool: Array,
    ee_T_probe: Array,
    samples: Array,
    wrench: Array,
    values: Array,
    gx: Array,
    gy: Array,
    gz: Array,
    origin: Array,
    resolution: float,
    tolerances: Array,
    out: Array,
) -> None:
    """Into ``out`` (4, m, P, S): distance, e, the tool's and the probe's line tolerance; see ``contact_errors``."""
    sigma_gap, sigma_line, rel, mu, sigma_friction = tolerances
    for i in range(t_T_p.shape[0]):
        tool, probe = ee_T_tool[i], ee_T_probe[i]
        for p in range(t_T_p.shape[1]):
            a = t_T_p[i, p]
            tool_w, probe_w = wrench[p, 0], wrench[p, 1]
            fx, fy, fz = tool_w[0], tool_w[1], tool_w[2]
            f_norm = force_at(tool_w)
            for s in range(samples.shape[1]):
                sx, sy, sz = samples[p, s, 0], samples[p, s, 1], samples[p, s, 2]
                qx = sx * a[0, 0] + sy * a[0, 1] + sz * a[0, 2] + a[0, 3]  # the sample in the tool's frame
                qy = sx * a[1, 0] + sy * a[1, 1] + sz * a[1, 2] + a[1, 3]
                qz = sx * a[2, 0] + sy * a[2, 1] + sz * a[2, 2] + a[2, 3]
                d, nx, ny, nz = value_and_normal(values, gx, gy, gz, origin, resolution, qx, qy, qz)
                ex = qx * tool[0, 0] + qy * tool[0, 1] + qz * tool[0, 2] + tool[0, 3]  # ... in the tool's EE frame
                ey = qx * tool[1, 0] + qy * tool[1, 1] + qz * tool[1, 2] + tool[1, 3]
                ez = qx * tool[2, 0] + qy * tool[2, 1] + qz * tool[2, 2] + tool[2, 3]
                px = sx * probe[0, 0] + sy * probe[0, 1] + sz * probe[0, 2] + probe[0, 3]  # in the probe's EE frame
                py = sx * probe[1, 0] + sy * probe[1, 1] + sz * probe[1, 2] + probe[1, 3]
                pz = sx * probe[2, 0] + sy * probe[2, 1] + sz * probe[2, 2] + probe[2, 3]
                st = sigma_at(ex, ey, ez, tool_w, sigma_line, rel)
                sp = sigma_at(px, py, pz, probe_w, sigma_line, rel)
                e = (d / sigma_gap) ** 2
                e += (distance_at(ex, ey, ez, tool_w) / st) ** 2
                e += (distance_at(px, py, pz, probe_w) / sp) ** 2
                ux = nx * tool[0, 0] + ny * tool[0, 1] + nz * tool[0, 2]  # the outward normal, tool EE axes
                uy = nx * tool[1, 0] + ny * tool[1, 1] + nz * tool[1, 2]
                uz = nx * tool[2, 0] + ny * tool[2, 1] + nz * tool[2, 2]
                f_in = -(ux * fx + uy * fy + uz * fz)
                rx, ry, rz = fx + f_in * ux, fy + f_in * uy, fz + f_in * uz
                f_perp = np.sqrt(rx * rx + ry * ry + rz * rz)
                e += (max(0.0, f_perp - mu * f_in) / f_norm / sigma_friction) ** 2
                out[0, i, p, s], out[1, i, p, s], out[2, i, p, s], out[3, i, p, s] = d, e, st, sp


def contact_errors(
    grid: SdfGrid,
    t_T_p: Array,
    ee_T_tool: Array,
    ee_T_probe: Array,
    samples: Array,
    wrench: Array,
    tolerances: tuple[float, float, float, float, float],
) -> Array:
    """(4, m, P, S): per pair, poke and sample the tool's SDF (m), e, and the tool's and the probe's line tolerance (m).

    ``t_T_p`` (m, P, 4, 4) places the probe's object frame in the tool's, ``ee_T_tool`` / ``ee_T_probe`` (m, 4, 4)
    the objects in their EE frames; ``samples`` (P, S, 3) probe frame; ``wrench`` (P, 2, 6) each poke's tool and
    probe wrench in its EE frame; ``tolerances``: sigma_gap_m, sigma_line_m, the relative wrench offset, mu,
    sigma_friction. e = (d / sigma_gap)^2 + both lines' (``lines.distance_at`` / ``lines.sigma_at``)^2 + the
    friction cone's violation ((|F_perp| - mu F_in)^+ / |F| / sigma_friction)^2 at the tool's normal.
    """
    m, p = t_T_p.shape[:2]
    out = np.empty((4, m, p, samples.shape[1]))
    values, gx, gy, gz, origin = grid.kernel_grids()
    _errors(
        contiguous(t_T_p),
        contiguous(ee_T_tool),
        contiguous(ee_T_probe),
        contiguous(samples),
        contiguous(wrench),
        values,
        gx,
        gy,
        gz,
        origin,
        grid.resolution,
        contiguous(tolerances),
        out,
    )
    return out
