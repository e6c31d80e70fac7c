"""The demo on analytic pokes (statics only, no physics engine); see ``multiscope_estimator.core.sensing.synthetic``."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from multiscope_bringup.sim_pipeline import DemoRow
from multiscope_bringup.truth import errors_cm_deg
from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.geometry.objects import load_object
from multiscope_estimator.core.geometry.shapes import PROBE_TIP_OBJ
from multiscope_estimator.core.sensing.synthetic import make_poke, poke_points


def run_analytic_demo(
    tool_name: str,
    n_actions: int,
    seed: int,
    tool_pose: tuple[float, float, float],
    probe_pose: tuple[float, float, float],
    on_row: Callable[[DemoRow], None],
) -> list[DemoRow]:
    """Run MultiSCOPE on ``n_actions`` analytic pokes at diverse tool points; returns one row per poke."""
    rng = np.random.default_rng(seed)
    tool, probe = load_object(tool_name), load_object("probe")
    truth = [np.array(tool_pose), np.array(probe_pose)]
    pts, nrm = poke_points(tool, n_actions, rng, probe=(probe, PROBE_TIP_OBJ))  # pokes a probe can make
    est = MultiScope(tool, probe, MultiScopeConfig(), rng)
    rows = []
    for k in range(n_actions):
        res = est.update(make_poke(pts[k], nrm[k], truth[0], truth[1], PROBE_TIP_OBJ, rng, tilt=0.0))
        te, tr, pe, pr = errors_cm_deg(res, truth)
        row = DemoRow(
            k, te, tr, pe, pr, res.duration_s, res.memory_dropped, res.tool.mean.tolist(), res.probe.mean.tolist()
        )
        rows.append(row)
        on_row(row)
    return rows
