"""Poking actions (paper Sec. V-A): sample a reachable tool surface point and normal, plan the probe arm by IK.

The tool arm may present the tool turned (``PandaSim.tool_presentations``: the wrist turned by pi), so that the
probe reaches the tool's other side: pokes from opposite directions are what make the tool's x and rotation
observable (issue 13; the paper's remedy is pokes "on a different face"). A point qualifies, in a presentation,
when its outward normal faces the probe arm's base (``min_facing``), it lies on the object's rim
rather than its flat sides (|normal y| at most ``max_normal_y``: a push along the finger axis can sit anywhere on a
flat side and says little), clear of the gripper (object z above ``min_z``), and the probe arm reaches the target
pose within ``max_ik_error``; every draw is capped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.policy.ranked import with_shifted_lines
from panda_sim_bridge.core.observability import Observability, PokeGeometry, observability
from panda_sim_bridge.core.raycast import facing_against, first_hit
from panda_sim_bridge.core.sim import PandaSim

Array = NDArray[np.float64]


class ActionError(RuntimeError):
    """No reachable poke was found within the capped number of tries."""


@dataclass(frozen=True)
class PokeAction:
    """A planned poke: tool point and outward normal (tool object frame, m), probe arm joint target (7, rad).

    ``probe_point`` is where the probe touches (probe frame, m): its tip, or a point on its flank.
    """

    point_obj: Array
    normal_obj: Array
    q_target: Array
    ik_error_m: float
    probe_point: Array | None = None
    q_tool: Array | None = None  # the tool arm's joint target for this poke (a presentation); None: where it is
    approach_obj: Array | None = None  # a commanded line's direction (unit, tool frame); None: the inward normal
    # the probe arm's joint path (k, 7) of the approach, ending at ``q_target``; None: straight there in joint space
    approach_path: Array | None = None
    approach_s: float = 0.0  # the approach's duration where longer than the simulator's (a commanded path's), s


MAX_PENETRATION_M = 5e-4  # deepest the probe may pass into the tool away from the contact (the estimator's L_P)
TURN_TOOL = True  # the planner may turn the tool between pokes (``plan_action``)
MAX_WORST_STD_M = 1e-3  # a sequence whose tool is less observable than this (linearised std, m) is re-planned
MAX_SEQUENCE_ATTEMPTS = 4
FLANK_EVERY = 0  # every FLANK_EVERY-th poke of a planned sequence touches with the probe's flank (0: tip only)
# a recommended line that misses (``plan_first_line_action``) is retried shifted by these offsets (m), for the best
# LINE_SWEEP_FIRST line, once LINE_SWEEP_AFTER pokes were made: the estimate is then often a few cm off in a wrong
# mode, its lines miss, and the next lines down the ranking were all onto the handle's flanks (two of 20 tuning
# trials locked 3-4 cm off); see multiscope_estimator PolicyConfig.design_particles for the tuning
LINE_SWEEP_M = (0.01, -0.01, 0.02, -0.02, 0.03, -0.03)
LINE_SWEEP_FIRST = 1
LINE_SWEEP_AFTER = 2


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
    flank: bool = False,
    turn_tool: bool = TURN_TOOL,
) -> PokeAction:
    """Sample tool points until one is reachable; raises ``ActionError`` after ``max_tries`` IK attempts.

    Candidates whose normals differ most from ``previous_normals`` are tried first (a poke along an already poked
    direction adds little: shifting both objects along the line of action leaves every wrench unchanged). The
    candidates are binned by that similarity (0.1 steps) and at most ``tries_per_bin`` IK attempts are spent in a
    bin before the next is tried: the most novel directions are often the ones the probe arm cannot reach, and a
    plain budget spent on them alone gave up on about 1 in 13 random grasps.

    ``turn_tool``: candidates come from every tool presentation (``PandaSim.tool_presentations``), a point with the
    presentation that turns it towards the probe arm; the action carries that presentation (``q_tool``). Off: the
    tool stays as it is and only its side facing the probe arm is poked.
    ``flank``: the probe touches with a point of its flank instead of its tip (``PandaSim.probe_flank``), so the
    wrench on the probe is not always along its own axis (a tip poke never sees a probe shift along that axis).
    Every plan is checked for the probe passing through the tool away from the contact (``MAX_PENETRATION_M``).
    """
    presentations = sim.tool_presentations() if turn_tool else [sim.tool_target]
    poses = [sim.tool_pose_at(q) for q in presentations]
    towards_probe = np.asarray(sim.config.arms[1].base_xyz) - poses[0][:3, 3]
    towards_probe[2] = 0.0
    towards_probe /= np.linalg.norm(towards_probe)
    pts, nrm = sim.tool_surface(2000)
    rim = (pts[:, 2] > min_z) & (np.abs(nrm[:, 1]) <= max_normal_y)
    # candidates: (surface sample, presentation) pairs whose normal faces the probe arm in that presentation
    cand = np.concatenate(
        [
            np.stack([ok, np.full(len(ok), k)], axis=1)
            for k, w_T_tool in enumerate(poses)
            for ok in [np.flatnonzero(rim & ((w_T_tool[:3, :3] @ nrm.T).T @ towards_probe > min_facing))]
        ]
    )
    if len(cand) == 0:
        raise ActionError("no tool surface point faces the probe arm")
    cand = cand[rng.permutation(len(cand))]
    bins = np.zeros(len(cand))
    if previous_normals:
        bins = np.round((nrm[cand[:, 0]] @ np.asarray(previous_normals).T).max(axis=1), 1)
        cand, bins = cand[np.argsort(bins, kind="stable")], np.sort(bins, kind="stable")
    # try sequence: up to tries_per_bin / 4 points of each bin in bin order, then every remaining point in bin order
    per_bin = max(1, tries_per_bin // 4)
    rank_in_bin = np.zeros(len(cand), dtype=np.int64)
    for b in np.unique(bins):
        members = np.flatnonzero(bins == b)
        rank_in_bin[members] = np.arange(len(members))
    sequence = np.concatenate([cand[rank_in_bin < per_bin], cand[rank_in_bin >= per_bin]])
    contacts: list[tuple[Array, Array] | None] = [None]
    if flank:
        fp, fn = sim.probe_flank(3 * len(sequence))
        contacts = [(fp[i], fn[i]) for i in range(len(fp))] or [None]
    tries, best, pierced = 0, np.inf, 0
    for k, (idx, pres) in enumerate(sequence):
        contact = contacts[k % len(contacts)]
        for roll in (0.0, np.pi / 2, -np.pi / 2, np.pi):
            target = sim.probe_target(pts[idx], nrm[idx], roll, contact, poses[pres])
            q, err = sim.solve_ik(target)
            tries += 1
            best = min(best, err)
            if err <= max_ik_error:
                if sim.probe_penetration(target, pts[idx], poses[pres]) > MAX_PENETRATION_M:
                    pierced += 1
                    continue
                probe_point = sim.probe_tip_obj if contact is None else contact[0]
                q_tool = presentations[pres] if turn_tool else None
                return PokeAction(pts[idx], nrm[idx], q, err, np.asarray(probe_point), q_tool)
        if tries >= max_tries:
            break
    msg = (
        f"no reachable poke among {len(cand)} candidate points ({tries} IK attempts, best residual {best:.4f} m, "
        f"{pierced} reachable but through the tool)"
    )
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


def plan_line_action(
    sim: PandaSim,
    point_ee: Array,
    approach_ee: Array,
    standoff: float = 0.03,
    max_ik_error: float = 1e-3,
    min_incidence_cos: float = 0.7,
    q_tool: Array | None = None,
    lead_ee: Array | None = None,
) -> PokeAction:
    """The poke a real cell makes of a recommended line: through ``point_ee`` along ``approach_ee`` (tool EE frame).

    The probe moves along the line until it touches, so the contact is where the line meets the true tool, not
    where the estimate believed it; raises ``ActionError`` if the line misses the tool or is unreachable.
    ``q_tool``: the tool presentation to poke it in (``PandaSim.tool_presentations``); None: the tool as it is.
    ``lead_ee`` (unit, the probe arm's EE frame; ``NextPoke.probe_lead``): the cell holds it along the approach, so
    the probe leads with its point farthest along it, a point of its rounded tip turned from its end; None: the
    tip's end, the probe's axis along the push. The probe stays in the arms' plane (turned by pi about the push,
    not by pi/2, when it leads).
    """
    q = sim.tool_target if q_tool is None else q_tool
    w_T_tool, w_t_ee = sim.tool_pose_at(q), sim.tool_ee_at(q)
    obj_t_w = np.linalg.inv(w_T_tool)
    start_w = w_t_ee[:3, :3] @ (np.asarray(point_ee) - standoff * np.asarray(approach_ee)) + w_t_ee[:3, 3]
    direction_w = w_t_ee[:3, :3] @ np.asarray(approach_ee)
    origin = obj_t_w[:3, :3] @ start_w + obj_t_w[:3, 3]
    direction = obj_t_w[:3, :3] @ direction_w
    hit = first_hit(sim.meshes[0], origin, direction)
    if hit is None:
        raise ActionError("the recommended line misses the tool")
    point = hit[0]
    normal = facing_against(np.asarray(sim.meshes[0].face_normals[hit[1]], dtype=np.float64), direction)
    if -(normal @ direction) < min_incidence_cos:
        raise ActionError("the recommended line meets the tool obliquely (the probe would slide off an edge)")
    best = np.inf
    contact: tuple[Array, Array] | None = None
    rolls: tuple[float, ...] = (0.0, np.pi / 2, -np.pi / 2, np.pi)
    if lead_ee is not None:
        outward = sim.probe_lead_obj(np.asarray(lead_ee, dtype=np.float64))
        contact, rolls = (sim.probe_support(outward), outward), (0.0, np.pi)
    for roll in rolls:
        target = sim.probe_target(point, normal, roll, contact, w_T_tool)
        q, err = sim.solve_ik(target)
        best = min(best, err)
        if err <= max_ik_error and sim.probe_penetration(target, point, w_T_tool) <= MAX_PENETRATION_M:
            touch = np.asarray(sim.probe_tip_obj) if contact is None else contact[0]
            return PokeAction(point, normal, q, err, touch, q_tool, direction / np.linalg.norm(direction))
    raise ActionError(f"the recommended poke is unreachable or passes through the tool (best residual {best:.4f} m)")


def plan_first_line_action(
    sim: PandaSim,
    points_ee: Array,
    approaches_ee: Array,
    turn_tool: bool = False,
    sweep_m: tuple[float, ...] = (),
    sweep_first: int = 0,
    lead_ee: Array | None = None,
) -> PokeAction | None:
    """``plan_line_action`` of the first reachable line of a ranking (best first); None when none is.

    ``turn_tool``: a line the probe cannot reach with the tool as it is may be poked with the tool turned
    (``PandaSim.tool_presentations``), so a recommendation on the tool's far side is executed, not skipped.
    ``sweep_m``: where one of the first ``sweep_first`` lines misses, the cell tries it again shifted by these
    offsets (m, across the approach in the tool's plane, the EE x-z plane) before the next line, as a guarded move
    that found nothing is retried beside itself: the recommended direction is kept where the estimate is off.
    ``lead_ee``: ``plan_line_action``'s; where a line cannot be poked so it is poked with the tip's end.
    """
    current = sim.tool_target
    others = [q for q in sim.tool_presentations() if not np.allclose(q, current)] if turn_tool else []
    points, approaches, _ = with_shifted_lines(points_ee, approaches_ee, sweep_m, sweep_first)
    for point, approach in zip(points, approaches, strict=True):
        for q_tool in [None, *others]:
            for lead in (lead_ee, None) if lead_ee is not None else (None,):
                try:
                    return plan_line_action(sim, point, approach, q_tool=q_tool, lead_ee=lead)
                except ActionError:
                    continue
    return None


def plan_actions(
    sim: PandaSim,
    n: int,
    rng: np.random.Generator,
    flank_every: int = 0,
    turn_tool: bool = TURN_TOOL,
    previous_normals: list[Array] | None = None,
) -> list[PokeAction]:
    """``n`` reachable pokes with spread normals (see ``plan_action``), planned against the presentations they use.

    Every ``flank_every``-th one (the 2nd, 4th, ...) touches with the probe's flank when it can (else its tip);
    ``flank_every = 0``: tip pokes only. ``previous_normals``: of pokes already made (novelty counts them too).
    """
    actions: list[PokeAction] = []
    for k in range(n):
        previous = [*(previous_normals or []), *(a.normal_obj for a in actions)]
        flank = flank_every > 0 and k % flank_every == flank_every - 1
        try:
            actions.append(plan_action(sim, rng, previous, flank=flank, turn_tool=turn_tool))
        except ActionError:
            if not flank:
                raise
            actions.append(plan_action(sim, rng, previous, turn_tool=turn_tool))
    return actions


@dataclass(frozen=True)
class PlannedSequence:
    """Planned pokes, the observability of the whole sequence and how many sequences were planned to get it."""

    actions: list[PokeAction]
    observability: Observability
    attempts: int


def plan_sequence(
    sim: PandaSim,
    n: int,
    rng: np.random.Generator,
    turn_tool: bool = TURN_TOOL,
    max_worst_std_m: float = MAX_WORST_STD_M,
    max_attempts: int = MAX_SEQUENCE_ATTEMPTS,
    previous: list[PokeAction] | None = None,
    flank_every: int = FLANK_EVERY,
) -> PlannedSequence:
    """``plan_actions``, re-planned while the sequence is degenerate (issue 13).

    A sequence is degenerate when the tool's least observable direction (``core.observability``, the probe
    marginalised, with the pokes already made, ``previous``) has a standard deviation above ``max_worst_std_m``
    (the hex key's pokes on one flat flank leave its slide along it free); up to ``max_attempts`` sequences are
    planned and the best kept. ``attempts`` says how many were planned.
    """
    done = list(previous or [])
    normals = [a.normal_obj for a in done]
    best: PlannedSequence | None = None
    for attempt in range(1, max_attempts + 1):
        actions = plan_actions(sim, n, rng, flank_every, turn_tool, normals)
        obs = sequence_observability(sim, [*done, *actions])
        if best is None or obs.tool_worst_std_m < best.observability.tool_worst_std_m:
            best = PlannedSequence(actions, obs, attempt)
        if obs.tool_worst_std_m <= max_worst_std_m:
            break
    assert best is not None
    return PlannedSequence(best.actions, best.observability, attempt)


def poke_geometry(sim: PandaSim, action: PokeAction) -> PokeGeometry:
    """The planned geometry of ``action``: both EE poses at contact, the approach along the inward normal."""
    q_tool = sim.tool_target if action.q_tool is None else action.q_tool
    approach = -(sim.tool_pose_at(q_tool)[:3, :3] @ action.normal_obj)
    probe_point = sim.probe_tip_obj if action.probe_point is None else action.probe_point
    return PokeGeometry(
        sim.tool_ee_at(q_tool), sim.probe_ee_at(action.q_target), approach / np.linalg.norm(approach), probe_point
    )


def sequence_observability(sim: PandaSim, actions: list[PokeAction]) -> Observability:
    """``observability`` of a planned sequence at the simulation's true grasps (``core.observability``)."""
    pokes = [poke_geometry(sim, a) for a in actions]
    return observability(sim.meshes[0], (sim.in_hand[0], sim.in_hand[1]), pokes)


def run_pokes(sim: PandaSim, actions: list[PokeAction], on_sample: object = None) -> None:
    """Execute ``actions`` one after another at the control rate (``on_sample(sim)`` after every control step)."""
    for action in actions:
        start_poke(sim, action)
        while sim.busy:
            sim.step_control()
            if callable(on_sample):
                on_sample(sim)


def start_poke(sim: PandaSim, action: PokeAction) -> None:
    """Begin executing ``action`` (``PandaSim.start_poke``)."""
    sim.start_poke(
        action.point_obj,
        action.normal_obj,
        action.q_target,
        action.ik_error_m,
        action.q_tool,
        action.approach_obj,
        action.approach_path,
        action.approach_s,
    )
