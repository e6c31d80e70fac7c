"""The contact force of one poke with Coulomb friction (``fidelity.Friction``), between the probe and the tool.

A contact model of our own rather than pybullet's solver: the paper's authors found pybullet's contact forces
unpredictable, and a quasi-static push is what a guarded move makes. The probe moves along ``approach`` (unit, into
the tool) against a surface of outward normal ``n``. While the approach lies inside the friction cone (its angle
from ``-n`` at most ``atan(mu)``) the contact sticks and the force on the tool is along the approach; outside it the
probe slides and the force lies on the cone's edge, in the plane of the approach and the normal, its tangential part
along the slide. Its magnitude rises smoothly from 0 to the guarded move's threshold over ``ramp_s`` and stays there
(the move stopped when the measured force reached the threshold; the probe then holds still).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from panda_sim_bridge.core.fidelity import Friction

Array = NDArray[np.float64]


def force_direction(approach: Array, normal_out: Array, mu: float) -> tuple[Array, bool]:
    """Unit direction of the force the probe applies to the tool, and whether the contact sticks.

    ``approach``: the probe's motion (unit, world); ``normal_out``: the tool's outward surface normal (unit).
    """
    d = np.asarray(approach, dtype=np.float64) / np.linalg.norm(approach)
    n = np.asarray(normal_out, dtype=np.float64) / np.linalg.norm(normal_out)
    push = -float(d @ n)  # cos of the angle from the inward normal
    tangent = d + push * n  # the approach's part along the surface
    t_norm = float(np.linalg.norm(tangent))
    if push > 0 and t_norm <= mu * push:
        return d, True
    if t_norm < 1e-12:  # pushing straight out of the surface: no contact force direction; the normal
        return -n, False
    edge = -n + mu * tangent / t_norm
    return edge / np.linalg.norm(edge), False


def tilted(direction: Array, max_angle_rad: float, rng: np.random.Generator) -> Array:
    """``direction`` (unit) turned by an angle uniform in solid angle within ``max_angle_rad``, about a random axis."""
    d = np.asarray(direction, dtype=np.float64) / np.linalg.norm(direction)
    cos_a = 1.0 - rng.uniform() * (1.0 - np.cos(max_angle_rad))
    sin_a = np.sqrt(max(0.0, 1.0 - cos_a * cos_a))
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(d, helper)
    u /= np.linalg.norm(u)
    v = np.cross(d, u)
    phi = rng.uniform(0.0, 2.0 * np.pi)
    return np.asarray(cos_a * d + sin_a * (np.cos(phi) * u + np.sin(phi) * v), dtype=np.float64)


def ramp(t_s: float, ramp_s: float) -> float:
    """Share (0-1) of the threshold force reached ``t_s`` after first touch: a smoothstep over ``ramp_s``."""
    if ramp_s <= 0:
        return 1.0
    a = min(max(t_s / ramp_s, 0.0), 1.0)
    return a * a * (3.0 - 2.0 * a)


@dataclass(frozen=True)
class PokeContact:
    """One poke's contact: the force direction on the tool (unit, world), its threshold (N), whether it sticks."""

    direction_w: Array
    threshold_n: float
    sticks: bool

    def force_on_tool(self, t_s: float, ramp_s: float) -> Array:
        """The force (N, world) on the tool ``t_s`` after first touch."""
        return np.asarray(self.direction_w * self.threshold_n * ramp(t_s, ramp_s), dtype=np.float64)


def poke_contact(
    friction: Friction,
    mu: float,
    normal_out_w: Array,
    approach_w: Array | None,
    ideal_force_n: float,
    rng: np.random.Generator,
) -> PokeContact:
    """The contact of a poke at a surface of outward normal ``normal_out_w``.

    ``approach_w``: the commanded approach (a line's direction), None for a push planned along the true normal
    (tilted by up to ``friction.approach_tilt_deg``). Friction off: ``ideal_force_n`` along the inward normal.
    """
    n = np.asarray(normal_out_w, dtype=np.float64)
    if not friction.enabled:
        return PokeContact(-n, ideal_force_n, True)
    if approach_w is None:
        approach = tilted(-n, np.deg2rad(friction.approach_tilt_deg), rng)
    else:
        approach = np.asarray(approach_w, dtype=np.float64)
    direction, sticks = force_direction(approach, n, mu)
    return PokeContact(direction, float(rng.uniform(*friction.force_n)), sticks)
