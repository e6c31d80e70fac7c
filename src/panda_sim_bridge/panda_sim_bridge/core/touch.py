"""Contact while the probe arm follows a commanded trajectory (``sim_node``'s controllers): where and how hard.

When a probe-arm trajectory is accepted, ``touch_on_path`` finds where the true probe would first touch the true
tool along it (``swept_contact``, segment by segment of the joint path, each segment a translation of the probe at
the segment's start orientation; the tool where it stands). From then on, each control step, ``touch_force`` gives
the contact force from how far the arms have carried the two rigid grasps (each EE with its object at its true
in-hand pose, the grasp springs' deflection left out) past that touch: a penalty ``stiffness * depth`` along the
friction model's direction (``contact.force_direction``: along the approach while it sticks, on the cone's edge
while it slides; mu 0: the inward normal). ``stiffness`` is the whole chain's (contact, both grasps, both arms'
servo): the grasp springs then deflect under that force, but do not feed back into it (quasi-static, so a 1 kHz
explicit step stays stable whatever the gains). Written here because pybullet's contact solver is what the paper's
authors found unpredictable, and the rest of the cell's contact model is this analytic one.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import trimesh
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from panda_sim_bridge.core.contact import force_direction
from panda_sim_bridge.core.swept_contact import first_contact

Array = NDArray[np.float64]
# the chain's stiffness (N/m): a stiff metal contact between two position-controlled arms. It sets how fast the force
# rises under a guarded move: at the executor's 1 mm/s, 20 N/s, so the force passes the estimator's 0.6 N onset within
# a few samples of the touch and the still window before it stays still (a soft chain's slow rise disarms it)
DEFAULT_STIFFNESS_N_PER_M = 20000.0
MAX_JOINT_STEP_RAD = 0.01  # the joint path's segments for the sweep, at most this apart on any joint
# a touch is local: past this depth (m), or this far (m) across the normal from its point, the probe is not in this
# contact (its surface plane extends everywhere; a probe that passed it elsewhere must not be pushed back)
MAX_DEPTH_M = 0.005
MAX_ACROSS_M = 0.005


class TouchSim(Protocol):
    """What ``touch_on_path`` reads of ``PandaSim``: meshes, grasps, the true FK."""

    meshes: list[trimesh.Trimesh]
    in_hand: list[Array]

    @property
    def probe_contact_points(self) -> Array:
        """The probe's vertices and surface samples (probe frame)."""

    def probe_ee_at(self, q_probe: Array) -> Array:
        """The probe arm's true EE pose (world, 4x4) at ``q_probe``."""

    def ee_pose(self, i: int) -> Array:
        """Arm ``i``'s EE pose (world, 4x4) now."""


@dataclass(frozen=True)
class Touch:
    """A touch the probe's path makes: on the tool (point, outward normal; tool frame), on the probe (probe frame)."""

    point_tool: Array
    normal_tool: Array
    point_probe: Array
    approach_tool: Array  # the probe's motion there (unit, tool frame)


def densified(path_q: Array, max_step: float = MAX_JOINT_STEP_RAD) -> Array:
    """``path_q`` (k, n) with points added so that no joint moves more than ``max_step`` (rad) between two."""
    rows = [path_q[0]]
    for a, b in itertools.pairwise(path_q):
        k = max(1, int(np.ceil(float(np.max(np.abs(b - a))) / max_step)))
        rows += [a + (b - a) * (i / k) for i in range(1, k + 1)]
    return np.asarray(rows, dtype=np.float64)


def touch_on_path(sim: TouchSim, path_q: Array) -> Touch | None:
    """The first touch of the true probe along the probe arm's joint path ``path_q`` (k, 7); None: none."""
    w_T_tool = sim.ee_pose(0) @ se2_to_matrix(sim.in_hand[0])
    tool_T_w = np.linalg.inv(w_T_tool)
    ee_T_probe = se2_to_matrix(sim.in_hand[1])
    poses = [tool_T_w @ sim.probe_ee_at(q) @ ee_T_probe for q in densified(np.asarray(path_q, dtype=np.float64))]
    points = sim.probe_contact_points
    probe_centre = points.mean(axis=0)
    reach = float(np.max(np.linalg.norm(points - probe_centre, axis=1)))
    tool_centre = np.asarray(sim.meshes[0].bounding_sphere.primitive.center, dtype=np.float64)
    reach += float(sim.meshes[0].bounding_sphere.primitive.radius)
    for a, b in itertools.pairwise(poses):
        move = b[:3, 3] - a[:3, 3]
        length = float(np.linalg.norm(move))
        if length < 1e-9:
            continue
        # a segment whose bounding spheres never meet cannot touch (most of a free move): no ray casts
        ca = a[:3, :3] @ probe_centre + a[:3, 3]
        along = float(np.clip((tool_centre - ca) @ move / (length * length), 0.0, 1.0))
        if float(np.linalg.norm(ca + along * move - tool_centre)) > reach:
            continue
        d = move / length
        c = first_contact(sim.meshes[0], sim.meshes[1], sim.probe_contact_points, a, d, length)
        if c is None:
            continue
        moved = a.copy()
        moved[:3, 3] += c.distance_m * d
        point_probe = np.linalg.solve(moved, np.append(c.point_tool, 1.0))[:3]
        return Touch(c.point_tool, c.normal_tool, point_probe, d)
    return None


def touch_force(
    touch: Touch, sim: TouchSim, mu: float, stiffness: float = DEFAULT_STIFFNESS_N_PER_M
) -> tuple[Array, Array] | None:
    """The contact force now: (point on the tool, world; force on the tool, N, world); None where they do not touch."""
    w_T_tool = sim.ee_pose(0) @ se2_to_matrix(sim.in_hand[0])
    w_T_probe = sim.ee_pose(1) @ se2_to_matrix(sim.in_hand[1])
    rot = w_T_tool[:3, :3]
    n = rot @ touch.normal_tool
    on_tool = rot @ touch.point_tool + w_T_tool[:3, 3]
    on_probe = w_T_probe[:3, :3] @ touch.point_probe + w_T_probe[:3, 3]
    gap = on_tool - on_probe
    depth = float(n @ gap)  # how far the probe's point is past the tool's surface
    if depth <= 0.0 or depth > MAX_DEPTH_M or float(np.linalg.norm(gap - depth * n)) > MAX_ACROSS_M:
        return None
    direction, _ = force_direction(rot @ touch.approach_tool, n, mu)
    normal_part = max(float(-(direction @ n)), 1e-6)
    return on_tool, np.asarray(direction * stiffness * depth / normal_part, dtype=np.float64)
