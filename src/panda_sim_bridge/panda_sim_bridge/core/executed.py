"""A commanded poke as the simulated cell executes it: the joints it was sent, stopped where the true objects meet.

The command is what a real cell's controllers get (``multiscope_bringup.executor``: the tool arm's target and the
probe arm's joint waypoints of a guarded straight line); nothing in it is the truth. The simulator then moves its
true arms (the probe arm's base where it truly stands) with the objects at their true grasps, and the contact is
where they first touch along the line (``swept_contact``), whatever part of either touches: the tool's true
surface and normal there, the probe's orientation as commanded. No contact before the line ends is a miss.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from panda_sim_bridge.core.actions import PokeAction
from panda_sim_bridge.core.sim import PandaSim
from panda_sim_bridge.core.swept_contact import first_contact

Array = NDArray[np.float64]


def execute_line(sim: PandaSim, q_tool: Array, line_q: Array, approach_s: float = 0.0) -> PokeAction | None:
    """The poke ``sim`` makes of a commanded guarded line; None: a miss (the line ended before any contact).

    ``q_tool`` (7,): the tool arm's target; ``line_q`` (n, 7): the probe arm's joints along the line (straight
    in the cell's calibrated world, so straight in the true world too: the calibration residual is rigid);
    ``approach_s``: how long the command takes to get there (s; the simulator's own approach where that is longer).
    """
    rows = np.asarray(line_q, dtype=np.float64)
    start, end = sim.probe_ee_at(rows[0]), sim.probe_ee_at(rows[-1])
    move = end[:3, 3] - start[:3, 3]
    length = float(np.linalg.norm(move))
    w_T_tool = sim.tool_pose_at(np.asarray(q_tool, dtype=np.float64))
    tool_T_w = np.linalg.inv(w_T_tool)
    tool_T_probe = tool_T_w @ start @ se2_to_matrix(sim.in_hand[1])
    direction = tool_T_w[:3, :3] @ (move / length)
    contact = first_contact(sim.meshes[0], sim.meshes[1], sim.probe_contact_points, tool_T_probe, direction, length)
    if contact is None:
        return None
    at = contact.distance_m / length * (len(rows) - 1)  # the waypoints are evenly spaced along the line
    k = int(np.floor(at))
    q_contact = rows[k] + (at - k) * (rows[min(k + 1, len(rows) - 1)] - rows[k])
    moved = tool_T_probe.copy()
    moved[:3, 3] += contact.distance_m * direction
    probe_point = np.linalg.solve(moved, np.append(contact.point_tool, 1.0))[:3]
    return PokeAction(
        contact.point_tool,
        contact.normal_tool,
        q_contact,
        0.0,
        probe_point,
        np.asarray(q_tool, dtype=np.float64),
        direction,
        np.vstack([rows[: k + 1], q_contact]),
        approach_s,
    )
