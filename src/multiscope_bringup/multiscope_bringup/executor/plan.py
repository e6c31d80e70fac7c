"""A recommended poke planned from the estimates alone: the probe's approach, its guarded line and the checks.

The recommendation is a line in the tool arm's EE frame (``NextPoke``: a point where the estimate puts the tool's
surface, an approach direction) and a lead direction in the probe arm's EE frame. The cell knows its arms' joints,
its calibration (the arms' bases, the URDFs) and the two estimates, nothing else: the plan puts the *estimated*
probe's touching point (its support point along the lead, or its tip) on the line ``standoff_m`` before the
estimated surface, the lead held along the approach, and plans a straight guarded line from there to
``travel_m`` past the surface. Where the true tool is, the probe stops (the guarded move); if nothing stops it
the line ends and the poke is a miss. A recommendation on the tool's far side is planned with the tool arm's wrist
turned by pi (``wrist_presentations``). Refusals say why (unreachable, joint limits, outside the workspace box,
through the estimated tool).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from multiscope_bringup.executor.config import ExecutorConfig
from multiscope_bringup.executor.ik import solve_ik
from multiscope_estimator.core.geometry.objects import ObjectModel, tip_point
from multiscope_estimator.core.geometry.probe_pose import probe_ee_along, support_point
from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from multiscope_estimator.core.sensing.kinematics import ArmKinematics, wrist_presentations

Array = NDArray[np.float64]
MAX_ROTATION_ERROR_RAD = 1e-3
CONTACT_NEIGHBOURHOOD_M = 3e-3  # round the touching point the probe meets the tool: not a penetration
PROBE_SAMPLE_CELL_M = 2e-3  # the probe's surface samples for the clearance checks, thinned to one per 2 mm cube
MAX_JOINT_STEP_RAD = 0.05  # between waypoints 2 mm apart: more is a jump between IK branches (near a singularity)


class PlanError(RuntimeError):
    """No recommendation of the ranking could be planned; the message says why for each one tried."""


@dataclass(frozen=True)
class CellView:
    """What the cell knows when it plans: kinematics from its calibration, joints measured, the two estimates.

    ``tool_pose``, ``probe_pose``: the estimates (x m, z m, theta rad in each arm's EE frame); ``q_tool``,
    ``q_probe``: the arms' joint positions now (rad, the kinematics' joint order); ``probe_home``: where the probe
    arm returns between pokes.
    """

    tool_kin: ArmKinematics
    probe_kin: ArmKinematics
    tool: ObjectModel
    probe: ObjectModel
    tool_pose: Array
    probe_pose: Array
    q_tool: Array
    q_probe: Array
    probe_home: Array


@dataclass(frozen=True)
class PokePlan:
    """One planned poke (world frame from the cell's calibration; joints in rad, the kinematics' order).

    ``q_tool``: the tool arm's target (its presentation; ``turned``: the wrist turned by pi). ``line_q`` (n, 7) the
    probe arm along the guarded line from the standoff (row 0) to the line's end, at distances ``line_s`` (m)
    from the standoff; the estimate expects contact at ``expected_s``. ``start_w``, ``direction_w``: the line in
    the world (m, unit). ``rank``: the recommendation's place in the ranking; ``lead``: whether the probe leads
    with the recommended lead point (else its tip's end).
    """

    rank: int
    q_tool: Array
    turned: bool
    line_q: Array
    line_s: Array
    expected_s: float
    start_w: Array
    direction_w: Array
    lead: bool
    refusals: list[str] = field(default_factory=list)  # why the better-ranked recommendations were not planned

    def q_at(self, s: float) -> Array:
        """The probe arm's joints at distance ``s`` (m) along the line (linear between waypoints 2 mm apart)."""
        s = float(np.clip(s, self.line_s[0], self.line_s[-1]))
        return np.array([np.interp(s, self.line_s, self.line_q[:, j]) for j in range(self.line_q.shape[1])])


def plan_poke(
    points_ee: Array,
    approaches_ee: Array,
    lead_ee: Array | None,
    view: CellView,
    config: ExecutorConfig,
    first: int = 0,
) -> PokePlan:
    """The first recommendation from ``first`` on (best first) that plans; ``PlanError`` if none of ``candidates``.

    ``points_ee``, ``approaches_ee`` (n, 3): the ranking's lines in the tool EE frame; ``lead_ee``: the probe's
    lead (unit, probe EE frame) or None (the tip's end leads). Each is tried with the tool as it is, then turned;
    with the lead, then the tip's end.
    """
    refusals: list[str] = []
    lower, upper = view.tool_kin.limits
    presentations = wrist_presentations(np.asarray(view.q_tool, dtype=np.float64), lower, upper)
    last = min(len(points_ee), first + config.candidates)
    for rank in range(first, last):
        why: list[str] = []
        for k, q_tool in enumerate(presentations):
            for lead in (lead_ee, None) if lead_ee is not None else (None,):
                plan, reason = _plan_line(rank, points_ee[rank], approaches_ee[rank], lead, q_tool, view, config)
                if plan is not None:
                    return PokePlan(**{**plan.__dict__, "turned": k > 0, "refusals": refusals})
                why.append(reason)
        refusals.append(f"rank {rank}: " + "; ".join(dict.fromkeys(why)))
    if not refusals:
        raise PlanError(f"no recommendation from rank {first} on (the ranking has {len(points_ee)})")
    raise PlanError("no recommended poke can be made: " + " | ".join(refusals))


def _plan_line(
    rank: int,
    point_ee: Array,
    approach_ee: Array,
    lead_ee: Array | None,
    q_tool: Array,
    view: CellView,
    config: ExecutorConfig,
) -> tuple[PokePlan | None, str]:
    """One line with one tool presentation and one lead: the plan, or None and why not."""
    w_T_tee = view.tool_kin.fk(q_tool)
    approach = np.asarray(approach_ee, dtype=np.float64)
    direction = w_T_tee[:3, :3] @ (approach / np.linalg.norm(approach))
    surface_w = w_T_tee[:3, :3] @ np.asarray(point_ee, dtype=np.float64) + w_T_tee[:3, 3]
    ee_T_probe = se2_to_matrix(view.probe_pose)
    tip = tip_point(view.probe.mesh)
    contact: tuple[Array, Array] | None = None
    if lead_ee is not None:
        outward = ee_T_probe[:3, :3].T @ np.asarray(lead_ee, dtype=np.float64)
        contact = (support_point(view.probe.mesh, tip, outward), outward)
    w_T_obj_tool = w_T_tee @ se2_to_matrix(view.tool_pose)
    best = "unreachable"
    rolls = (0.0, np.pi) if contact is not None else (0.0, np.pi / 2, -np.pi / 2, np.pi)
    low, high = np.asarray(config.workspace_min), np.asarray(config.workspace_max)
    # the full standoff first; a line whose start the arm cannot reach (close to its own base) starts nearer
    for standoff in config.standoffs():
        start_w = surface_w - standoff * direction
        total = standoff + config.travel_m
        line_s = np.linspace(0.0, total, max(2, int(np.ceil(total / config.waypoint_m)) + 1))
        for roll in rolls:
            poses = [probe_ee_along(start_w + s * direction, direction, roll, tip, ee_T_probe, contact) for s in line_s]
            if any(np.any(p[:3, 3] < low) or np.any(p[:3, 3] > high) for p in poses):
                best = "outside the workspace box"
                continue
            why = _clearance(view, w_T_obj_tool, poses, line_s, ee_T_probe, surface_w, standoff, config.clearance_m)
            if why:
                best = why
                continue
            line_q, why = _line_joints(view, poses, config)
            if line_q is None:
                best = why
                continue
            plan = PokePlan(rank, q_tool, False, line_q, line_s, standoff, start_w, direction, contact is not None)
            return plan, ""
    return None, best


def _clearance(
    view: CellView,
    w_T_tool: Array,
    poses: list[Array],
    line_s: Array,
    ee_T_probe: Array,
    surface_w: Array,
    standoff_m: float,
    clearance_m: float,
) -> str:
    """Why the estimated probe would pass through the estimated tool on the way in ('' if it does not)."""
    samples = view.probe.thinned_surface_points(PROBE_SAMPLE_CELL_M)
    tool_T_w = np.linalg.inv(w_T_tool)
    surface_obj = tool_T_w[:3, :3] @ surface_w + tool_T_w[:3, 3]
    for pose, s in zip(poses, line_s, strict=True):
        if s > standoff_m:
            break
        tool_T_probe = tool_T_w @ pose @ ee_T_probe
        pts = samples @ tool_T_probe[:3, :3].T + tool_T_probe[:3, 3]
        depth = view.tool.sdf(pts)
        if s == 0.0 and float(depth.min()) < clearance_m:
            return f"the standoff is within {clearance_m * 1e3:.1f} mm of the estimated tool"
        far = np.linalg.norm(pts - surface_obj, axis=1) > CONTACT_NEIGHBOURHOOD_M
        if far.any() and float(depth[far].min()) < -clearance_m:
            return "the approach passes through the estimated tool"
    return ""


def _line_joints(view: CellView, poses: list[Array], config: ExecutorConfig) -> tuple[Array | None, str]:
    """The probe arm's joints (n, 7) along ``poses``, each seeded by the one before; None and why if unreachable."""
    q = np.asarray(view.probe_home, dtype=np.float64)
    rows: list[Array] = []
    for pose in poses:
        q, pos_err, rot_err = solve_ik(view.probe_kin, pose, q)
        if pos_err > config.max_ik_error_m or rot_err > MAX_ROTATION_ERROR_RAD:
            return None, f"unreachable (IK error {pos_err * 1e3:.2f} mm, {np.degrees(rot_err):.2f} deg)"
        if rows and float(np.max(np.abs(q - rows[-1]))) > MAX_JOINT_STEP_RAD:
            return None, "the line passes near a singularity (a joint jumps between waypoints)"
        rows.append(q)
    return np.asarray(rows), ""
