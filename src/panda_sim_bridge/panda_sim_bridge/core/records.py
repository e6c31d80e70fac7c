"""What the simulator reports: one arm's readout (``ArmSample``) and one executed poke (``PokeRecord``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ArmSample:
    """One arm's readout: joint positions/velocities/efforts (9, rad, rad/s, N m), EE wrench and pose.

    ``wrench_franka``: (6,) [N; N m] in the EE frame, libfranka sign (the robot on the environment is positive),
    weight included, sensor noise added. ``w_T_ee``: (4, 4) true world pose of the EE (for tests and truth).
    """

    position: Array
    velocity: Array
    effort: Array
    wrench_franka: Array
    w_T_ee: Array


@dataclass(frozen=True)
class PokeRecord:
    """One executed poke: times (ns) and the world contact point and outward tool normal."""

    index: int
    start_ns: int
    contact_start_ns: int
    contact_end_ns: int
    end_ns: int
    point_w: Array
    normal_w: Array
    ik_error_m: float
