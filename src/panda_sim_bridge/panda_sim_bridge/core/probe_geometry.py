"""The probe's planning geometry, pure functions of the meshes and poses.

How deep its body would pass into the tool and its flank samples. Where its EE must be to touch a point and its
support point along a direction are shared with the poke executor (``multiscope_estimator.core.geometry.probe_pose``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.sdf import signed_distance

Array = NDArray[np.float64]


def penetration_depth(
    tool: trimesh.Trimesh, probe_samples: Array, tool_T_probe: NDArray[np.floating[Any]], point_obj: Array
) -> float:
    """Deepest penetration (m) of the probe's samples into the tool at ``tool_T_probe``, 3 mm round the contact ignored.

    ``probe_samples`` (n, 3) probe frame; ``point_obj`` the contact (tool frame).
    """
    pts = probe_samples @ tool_T_probe[:3, :3].T + tool_T_probe[:3, 3]
    far = np.linalg.norm(pts - point_obj, axis=1) > 3e-3
    if not far.any():
        return 0.0
    depth = -signed_distance(tool, pts[far])
    return float(max(0.0, depth.max()))


def flank_samples(probe: trimesh.Trimesh, tip_obj: Array, n: int, seed: int) -> tuple[Array, Array]:
    """Up to ``n`` probe surface points and outward normals (probe frame) for flank contacts.

    On the rim (|normal y| <= 0.3, not the flat sides), clear of the fingers (z > 0.035 m) and at least 5 mm short
    of the tip (a touch there is a tip touch).
    """
    pts, face = trimesh.sample.sample_surface(probe, 20 * n, seed=seed)
    nrm = np.asarray(probe.face_normals[face], dtype=np.float64)
    pts = np.asarray(pts, dtype=np.float64)
    rim = np.abs(nrm[:, 1]) <= 0.3
    ok = np.flatnonzero(rim & (pts[:, 2] > 0.035) & (pts[:, 2] < tip_obj[2] - 5e-3))[:n]
    return pts[ok], nrm[ok]
