"""``multiscope demo``: MultiSCOPE on the built-in wrench and probe over seeded pokes, errors printed per action.

Until the pybullet bridge lands, the pokes come from the analytic statics model
(``multiscope_estimator.core.synthetic``): the probe tip presses 3 N into the tool along its surface normal and both
arms' exact zeroed wrenches are computed. The ground truth is the paper's [0, 0, 0]_EE for both objects.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the demo verb's arguments."""
    parser.add_argument("--tool", default="wrench", help="built-in tool name or mesh path (default: wrench)")
    parser.add_argument("--actions", type=int, default=5, help="number of pokes (default: 5)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    parser.add_argument("--out", type=Path, default=None, help="run directory (default: runs/demo-<time>)")


def run(args: argparse.Namespace) -> int:
    """Run the demo and write ``result.json`` into the run directory."""
    import numpy as np  # noqa: PLC0415

    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415
    from multiscope_estimator.core.config import MultiScopeConfig  # noqa: PLC0415
    from multiscope_estimator.core.errors import EstimatorError  # noqa: PLC0415
    from multiscope_estimator.core.multiscope import MultiScope  # noqa: PLC0415
    from multiscope_estimator.core.objects import load_object  # noqa: PLC0415
    from multiscope_estimator.core.shapes import PROBE_TIP_OBJ  # noqa: PLC0415
    from multiscope_estimator.core.synthetic import make_poke, poke_points  # noqa: PLC0415

    if args.actions < 1:
        print("multiscope demo: error: --actions must be >= 1", file=sys.stderr)
        return 2
    out = args.out or Path("runs") / time.strftime("demo-%Y%m%d-%H%M%S")
    if out.exists():
        print(f"multiscope demo: error: output directory {out} exists (refusing to overwrite)", file=sys.stderr)
        return 2
    try:
        tool, probe = load_object(args.tool), load_object("probe")
    except EstimatorError as err:
        print(f"multiscope demo: error: {err}", file=sys.stderr)
        return 2
    rng = np.random.default_rng(args.seed)
    pts, nrm = poke_points(tool, args.actions, rng)
    est = MultiScope(tool, probe, MultiScopeConfig(), rng)
    truth = np.zeros(3)
    rows = []
    print(f"MultiSCOPE demo: tool={tool.name} probe=probe, truth [0, 0, 0]_EE, {args.actions} pokes, seed {args.seed}")
    print("action  tool_err_cm  tool_rot_deg  probe_err_cm  probe_rot_deg  update_s  memory_dropped")
    for k in range(args.actions):
        res = est.update(make_poke(pts[k], nrm[k], truth, truth, PROBE_TIP_OBJ, rng))
        row = {
            "action": k,
            "tool_mean": res.tool.mean.tolist(),
            "probe_mean": res.probe.mean.tolist(),
            "tool_trans_err_cm": float(np.linalg.norm(res.tool.mean[:2] - truth[:2]) * 100),
            "tool_rot_err_deg": float(np.rad2deg(res.tool.mean[2] - truth[2])),
            "probe_trans_err_cm": float(np.linalg.norm(res.probe.mean[:2] - truth[:2]) * 100),
            "probe_rot_err_deg": float(np.rad2deg(res.probe.mean[2] - truth[2])),
            "update_s": res.duration_s,
            "memory_dropped": res.memory_dropped,
        }
        rows.append(row)
        print(
            f"{k:6d}  {row['tool_trans_err_cm']:11.2f}  {row['tool_rot_err_deg']:12.1f}  "
            f"{row['probe_trans_err_cm']:12.2f}  {row['probe_rot_err_deg']:13.1f}  {res.duration_s:8.2f}  "
            f"{res.memory_dropped}"
        )
    out.mkdir(parents=True)
    (out / "result.json").write_text(json.dumps({**provenance(), "actions": rows}, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {out / 'result.json'}")
    return 0
