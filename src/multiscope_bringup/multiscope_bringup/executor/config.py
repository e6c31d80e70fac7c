"""The poke executor's settings: the guarded move, the free moves and the safety limits, SI units."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ExecutorConfig:
    """How the executor moves the probe and what it refuses (every length m, speed m/s or rad/s, force N, time s).

    Attributes:
        standoff_m: the guarded line starts this far before the estimated surface.
        min_standoff_m: or, where the arm cannot reach that start, as little as this (``standoffs``).
        travel_m: and runs this far past it; no contact by then is a miss.
        waypoint_m: spacing of the guarded line's joint waypoints (the controller interpolates between them).
        approach_speed_m_s: speed of the fast guarded move along the line (it finds where the contact is); the force
            overshoots the threshold by about contact stiffness x speed x the reaction latency (DDS: tens of ms).
        backoff_m: after the fast move's contact the probe backs off this far along the line, settles, and
        slow_speed_m_s: comes back in this slowly (the estimator's detector needs the arm still before a contact:
            its static window, 0.3 s, must move less than its 0.5 mm motion tolerance), at most
        slow_travel_m: this far past where the fast move touched.
        joint_speed_rad_s: the fastest joint's speed in free moves (to the standoff, back home, the tool turn).
        force_threshold_n: a wrist force change past this (from the still window before the line) is the contact.
        force_limit_n: a wrist force change past this at any time aborts the poke (the arm stops and retracts).
        hold_s: the probe holds still at contact this long (the contact window the estimator averages).
        settle_s: the arms hold still this long at the standoff (the estimator zeroes the wrench over it).
        clearance_m: the estimated probe stays this far from the estimated tool up to the standoff, and passes
            no deeper than this into it anywhere but round its touching point at the expected contact.
        max_ik_error_m: a waypoint the arm cannot reach to within this is unreachable.
        workspace_min, workspace_max: the box (world frame, m) every probe EE position must stay in.
        candidates: the recommendations tried per poke, best first, before the executor gives up.
        max_goal_s: a trajectory goal that runs longer than its own duration plus this is a timeout.

    """

    standoff_m: float = 0.03
    min_standoff_m: float = 0.01
    travel_m: float = 0.05
    waypoint_m: float = 0.002
    approach_speed_m_s: float = 0.01
    backoff_m: float = 0.003
    slow_speed_m_s: float = 0.001
    slow_travel_m: float = 0.005
    joint_speed_rad_s: float = 1.0
    force_threshold_n: float = 2.0
    force_limit_n: float = 15.0
    hold_s: float = 0.5
    settle_s: float = 0.5
    clearance_m: float = 0.002
    max_ik_error_m: float = 1e-4
    workspace_min: tuple[float, float, float] = (-0.5, -0.8, 0.05)
    workspace_max: tuple[float, float, float] = (1.5, 0.8, 1.3)
    candidates: int = 32
    max_goal_s: float = 5.0

    def __post_init__(self) -> None:
        positive = (
            "standoff_m",
            "travel_m",
            "waypoint_m",
            "approach_speed_m_s",
            "backoff_m",
            "slow_speed_m_s",
            "slow_travel_m",
            "joint_speed_rad_s",
            "force_threshold_n",
            "hold_s",
            "max_ik_error_m",
            "max_goal_s",
        )
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"executor {name} must be > 0, got {getattr(self, name)}")
        if not 0 < self.min_standoff_m <= self.standoff_m:
            raise ValueError(f"executor min_standoff_m must be in (0, standoff_m], got {self.min_standoff_m}")
        if self.settle_s < 0 or self.clearance_m < 0:
            raise ValueError("executor settle_s and clearance_m must be >= 0")
        if not self.force_limit_n > self.force_threshold_n:
            limit, threshold = self.force_limit_n, self.force_threshold_n
            raise ValueError(f"executor force_limit_n ({limit}) must exceed force_threshold_n ({threshold})")
        if self.candidates < 1:
            raise ValueError(f"executor candidates must be >= 1, got {self.candidates}")
        if any(lo >= hi for lo, hi in zip(self.workspace_min, self.workspace_max, strict=True)):
            raise ValueError("executor workspace_min must be below workspace_max on every axis")

    def standoffs(self) -> tuple[float, ...]:
        """The standoffs tried, longest first: ``standoff_m`` down to ``min_standoff_m`` in 1 cm steps (m)."""
        steps = int((self.standoff_m - self.min_standoff_m) / 0.01 + 1e-9) + 1
        values = [round(self.standoff_m - 0.01 * k, 9) for k in range(steps)]
        return tuple(dict.fromkeys([*values, self.min_standoff_m]))
