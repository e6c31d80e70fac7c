"""``PandaSim``: two Pandas in pybullet (DIRECT), each holding an object rigidly at a ground-truth in-hand pose.

Wrench sensing follows the measured recommendation of ``shared/SIM_FACTS.md``: the object hangs on a JOINT_FIXED
constraint whose pivot is the EE (grasp-target) origin, and ``getConstraintState`` gives the wrench the object
transmits to the robot (force in world axes, torque about the pivot in the EE axes). That wrench contains the
object's weight and its real inertial load; the published value follows libfranka ("forces applied by the robot to
the environment are positive"), i.e. it is the negative of the load on the robot, expressed in the EE frame.
The estimator is not imported for any of this: pokes are ``applyExternalForce`` on both objects.
"""

from __future__ import annotations

import contextlib
from typing import Any

import numpy as np
import pybullet
import trimesh
from numpy.typing import NDArray
from pybullet_utils import bullet_client

from multiscope_estimator.core.geometry.objects import load_mesh, tip_point
from multiscope_estimator.core.geometry.se3 import se2_to_matrix
from panda_sim_bridge.core.cell_effects import CellEffects
from panda_sim_bridge.core.config import ArmConfig, PokeTiming, SimConfig
from panda_sim_bridge.core.contact import PokeContact, poke_contact
from panda_sim_bridge.core.coupled import base_matrix
from panda_sim_bridge.core.ik import ARM_INDICES, EE_LINK_INDEX, ee_jacobian
from panda_sim_bridge.core.kinematics import along_path, pose_matrix, quat_from_matrix
from panda_sim_bridge.core.records import ArmSample, PokeRecord
from panda_sim_bridge.core.sim_views import PlannerViews
from panda_sim_bridge.core.urdf import PANDA_URDF

Array = NDArray[np.float64]
FINGER_INDICES = [9, 10]
MOVABLE = ARM_INDICES + FINGER_INDICES
MOTOR_FORCES = [87.0] * 4 + [12.0] * 3


