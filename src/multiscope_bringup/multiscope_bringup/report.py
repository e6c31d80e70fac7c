"""``report.png`` of a run directory: the paper's Fig. 8 view per poke, and the error per poke.

Rows: the tool's particles (error w.r.t. the ground truth) in the X-Z, X-theta and Z-theta planes, one column per
poke (cm and deg, particle weight as marker size); bottom: translation error of both objects' estimates per poke.
Everything is read back from ``<run>/bag`` (the recorded ParticleCloud and ground-truth messages).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rosbags.highlevel import AnyReader

from multiscope_bringup.bag import typestore

Array = NDArray[np.float64]


def _se2(pose: Any) -> tuple[float, float, float]:
    q = pose.orientation
    return float(pose.position.x), float(pose.position.z), float(2.0 * np.arctan2(q.y, q.w))


def _read(bag: Path) -> tuple[dict[str, list[tuple[Array, Array]]], dict[str, Array]]:
    clouds: dict[str, list[tuple[Array, Array]]] = {"tool": [], "probe": []}
    truth = {"tool": np.zeros(3), "probe": np.zeros(3)}
    with AnyReader([bag], default_typestore=typestore()) as reader:
        wanted = {f"/multiscope/{o}/particles" for o in clouds} | {f"/sim/ground_truth/{o}" for o in clouds}
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, _, raw in reader.messages(connections=conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            obj = conn.topic.split("/")[2] if conn.topic.startswith("/multiscope") else conn.topic.split("/")[-1]
            if conn.topic.startswith("/sim"):
                truth[obj] = np.array(_se2(msg.pose), dtype=np.float64)
            else:
                poses = np.array([_se2(p.pose) for p in msg.particles])
                weights = np.array([p.weight for p in msg.particles])
                clouds[obj].append((poses, weights))
    return clouds, truth


PLANES = (("X (cm)", "Z (cm)", 0, 1), ("X (cm)", "theta (deg)", 0, 2), ("Z (cm)", "theta (deg)", 1, 2))


def plot_error_planes(axes: list[Any], err: Array, title: str, sizes: Any, alpha: float) -> None:
    """The paper's Fig. 8 view in one column of 3 axes: errors (N, 3), cm, cm, deg, in X-Z, X-theta, Z-theta."""
    for row, (xl, yl, i, j) in enumerate(PLANES):
        ax = axes[row]
        ax.scatter(err[:, i], err[:, j], s=sizes, alpha=alpha, color=f"C{row}")
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
        ax.set_xlabel(xl, fontsize=7)
        ax.set_ylabel(yl, fontsize=7)
        ax.tick_params(labelsize=6)
        if row == 0:
            ax.set_title(title, fontsize=8)


def write_report(run_dir: Path) -> Path:
    """Render ``run_dir/report.png`` from ``run_dir/bag``; returns its path."""
    import matplotlib as mpl  # noqa: PLC0415

    mpl.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    clouds, truth = _read(run_dir / "bag")
    n = len(clouds["tool"])
    if n == 0:
        raise ValueError(f"no particle clouds in {run_dir / 'bag'}")
    fig, axes = plt.subplots(4, n, figsize=(2.6 * n, 9.5), squeeze=False)
    scale = np.array([100.0, 100.0, 180.0 / np.pi])
    for k, (poses, w) in enumerate(clouds["tool"]):
        err = (poses - truth["tool"]) * scale
        sizes = 10 + 200 * w / max(w.max(), 1e-12)
        plot_error_planes([axes[row][k] for row in range(3)], err, f"tool after poke {k}", sizes, alpha=0.6)
    gs = axes[3][0].get_gridspec()
    for ax in axes[3]:
        ax.remove()
    ax = fig.add_subplot(gs[3, :])
    for obj, color in (("tool", "C3"), ("probe", "C0")):
        errs = []
        for poses, w in clouds[obj]:
            mean = (w / w.sum()) @ poses[:, :2]
            errs.append(float(np.linalg.norm(mean - truth[obj][:2]) * 100))
        ax.plot(range(len(errs)), errs, "o-", color=color, label=f"{obj} translation error (cm)")
    ax.set_xlabel("poke")
    ax.set_ylabel("error (cm)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = run_dir / "report.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
