"""Inverse kinematics of one arm on its arm-only Pinocchio model, inside the joint limits.

Pinocchio gives the pose, its SE(3) logarithm and their Jacobians; scipy's bounded least squares (trust region
reflective) does the solve, so the joint limits are constraints of the solver instead of a clip after each step.
Nothing else here: Pinocchio ships no general IK solver, and the estimator's ``ArmKinematics`` already holds the
arm-only model (the chain to the EE frame, fingers locked) built from the arm's URDF.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.optimize import least_squares

from multiscope_estimator.core.sensing.kinematics import ArmKinematics

Array = NDArray[np.float64]
# a pull towards the seed (residual per rad) picks the 7-joint arm's solution nearest the seed: a first solve with a
# strong pull keeps the arm on the seed's branch, a second from there with a faint one removes the pose error the
# strong pull leaves (about pull^2 x the distance to the seed)
SEED_PULLS = (3e-2, 1e-6)


def pose_error(kin: ArmKinematics, q: Array, w_T_target: Array) -> tuple[float, float]:
    """Position (m) and rotation (rad) error of the EE at ``q`` from ``w_T_target`` (world, 4x4)."""
    w_T_ee = kin.fk(q)
    rot = w_T_ee[:3, :3].T @ w_T_target[:3, :3]
    angle = float(np.arccos(np.clip((np.trace(rot) - 1.0) / 2.0, -1.0, 1.0)))
    return float(np.linalg.norm(w_T_ee[:3, 3] - w_T_target[:3, 3])), angle


def solve_ik(kin: ArmKinematics, w_T_target: Array, q_seed: Array) -> tuple[Array, float, float]:
    """Joint positions (nq,) within the URDF's limits putting the EE at ``w_T_target`` (world, 4x4), nearest the seed.

    Returns the solution and its position (m) and rotation (rad) errors; the caller decides what is reachable.
    """
    model, data, fid = kin.model, kin.data, kin.frame_id
    base_T_target = np.linalg.solve(kin.world_T_base, w_T_target)
    target = pin.SE3(base_T_target[:3, :3], base_T_target[:3, 3])
    lower, upper = kin.limits
    seed = np.clip(np.asarray(q_seed, dtype=np.float64), lower, upper)

    q = seed
    for pull in SEED_PULLS:

        def residual(q: Array, pull: float = pull) -> Array:
            pin.forwardKinematics(model, data, q)
            ee_T_target = pin.updateFramePlacement(model, data, fid).actInv(target)
            return np.concatenate([pin.log6(ee_T_target).vector, pull * (q - seed)])

        def jacobian(q: Array, pull: float = pull) -> Array:
            pin.forwardKinematics(model, data, q)
            ee_T_target = pin.updateFramePlacement(model, data, fid).actInv(target)
            frame_jac = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
            return np.vstack([-pin.Jlog6(ee_T_target.inverse()) @ frame_jac, pull * np.eye(model.nq)])

        fit = least_squares(residual, q, jac=jacobian, bounds=(lower, upper), xtol=1e-12, ftol=1e-12, gtol=1e-12)
        q = np.asarray(fit.x, dtype=np.float64)
    return (q, *pose_error(kin, q, w_T_target))