class PandaSim(PlannerViews):
    """Two Pandas on one table holding a tool (arm 0) and a probe (arm 1); see the module docstring."""

    def __init__(
        self,
        config: SimConfig,
        rng: np.random.Generator,
        gui: bool = False,
        cell_rng: np.random.Generator | None = None,
    ) -> None:
        """``cell_rng``: the draws of the fidelity's deviations (required unless ``config.fidelity`` is ideal)."""
        if cell_rng is None and not config.fidelity.is_ideal:
            raise ValueError("a simulation at fidelity other than ideal needs its cell_rng")
        self.config = config
        self.rng = rng
        self.cell = CellEffects(config.fidelity, cell_rng or np.random.default_rng(0), config.control_rate)
        self._gui = gui
        self._client: Any = bullet_client.BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
        self._shadow: Any = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)  # IK without touching arms
        c = self._client
        c.setGravity(0, 0, -9.81)
        c.setTimeStep(1.0 / config.physics_rate)
        self.arms = [self._load_arm(c, a) for a in config.arms]
        self._shadow_arm = self._load_arm(self._shadow, config.arms[1])
        self._shadow_tool = self._load_arm(self._shadow, config.arms[0])  # FK
        # the estimator's loader (core.shapes); the objects as made where the fidelity says so (MeshTolerance)
        self.meshes = self.cell.meshes([load_mesh(config.tool), load_mesh(config.probe)])
        self.probe_tip_obj = tip_point(self.meshes[1])
        # probe surface samples for the planner's penetration check (``probe_penetration``), fixed per simulation
        samples, _ = trimesh.sample.sample_surface_even(self.meshes[1], 400, seed=0)
        self._probe_samples = np.asarray(samples, dtype=np.float64)
        self._probe_contact_points: Array | None = None
        self.in_hand = [np.array(config.tool_pose, dtype=np.float64), np.array(config.probe_pose, dtype=np.float64)]
        self._targets = [np.array(a.home, dtype=np.float64) for a in config.arms]
        for arm, home in zip(self.arms, self._targets, strict=True):
            for j, q in zip(ARM_INDICES, home, strict=True):
                c.resetJointState(arm, j, q)
        # No collisions between the arms (a collision would shove the tool arm and corrupt the contact geometry)
        for la, lb in np.ndindex(c.getNumJoints(self.arms[0]) + 1, c.getNumJoints(self.arms[1]) + 1):
            c.setCollisionFilterPair(self.arms[0], self.arms[1], int(la) - 1, int(lb) - 1, 0)
        self.objects = [self._attach(i) for i in range(2)]
        c.setCollisionFilterPair(self.objects[0], self.objects[1], -1, -1, 0)  # the probe passes into the tool
        self._steps = 0
        self._force: tuple[Array, Array] | None = None  # (point_w, force on tool_w) while in contact
        self._contact: tuple[PokeContact, int] | None = None  # this poke's contact and its first step
        self._offset = [np.zeros(6), np.zeros(6)]
        self._plan: list[tuple[int, Array | None]] = []  # (end step, joint target or None to hold)
        self._plan_start: tuple[int, Array] = (0, self._targets[1].copy())
        self.pokes: list[PokeRecord] = []
        self._pending: dict[str, Any] | None = None
        self._apply_targets()

    # ------------------------------------------------------------------------------------------- building
    @staticmethod
    def _load_arm(c: Any, arm: ArmConfig) -> int:
        orn = c.getQuaternionFromEuler([*arm.base_roll_pitch, arm.base_yaw])
        return int(c.loadURDF(str(PANDA_URDF), list(arm.base_xyz), orn, useFixedBase=True))

    def _attach(self, i: int) -> int:
        """Create object ``i`` at its in-hand pose and fix it to the EE with a constraint at the EE origin."""
        c, arm, mesh = self._client, self.arms[i], self.meshes[i]
        half_thickness = float(mesh.extents[1]) / 2.0
        for j in FINGER_INDICES:
            c.resetJointState(arm, j, half_thickness)
        # collision shape: the mesh's convex hull (object-object collisions are disabled; pokes are applied forces);
        # a visual shape only with a GUI (a user's 10^5-triangle mesh would cost seconds for nothing in DIRECT mode)
        hull = mesh.convex_hull.vertices.tolist()
        col = c.createCollisionShape(pybullet.GEOM_MESH, vertices=hull)
        vis = -1
        if self._gui:
            verts, idx = mesh.vertices.tolist(), mesh.faces.reshape(-1).tolist()
            vis = c.createVisualShape(pybullet.GEOM_MESH, vertices=verts, indices=idx)
        # inertia from the mesh: centre of mass of the solid when it is one, else of its surface
        com = np.asarray(mesh.center_mass if mesh.is_volume else mesh.centroid, dtype=np.float64)
        ee_T_obj = se2_to_matrix(self.in_hand[i])
        w_T_obj = self.ee_pose(i) @ ee_T_obj
        body = int(
            c.createMultiBody(
                baseMass=self.config.object_mass,
                baseCollisionShapeIndex=col,
                baseVisualShapeIndex=vis,
                basePosition=w_T_obj[:3, 3].tolist(),  # the link frame; its COM is at +com in it
                baseOrientation=quat_from_matrix(np.asarray(w_T_obj[:3, :3], dtype=np.float64)),
                baseInertialFramePosition=com.tolist(),
            )
        )
        # the constraint's child frame is relative to the base's inertial (COM) frame, where the origin is at -com
        obj_T_ee = np.linalg.inv(ee_T_obj)
        cid = c.createConstraint(
            arm, EE_LINK_INDEX, body, -1, pybullet.JOINT_FIXED, [0, 0, 0], parentFramePosition=[0, 0, 0],
            childFramePosition=(obj_T_ee[:3, 3] - com).tolist(),
            childFrameOrientation=quat_from_matrix(obj_T_ee[:3, :3]),
        )  # fmt: skip
        c.changeConstraint(cid, maxForce=1000)
        for other in self.arms:
            for link in range(-1, c.getNumJoints(other)):
                c.setCollisionFilterPair(other, body, link, -1, 0)
        self._cids = [*getattr(self, "_cids", []), cid]
        self._coms = [*getattr(self, "_coms", []), com]
        return body

    def settle(self, seconds: float) -> None:
        """Hold still for ``seconds`` (the arms sag into their position-control equilibrium after a reset)."""
        for _ in range(round(seconds * self.config.control_rate)):
            self.step_control()

    def world_T_base(self, i: int) -> Array:
        """(4, 4) world pose of arm ``i``'s base (URDF root) as configured (not pybullet's base: the root's COM)."""
        return base_matrix(self.config.arms[i])

    # ------------------------------------------------------------------------------------------- readouts
    @property
    def time_ns(self) -> int:
        """Simulation time, int ns."""
        return self._steps * (1_000_000_000 // self.config.physics_rate)

    def ee_pose(self, i: int) -> Array:
        """(4, 4) world pose of arm ``i``'s EE (grasp target) frame."""
        st = self._client.getLinkState(self.arms[i], EE_LINK_INDEX, computeForwardKinematics=True)
        return pose_matrix(st[4], st[5])

    def object_pose(self, i: int) -> Array:
        """(4, 4) world pose of object ``i``'s own (mesh) frame."""
        pos, orn = self._client.getBasePositionAndOrientation(self.objects[i])
        w_T_com = pose_matrix(pos, orn)
        out = w_T_com.copy()
        out[:3, 3] = w_T_com[:3, 3] - w_T_com[:3, :3] @ self._coms[i]
        return out

    def true_wrench_franka(self, i: int) -> Array:
        """Arm ``i``'s exact EE wrench in libfranka sign (no noise): minus the object's load on the robot."""
        state = self._client.getConstraintState(self._cids[i])
        rot = self.ee_pose(i)[:3, :3]
        force_on_robot_ee = rot.T @ np.asarray(state[:3], dtype=np.float64)
        torque_on_robot_ee = np.asarray(state[3:6], dtype=np.float64)  # EE axes, about the EE origin (the pivot)
        return -np.concatenate([force_on_robot_ee, torque_on_robot_ee])

    def sample(self, i: int) -> ArmSample:
        """Readout of arm ``i`` now, with the per-action offset and the sensor noise floor added."""
        c = self._client
        states = c.getJointStates(self.arms[i], MOVABLE)
        position, velocity = np.array([s[0] for s in states]), np.array([s[1] for s in states])
        exact = self.true_wrench_franka(i) + self._offset[i]
        if self.cell.wrench is not None:  # a Franka's estimate (WrenchSensing) instead of the ideal's white noise
            model = self.cell.wrench[i]
            jac = ee_jacobian(self._client, self.arms[i], position) if model.uses_jacobian else None
            wrench = model.measure(exact, position[:7], velocity[:7], self.cell.dt_s, jac)
        else:
            sf, st = self.config.noise_floor
            wrench = exact + np.concatenate([self.rng.normal(0, sf, 3), self.rng.normal(0, st, 3)])
        return ArmSample(
            position=self.cell.joints(position),
            velocity=velocity,
            effort=np.array([s[3] for s in states]),
            wrench_franka=wrench,
            w_T_ee=self.ee_pose(i),
        )

    # ------------------------------------------------------------------------------------------- stepping
    def _apply_targets(self) -> None:
        c = self._client
        for arm, target in zip(self.arms, self._targets, strict=True):
            c.setJointMotorControlArray(
                arm, ARM_INDICES, pybullet.POSITION_CONTROL, targetPositions=target.tolist(), forces=MOTOR_FORCES
            )

    def step_control(self) -> None:
        """Advance one control period: update the arms' joint targets (the poke plan), then run the physics substeps."""
        self._update_plan()
        self._apply_targets()
        if self._contact is not None and self.cell.moving_contact:
            self._force = self._contact_force(*self._contact)
        if self.cell.springs is not None:
            self._deflect_grasps()
        c = self._client
        for _ in range(self.config.substeps):
            if self._force is not None:
                point, f_tool = self._force
                c.applyExternalForce(self.objects[0], -1, f_tool.tolist(), point.tolist(), pybullet.WORLD_FRAME)
                c.applyExternalForce(self.objects[1], -1, (-f_tool).tolist(), point.tolist(), pybullet.WORLD_FRAME)
            c.stepSimulation()
            self._steps += 1

    def _update_plan(self) -> None:
        if self._pending is None:
            return
        p = self._pending
        s = self._steps
        if s < p["approach_end"]:
            a = (s - p["start"]) / max(1, p["approach_end"] - p["start"])
            ease = 0.5 - 0.5 * np.cos(np.pi * a)
            path = p["path"]
            self._targets[1] = (
                along_path(path, ease) if path is not None else p["q_from"] + ease * (p["q_to"] - p["q_from"])
            )
            self._targets[0] = p["qt_from"] + ease * (p["qt_to"] - p["qt_from"])
        elif s < p["contact_start"]:
            self._targets[1] = p["q_to"]
            self._targets[0] = p["qt_to"]
        elif s < p["contact_end"]:
            if self._force is None:
                self._start_contact(p)
        elif s < p["end"]:
            if self._force is not None:
                self._force, self._contact = None, None
                self._offset = [np.zeros(6), np.zeros(6)]
                p["contact_end_ns"] = self.time_ns
                self._slip()
            a = (s - p["contact_end"]) / max(1, p["end"] - p["contact_end"])
            self._targets[1] = p["q_to"] + (0.5 - 0.5 * np.cos(np.pi * a)) * (p["q_home"] - p["q_to"])
        else:
            self._targets[1] = p["q_home"]
            self.pokes.append(
                PokeRecord(
                    index=len(self.pokes),
                    start_ns=p["start_ns"],
                    contact_start_ns=p["contact_start_ns"],
                    contact_end_ns=p["contact_end_ns"],
                    end_ns=self.time_ns,
                    point_w=p["point_w"],
                    normal_w=p["normal_w"],
                    ik_error_m=p["ik_error"],
                )
            )
            self._pending = None

    def _start_contact(self, p: dict[str, Any]) -> None:
        w_T_tool = self.object_pose(0)
        p["point_w"] = w_T_tool[:3, :3] @ p["point_obj"] + w_T_tool[:3, 3]
        p["normal_w"] = w_T_tool[:3, :3] @ p["normal_obj"]
        approach = p["approach_obj"]
        approach_w = None if approach is None else w_T_tool[:3, :3] @ approach
        contact = poke_contact(
            self.config.fidelity.friction, self.cell.mu, p["normal_w"], approach_w, self.config.force, self.cell.rng
        )
        f_tool = contact.direction_w * contact.threshold_n  # the probe pushes into the tool; ideal: -F n
        self._contact = (contact, self._steps)
        self._force = self._contact_force(contact, self._steps) if self.cell.moving_contact else (p["point_w"], f_tool)
        p["contact_start_ns"] = self.time_ns
        n = self.config.noise_percent / 100.0
        if n > 0:
            for i, f_w in enumerate((f_tool, -f_tool)):  # per-action offset, paper Sec. V-C
                w_T_ee = self.ee_pose(i)
                r = np.linalg.solve(w_T_ee, np.append(p["point_w"], 1.0))[:3]
                f_ee = w_T_ee[:3, :3].T @ f_w
                t_ee = np.cross(r, f_ee)
                self._offset[i] = np.concatenate(
                    [self.rng.normal(0, n * np.linalg.norm(f_ee), 3), self.rng.normal(0, n * np.linalg.norm(t_ee), 3)]
                )

    def _contact_force(self, contact: PokeContact, first_step: int) -> tuple[Array, Array]:
        """Where (world) and what (N, on the tool, world) the contact force is now: the point moves with the tool."""
        p = self._pending
        assert p is not None
        w_T_tool = self.object_pose(0)
        point = w_T_tool[:3, :3] @ p["point_obj"] + w_T_tool[:3, 3]
        t_s = (self._steps - first_step) / self.config.physics_rate
        return point, contact.force_on_tool(t_s, self.config.fidelity.friction.ramp_s)

    def _deflect_grasps(self) -> None:
        """Each compliant grasp (``cell_effects.GraspSpring``) deflected by its object's contact load, for a step."""
        assert self.cell.springs is not None
        for i, spring in enumerate(self.cell.springs):
            load = np.zeros(6)
            if self._force is not None:
                point, f_tool = self._force
                w_T_ee = self.ee_pose(i)
                f_ee = w_T_ee[:3, :3].T @ (f_tool if i == 0 else -f_tool)
                r_ee = w_T_ee[:3, :3].T @ (point - w_T_ee[:3, 3])
                load = np.r_[f_ee, np.cross(r_ee, f_ee)]
            self._set_grasp(i, spring.step(load, self.cell.dt_s) @ se2_to_matrix(self.in_hand[i]))

    def _set_grasp(self, i: int, ee_T_obj: Array) -> None:
        """Hold object ``i`` at ``ee_T_obj`` in its gripper from now on (its constraint's child frame)."""
        obj_T_ee = np.linalg.inv(ee_T_obj)
        self._client.changeConstraint(
            self._cids[i],
            jointChildPivot=(obj_T_ee[:3, 3] - self._coms[i]).tolist(),
            jointChildFrameOrientation=quat_from_matrix(obj_T_ee[:3, :3]),
            maxForce=1000,
        )

    def _slip(self) -> None:
        """The ``slip`` fault after a poke: the grasps as they now are (``CellEffects.slip``)."""
        slipped = self.cell.slip(len(self.pokes), self.in_hand)
        for i in range(2):
            if not np.array_equal(slipped[i], self.in_hand[i]):
                self.in_hand[i] = slipped[i]
                if self.cell.springs is None:
                    self._set_grasp(i, se2_to_matrix(slipped[i]))

    # ------------------------------------------------------------------------------------------- commanded
    def command(self, targets: tuple[Array, Array], contact: tuple[Array, Array] | None) -> None:
        """Outside a poke: both arms' joint targets (rad) and the contact (point, force on the tool; N, world)."""
        if self.busy:
            raise RuntimeError("a poke is running: its plan commands the arms")
        self._targets = [np.asarray(q, dtype=np.float64).copy() for q in targets]
        self._force = contact

    # ------------------------------------------------------------------------------------------- pokes
    @property
    def busy(self) -> bool:
        """True while a poke is being executed."""
        return self._pending is not None

    def start_poke(
        self,
        point_obj: Array,
        normal_out_obj: Array,
        q_target: Array,
        ik_error: float,
        q_tool: Array | None = None,
        approach_obj: Array | None = None,
        approach_path: Array | None = None,
        approach_s: float = 0.0,
    ) -> None:
        """Begin a poke at tool point ``point_obj`` (outward normal) with the probe arm going to ``q_target``.

        ``q_tool``: the tool arm's joint target (moved to over the approach, then kept; None: hold). The contact point
        in the world is taken when contact starts. ``approach_obj``: the push's commanded direction (unit, tool frame;
        None: the inward normal). ``approach_path`` (k, 7): the probe arm's joint path ending at ``q_target`` (None:
        straight in joint space). ``approach_s``: the approach's duration (s) where longer than the configured one.
        """
        if self.busy:
            raise RuntimeError("a poke is already running")
        t: PokeTiming = self.config.timing
        rate = self.config.physics_rate
        s0 = self._steps
        path = None if approach_path is None else np.vstack([self._targets[1], approach_path])
        approach_end = s0 + round(max(t.approach, approach_s) * rate)
        contact_start = approach_end + round(t.settle * rate)
        contact_end = contact_start + round(t.contact * rate)
        qt_from = self._targets[0].copy()
        self._pending = {
            "start": s0,
            "start_ns": self.time_ns,
            "approach_end": approach_end,
            "contact_start": contact_start,
            "contact_end": contact_end,
            "end": contact_end + round(t.retract * rate),
            "q_from": self._targets[1].copy(),
            "path": path,
            "q_to": np.asarray(q_target, dtype=np.float64),
            "q_home": np.array(self.config.arms[1].home, dtype=np.float64),
            "qt_from": qt_from,
            "qt_to": qt_from if q_tool is None else np.asarray(q_tool, dtype=np.float64),
            "point_obj": np.asarray(point_obj, dtype=np.float64),
            "normal_obj": np.asarray(normal_out_obj, dtype=np.float64),
            "approach_obj": None if approach_obj is None else np.asarray(approach_obj, dtype=np.float64),
            "ik_error": ik_error,
            "contact_start_ns": 0,
            "contact_end_ns": 0,
        }

    def close(self) -> None:
        """Disconnect both pybullet clients."""
        for cl in (self._client, self._shadow):
            with contextlib.suppress(pybullet.error):
                cl.disconnect()
