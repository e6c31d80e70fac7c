"""Task success of the paper's Sec. V-D: the wrench planned onto a square screw head, checked with python-fcl.

The screw head is an 8.9 mm square (in the wrench's x-z plane, 20 mm tall along y, through the wrench's
thickness); the wrench's jaw is 12.7 mm wide, so 1.9 mm a side. The robot plans with the *estimated* in-hand pose:
the EE goes where the head would sit ``SEAT_Z`` deep in the jaw if the estimate were right, along a straight
approach of ``STANDOFF`` along the jaw's axis (the paper's linear Cartesian path). The *true* wrench is swept along
that path and checked against the head with FCL at every step; the trial succeeds when nothing collides and the head
ends inside the jaw (the second check rejects a wrench so far off that it misses the head entirely).
"""

from __future__ import annotations

from functools import cache

import fcl
import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.geometry.objects import load_object
from multiscope_estimator.core.geometry.se3 import invert, se2_to_matrix

Array = NDArray[np.float64]
SCREW_SIDE = 8.9e-3
HEAD_HEIGHT = 0.02
SEAT_Z = 0.083  # head centre in the wrench frame at the planned end of the approach (jaw bottom at 74 mm)
STANDOFF = 0.03
JAW_HALF_WIDTH = 6.35e-3
JAW_Z = (0.074, 0.0886)  # jaw bottom and where its walls end (disc rim at x = +-6.35 mm)


@cache
def _wrench_geometry() -> fcl.BVHModel:
    mesh = load_object("wrench").mesh
    model = fcl.BVHModel()
    model.beginModel(len(mesh.vertices), len(mesh.faces))
    model.addSubModel(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int32))
    model.endModel()
    return model


def _collides(w_T_wrench: Array, head: fcl.CollisionObject) -> bool:
    wrench = fcl.CollisionObject(_wrench_geometry(), fcl.Transform(w_T_wrench[:3, :3], w_T_wrench[:3, 3]))
    return bool(fcl.collide(wrench, head, fcl.CollisionRequest(), fcl.CollisionResult()) > 0)


def task_success(estimate: Array, truth: Array, steps: int = 60) -> bool:
    """Whether the wrench, planned with in-hand pose ``estimate`` and held at ``truth`` (x, z, theta), gets the head."""
    # world = the screw head's frame; planned wrench pose puts the head SEAT_Z deep in the jaw
    w_T_plan = np.eye(4)
    w_T_plan[2, 3] = -SEAT_Z
    w_T_ee = w_T_plan @ invert(se2_to_matrix(np.asarray(estimate, dtype=np.float64)))
    w_T_true = w_T_ee @ se2_to_matrix(np.asarray(truth, dtype=np.float64))
    head = fcl.CollisionObject(fcl.Box(SCREW_SIDE, HEAD_HEIGHT, SCREW_SIDE), fcl.Transform())
    for s in np.linspace(0.0, 1.0, steps):
        along = np.eye(4)
        along[2, 3] = -STANDOFF * (1.0 - s)  # the EE moves along the planned jaw axis (+z) onto the head
        if _collides(along @ w_T_true, head):
            return False
    head_in_wrench = invert(w_T_true)[:3, 3]  # the head centre in the true wrench frame
    return bool(abs(head_in_wrench[0]) < JAW_HALF_WIDTH and JAW_Z[0] < head_in_wrench[2] < JAW_Z[1])
