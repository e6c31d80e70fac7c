"""The joint trajectories a planned poke is executed as, and the force test that ends a guarded move (ROS-free).

A poke (``PokePlan``) runs as a sequence of trajectory goals: a free move of the tool arm to its presentation and
of the probe arm to the line's start; a fast guarded move along the line that is cancelled when the wrist force
passes the threshold (where the contact is); a short back-off along the line, a settle, and a slow guarded move
back in (``slow_speed_m_s``: slow enough that the arm is still to the estimator's poke detector, whose static
window before a contact must move less than its motion tolerance, and that the force rises over many samples); the
hold; the retract along the line to its start and the free move home. Each is a ``Motion``: points after the start
(``time_from_start`` s, joint positions rad), as a JointTrajectoryController takes them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from multiscope_bringup.executor.config import ExecutorConfig
from multiscope_bringup.executor.plan import PokePlan

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Motion:
    """One trajectory goal: ``times_s`` (k,) from its start, strictly increasing; ``positions`` (k, n) rad."""

    times_s: Array
    positions: Array

    @property
    def duration_s(self) -> float:
        """Its last point's time (s)."""
        return float(self.times_s[-1])


def free_move_s(q_from: Array, q_to: Array, config: ExecutorConfig) -> float:
    """Duration (s) of a free joint move at the fastest joint's ``joint_speed_rad_s``, at least 0.5 s."""
    return max(0.5, float(np.max(np.abs(np.asarray(q_to) - np.asarray(q_from)))) / config.joint_speed_rad_s)


def free_move(q_from: Array, q_to: Array, config: ExecutorConfig) -> Motion:
    """Straight in joint space to ``q_to`` over ``free_move_s``."""
    return Motion(np.array([free_move_s(q_from, q_to, config)]), np.asarray(q_to, dtype=np.float64)[None, :])


def along_line(plan: PokePlan, s_from: float, s_to: float, speed_m_s: float) -> Motion:
    """The probe arm along the planned line from ``s_from`` to ``s_to`` (m from its start; either way) at a speed."""
    lo, hi = float(plan.line_s[0]), float(plan.line_s[-1])
    s_from, s_to = float(np.clip(s_from, lo, hi)), float(np.clip(s_to, lo, hi))
    inner = plan.line_s[(plan.line_s > min(s_from, s_to)) & (plan.line_s < max(s_from, s_to))]
    stops = np.r_[inner if s_to > s_from else inner[::-1], s_to]
    times = np.abs(stops - s_from) / speed_m_s
    keep = times > 1e-6  # a zero-length motion still needs one point after its start
    stops, times = (stops[keep], times[keep]) if keep.any() else (np.array([s_to]), np.array([1e-3]))
    return Motion(times, np.array([plan.q_at(s) for s in stops]))


def line_position(plan: PokePlan, w_T_ee: Array, start_ee: Array) -> float:
    """Where the probe EE is along the line (m from its start, ``start_ee`` the EE position there, world)."""
    return float((np.asarray(w_T_ee)[:3, 3] - np.asarray(start_ee)) @ plan.direction_w)


def force_change(forces: Array, bias: Array) -> float:
    """The largest change (N) of the wrist force among ``forces`` (n, 3) from ``bias`` (3,)."""
    if len(forces) == 0:
        return 0.0
    return float(np.max(np.linalg.norm(np.asarray(forces) - np.asarray(bias), axis=1)))
