"""What the poke planner asks of the simulation (``actions.py``), a mixin of ``PandaSim``.

Tool presentations, poses at other joint targets, probe targets, IK, surface samples: kept apart so ``sim.py``
holds the physics.

These read the truth (the true grasps and meshes): the simulator's planner uses them, the estimator never does.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.probe_pose import probe_ee_target, support_point
from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from multiscope_estimator.core.sensing.kinematics import wrist_presentations
from panda_sim_bridge.core.config import SimConfig
from panda_sim_bridge.core.ik import ARM_INDICES, EE_LINK_INDEX, joint_limits, solve_ik
from panda_sim_bridge.core.kinematics import pose_matrix
from panda_sim_bridge.core.probe_geometry import flank_samples, penetration_depth

Array = NDArray[np.float64]


class PlannerViews:
    """The planner's views of a ``PandaSim`` (the attributes below are the simulation's)."""

    config: SimConfig
    rng: np.random.Generator
    meshes: list[trimesh.Trimesh]
    in_hand: list[Array]
    probe_tip_obj: Array
    _shadow: Any
    _client: Any
    arms: list[int]
    _shadow_arm: int
    _shadow_tool: int
    _targets: list[Array]
    _probe_samples: Array
    _probe_contact_points: Array | None

    def object_pose(self, i: int) -> Array:
        """(4, 4) world pose of object ``i`` (the simulation's)."""
        raise NotImplementedError

    def ee_pose(self, i: int) -> Array:
        """(4, 4) world pose of arm ``i``'s EE (the simulation's)."""
        raise NotImplementedError

    def joint_positions(self, i: int) -> Array:
        """Arm ``i``'s 7 joint positions as they are (rad; no encoder noise)."""
        return np.array([s[0] for s in self._client.getJointStates(self.arms[i], ARM_INDICES)], dtype=np.float64)

    def tool_presentations(self) -> list[Array]:
        """Tool arm joint targets the planner may present the tool in (``wrist_presentations`` of its home)."""
        lower, upper = joint_limits(self._shadow, self._shadow_tool)
        return wrist_presentations(np.array(self.config.arms[0].home, dtype=np.float64), lower, upper)

    @property
    def tool_target(self) -> Array:
        """The tool arm's current joint target (7,), rad."""
        return self._targets[0].copy()

    @property
    def probe_joint_target(self) -> Array:
        """The probe arm's current joint target (7,), rad."""
        return self._targets[1].copy()

    def tool_pose_at(self, q_tool: Array) -> Array:
        """(4, 4) world pose of the tool object with the tool arm at ``q_tool`` (the grasp as it is now).

        At the current target it is the tool's pose now; elsewhere forward kinematics of the shadow tool arm (the
        arms sag by about 0.2 um under position control, SIM_FACTS, so the prediction is as good as a measurement).
        """
        if np.array_equal(np.asarray(q_tool), self._targets[0]):
            return self.object_pose(0)
        ee_T_obj = np.linalg.solve(self.ee_pose(0), self.object_pose(0))
        return self.tool_ee_at(q_tool) @ ee_T_obj

    def tool_ee_at(self, q_tool: Array) -> Array:
        """(4, 4) world pose of the tool arm's EE at ``q_tool``: now at the current target, else shadow-arm FK."""
        if np.array_equal(np.asarray(q_tool), self._targets[0]):
            return self.ee_pose(0)
        return self._shadow_fk(self._shadow_tool, q_tool)

    def probe_ee_at(self, q_probe: Array) -> Array:
        """(4, 4) world pose of the probe arm's EE at joint positions ``q_probe`` (forward kinematics, shadow arm)."""
        return self._shadow_fk(self._shadow_arm, q_probe)

    def _shadow_fk(self, body: int, q: Array) -> Array:
        for j, qj in zip(ARM_INDICES, q, strict=True):
            self._shadow.resetJointState(body, j, float(qj))
        st = self._shadow.getLinkState(body, EE_LINK_INDEX, computeForwardKinematics=True)
        return pose_matrix(st[4], st[5])

    def probe_target(
        self,
        point_obj: Array,
        normal_out_obj: Array,
        roll: float,
        probe_contact: tuple[Array, Array] | None = None,
        w_T_tool: Array | None = None,
    ) -> Array:
        """The probe EE pose touching ``point_obj`` (``probe_geometry.probe_ee_target``), the tool as now by default."""
        w_T_tool = self.object_pose(0) if w_T_tool is None else w_T_tool
        ee_T_probe = se2_to_matrix(self.in_hand[1])
        return probe_ee_target(w_T_tool, point_obj, normal_out_obj, roll, self.probe_tip_obj, ee_T_probe, probe_contact)

    def probe_lead_obj(self, lead_ee: Array) -> Array:
        """A direction in the probe arm's EE frame (``lead_ee``, unit) in the probe's frame, by its true grasp."""
        return np.asarray(se2_to_matrix(self.in_hand[1])[:3, :3].T @ lead_ee, dtype=np.float64)

    def probe_support(self, outward: Array) -> Array:
        """The probe's point (probe frame) furthest along ``outward`` (``probe_geometry.support_point``)."""
        return support_point(self.meshes[1], self.probe_tip_obj, outward)

    def probe_penetration(self, w_T_probe_ee: Array, point_obj: Array, w_T_tool: Array | None = None) -> float:
        """Deepest penetration (m) of the probe into the tool at a probe EE pose, ignoring 3 mm around the contact.

        Collisions between the objects are disabled (pokes are applied forces), so a poke whose probe body would pass
        through the tool elsewhere must be rejected by the planner: its data would contradict the geometry.
        """
        w_T_probe = w_T_probe_ee @ se2_to_matrix(self.in_hand[1])
        tool_T_probe = np.linalg.solve(self.object_pose(0) if w_T_tool is None else w_T_tool, w_T_probe)
        return penetration_depth(self.meshes[0], self._probe_samples, tool_T_probe, point_obj)

    def probe_flank(self, n: int) -> tuple[Array, Array]:
        """Up to ``n`` probe flank points and outward normals (``probe_geometry.flank_samples``), probe frame."""
        return flank_samples(self.meshes[1], self.probe_tip_obj, n, int(self.rng.integers(2**31)))

    def solve_ik(self, w_T_ee: Array, seeds: int = 5) -> tuple[Array, float]:
        """IK of the probe arm for an EE pose on the shadow robot (``core.ik``); joints (7,) and residual (m)."""
        return solve_ik(self._shadow, self._shadow_arm, w_T_ee, self.config.arms[1].home, seeds)

    def tool_surface(self, n: int) -> tuple[Array, Array]:
        """``n`` random tool surface points and outward normals (object frame), sampled by the sim itself."""
        pts, face = trimesh.sample.sample_surface(self.meshes[0], n, seed=int(self.rng.integers(2**31)))
        return np.asarray(pts, dtype=np.float64), np.asarray(self.meshes[0].face_normals[face], dtype=np.float64)

    @property
    def probe_contact_points(self) -> Array:
        """The probe's vertices and 2000 even surface samples (probe frame): what meets the tool first (swept)."""
        if self._probe_contact_points is None:
            samples, _ = trimesh.sample.sample_surface_even(self.meshes[1], 2000, seed=1)
            self._probe_contact_points = np.vstack([self.meshes[1].vertices, samples]).astype(np.float64)
        return self._probe_contact_points
