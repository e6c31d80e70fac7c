"""The simulated runs' ground truth: random true in-hand poses, and the errors of estimates against the truth."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.grasp import sample_valid_grasps
from multiscope_estimator.core.geometry.objects import load_object
from multiscope_estimator.core.geometry.se3 import wrap_angle

Array = NDArray[np.float64]


def random_ground_truth(
    tool: str, probe: str, seed: int, config: MultiScopeConfig | None = None
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """True in-hand poses (tool, probe), each uniform among the valid grasps inside the estimator's prior.

    Seeded by ``seed`` alone (its own stream: the simulator's and the estimator's draws are unaffected); raises
    ``GraspError`` when an object has no valid grasp in the prior.
    """
    cfg = config or MultiScopeConfig()
    rng = np.random.default_rng([seed, 0x6774])  # 0x6774: "gt", keeps this stream apart from seed's other uses
    out = []
    for name, prior in ((tool, cfg.prior_tool), (probe, cfg.prior_probe)):
        pose = sample_valid_grasps(load_object(name), 1, prior, cfg.gripper, rng)[0]
        out.append((float(pose[0]), float(pose[1]), float(pose[2])))
    return out[0], out[1]


def errors_cm_deg(res: ActionResult, truth: list[Array]) -> tuple[float, float, float, float]:
    """Translation (cm) and signed rotation (deg) errors of both objects' point estimates against the truth."""
    return pose_errors_cm_deg(res.tool.mean, res.probe.mean, truth)


def pose_errors_cm_deg(tool: Array, probe: Array, truth: list[Array]) -> tuple[float, float, float, float]:
    """``errors_cm_deg`` of two (x, z, theta) poses: tool trans, tool rot, probe trans, probe rot (cm, deg)."""
    t, p = np.asarray(tool) - truth[0], np.asarray(probe) - truth[1]
    return (
        float(np.linalg.norm(t[:2]) * 100),
        float(np.rad2deg(wrap_angle(t[2]))),
        float(np.linalg.norm(p[:2]) * 100),
        float(np.rad2deg(wrap_angle(p[2]))),
    )
