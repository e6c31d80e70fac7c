"""Forward kinematics of an arm from its URDF, with Pinocchio.

Pinocchio (``pin``) because it builds a model from URDF text without meshes in about a millisecond, is exact
against pybullet (6e-8 m over random configurations, ``shared/SIM_FACTS.md``) and costs about 2 us per FK, so the
estimator can run FK on every 1 kHz joint-state sample.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from multiscope_estimator.core.common.errors import ModelError

Array = NDArray[np.float64]


class ArmKinematics:
    """World pose of one arm's EE frame from the positions of the joints it depends on.

    The model is Pinocchio's reduced model over the joints that support the EE frame (the chain from the root to
    it); every other joint (a gripper's fingers) is locked, since it cannot move the EE. So an arm-only joint state,
    as franka_ros2's ``measured_joint_states`` publishes (the 7 arm joints; fingers come on the gripper's topic),
    is a complete input, and a full one (fingers included) gives the same pose: extra joints are ignored by name.

    Args:
        urdf_text: the arm's URDF.
        ee_frame: name of the EE frame (a URDF link).
        world_T_base: (4, 4) pose of the URDF root in the world.

    """

    def __init__(self, urdf_text: str, ee_frame: str, world_T_base: Array) -> None:
        try:
            full = pin.buildModelFromXML(urdf_text)
        except (RuntimeError, ValueError) as err:
            raise ModelError(f"cannot build kinematics from URDF: {err}") from err
        if not full.existFrame(ee_frame):
            raise ModelError(f"URDF has no frame {ee_frame!r}")
        chain = set(full.supports[full.frames[full.getFrameId(ee_frame)].parentJoint])
        if any(full.joints[j].nq != 1 for j in chain if j > 0):
            raise ModelError(f"the joints before {ee_frame!r} must each have one position (revolute or prismatic)")
        locked = [j for j in range(1, full.njoints) if j not in chain]
        self.model = pin.buildReducedModel(full, locked, pin.neutral(full)) if locked else full
        self.data = self.model.createData()
        self.frame_id = self.model.getFrameId(ee_frame)
        self.world_T_base = np.asarray(world_T_base, dtype=np.float64)
        self.joint_names: list[str] = [str(n) for n in list(self.model.names)[1:]]

    def fk(self, q: Sequence[float] | Array) -> Array:
        """(4, 4) world pose of the EE for joint positions ``q`` in ``joint_names`` order (the EE's chain only)."""
        qv = np.asarray(q, dtype=np.float64)
        if qv.shape != (self.model.nq,):
            raise ValueError(f"expected {self.model.nq} joint positions, got shape {qv.shape}")
        # the joints, then the EE frame alone (framesForwardKinematics places every frame: 5.6 us against 1.8 us)
        pin.forwardKinematics(self.model, self.data, qv)
        base_T_ee = pin.updateFramePlacement(self.model, self.data, self.frame_id).homogeneous
        return np.asarray(self.world_T_base @ base_T_ee, dtype=np.float64)

    @property
    def limits(self) -> tuple[Array, Array]:
        """Lower and upper joint position limits (nq,) of the chain, from the URDF (rad or m)."""
        return (
            np.asarray(self.model.lowerPositionLimit, dtype=np.float64).copy(),
            np.asarray(self.model.upperPositionLimit, dtype=np.float64).copy(),
        )


def wrist_presentations(home: Array, lower: Array, upper: Array) -> list[Array]:
    """Tool arm joint targets (7,) to present the tool in: ``home``, and ``home`` with the wrist turned by pi.

    Joint 7 turns the EE about its own z axis, which is vertical at home: the tool's other side then faces the
    probe arm (pokes from opposite directions, issue 13), and the held object's weight stays along EE z, so the
    static window before a contact sees the same load. The turn goes whichever way stays inside the joint limits
    ``lower``, ``upper`` (7,); where neither does, ``home`` alone.
    """
    turned = home.copy()
    turned[6] += -np.pi if home[6] - np.pi >= lower[6] else np.pi
    return [home, turned] if lower[6] <= turned[6] <= upper[6] else [home]
