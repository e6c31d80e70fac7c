"""Poking actions (paper Sec. V-A): sample a reachable tool surface point and normal, plan the probe arm by IK.

A point qualifies when its outward normal faces the probe arm's base (``min_facing``), it lies on the object's rim
rather than its flat sides (|normal y| at most ``max_normal_y``: a push along the finger axis can sit anywhere on a
flat side and says little), clear of the gripper (object z above ``min_z``), and the probe arm reaches the target
pose within ``max_ik_error``; every draw is capped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from panda_sim_bridge.core.sim import PandaSim

Array = NDArray[np.float64]


class ActionError(RuntimeError):
    """No reachable poke was found within the capped number of tries."""


@dataclass(frozen=True)
class PokeAction:
    """A planned poke: tool point and outward normal (tool object frame, m), probe arm joint target (7, rad)."""

    point_obj: Array
    normal_obj: Array
    q_target: Array
    ik_error_m: float


def plan_action(
    sim: PandaSim,
    rng: np.random.Generator,
    previous_normals: list[Array] | None = None,
    min_facing: float = 0.0,
    min_z: float = 0.01,
    max_normal_y: float = 0.3,
    max_ik_error: float = 1e-3,
    max_tries: int = 1000,
    tries_per_bin: int = 40,
) -> PokeAction:
    """Sample tool points until one is reachable; raises ``ActionError`` after ``max_tries`` IK attempts.

    Candidates whose normals differ most from ``previous_normals`` are tried first (a poke along an already poked
    direction adds little: shifting both objects along the line of action leaves every wrench unchanged). The
    candidates are binned by that similarity (0.1 steps) and at most ``tries_per_bin`` IK attempts are spent in a
    bin before the next is tried: the most novel directions are often the ones the probe arm cannot reach, and a
    plain budget spent on them alone gave up on about 1 in 13 random grasps.
    """
    w_T_tool = sim.object_pose(0)
    towards_probe = np.asarray(sim.config.arms[1].base_xyz) - w_T_tool[:3, 3]
    towards_probe[2] = 0.0
    towards_probe /= np.linalg.norm(towards_probe)
    pts, nrm = sim.tool_surface(2000)
    facing = (w_T_tool[:3, :3] @ nrm.T).T @ towards_probe
    ok = np.flatnonzero((facing > min_facing) & (pts[:, 2] > min_z) & (np.abs(nrm[:, 1]) <= max_normal_y))
    if len(ok) == 0:
        raise ActionError("no tool surface point faces the probe arm")
    order = rng.permutation(ok)
    bins = np.zeros(len(order))
    if previous_normals:
        bins = np.round((nrm[order] @ np.asarray(previous_normals).T).max(axis=1), 1)
        order, bins = order[np.argsort(bins, kind="stable")], np.sort(bins, kind="stable")
    # try sequence: up to tries_per_bin / 4 points of each bin in bin order, then every remaining point in bin order
    per_bin = max(1, tries_per_bin // 4)
    rank_in_bin = np.zeros(len(order), dtype=np.int64)
    for b in np.unique(bins):
        members = np.flatnonzero(bins == b)
        rank_in_bin[members] = np.arange(len(members))
    sequence = np.concatenate([order[rank_in_bin < per_bin], order[rank_in_bin >= per_bin]])
    tries, best = 0, np.inf
    for idx in sequence:
        for roll in (0.0, np.pi / 2, -np.pi / 2, np.pi):
            q, err = sim.solve_ik(sim.probe_target(pts[idx], nrm[idx], roll))
            tries += 1
            best = min(best, err)
            if err <= max_ik_error:
                return PokeAction(pts[idx], nrm[idx], q, err)
        if tries >= max_tries:
            break
    msg = f"no reachable poke among {len(ok)} candidate points ({tries} IK attempts, best residual {best:.4f} m)"
    if not np.isfinite(best):
        msg += ": every target was outside the probe arm's joint limits or orientation reach"
    raise ActionError(msg)


def plan_named_action(sim: PandaSim, point_obj: Array, normal_out_obj: Array, max_ik_error: float = 1e-3) -> PokeAction:
    """Plan a poke at a given tool point and outward normal (object frame); raises ``ActionError`` if unreachable."""
    normal = np.asarray(normal_out_obj, dtype=np.float64)
    normal = normal / np.linalg.norm(normal)
    best = np.inf
    for roll in (0.0, np.pi / 2, -np.pi / 2, np.pi):
        q, err = sim.solve_ik(sim.probe_target(np.asarray(point_obj, dtype=np.float64), normal, roll))
        if err <= max_ik_error:
            return PokeAction(np.asarray(point_obj, dtype=np.float64), normal, q, err)
        best = min(best, err)
    raise ActionError(f"named poke at {np.round(point_obj, 4).tolist()} unreachable (best residual {best:.4f} m)")


def plan_actions(sim: PandaSim, n: int, rng: np.random.Generator) -> list[PokeAction]:
    """``n`` reachable pokes with spread normals (see ``plan_action``)."""
    actions: list[PokeAction] = []
    for _ in range(n):
        actions.append(plan_action(sim, rng, [a.normal_obj for a in actions]))
    return actions


def run_pokes(sim: PandaSim, actions: list[PokeAction], on_sample: object = None) -> None:
    """Execute ``actions`` one after another at the control rate (``on_sample(sim)`` after every control step)."""
    for action in actions:
        sim.start_poke(action.point_obj, action.normal_obj, action.q_target, action.ik_error_m)
        while sim.busy:
            sim.step_control()
            if callable(on_sample):
                on_sample(sim)
