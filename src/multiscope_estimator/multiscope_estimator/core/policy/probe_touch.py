"""Which part of the probe's rounded tip should touch next: the probe's half of the next-poke recommendation.

A poke tells the probe's in-hand pose through the probe arm's line of action, which passes through the centre of
its rounded tip. Where every poke touches with the tip's end (the probe's axis along the push, as a cell does by
default), every line runs along the probe's axis in its own frame: the lines are parallel and the tip is pinned
across them only, a strip 4-8 cm long (``polish/starts.py``). Where it lies along the probe then shifts every
contact along its push and stays free, a fourth unknown beside the tool's three: three pokes cannot settle the
tool. Two pokes touching at tip points turned apart give lines that cross at the tip's centre.

The recommendation is a lead direction in the probe arm's EE frame: the cell holds it along the approach, so the
probe leads with its point farthest along it (``NextPoke.probe_lead``). It is the first touch's direction turned
by one of ``PolicyConfig.probe_tilts`` (0, +t, -t, tried in that order): the one farthest from every earlier touch.
Every touch is read in the EE frame from the probe's fitted contact force (minus the outward normal where it
touched), so no estimate of the probe's turn enters: that turn about the tip is observed by no poke (``refine``'s
prior term), while the EE frame turns with the probe. A touch the cell could not make turned (it pokes with the
tip's end, ``plan_first_line_action``) is counted as the one it made. Before any poke there is no recommendation:
the cell's default, the tip's end. Deterministic; no randomness.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.geometry.se3 import rot_y, wrap_angle

Array = NDArray[np.float64]

TIE_RAD = float(np.deg2rad(2.0))  # a later candidate must be this much farther from the earlier touches to win


def tilt_candidates(turn: float) -> tuple[float, ...]:
    """The turns ``next_lead`` chooses from for a turn of ``turn`` rad: (0, +turn, -turn); (): none (0)."""
    return (0.0, float(turn), -float(turn)) if turn else ()


def past_touches(results: Sequence[ActionResult]) -> Array:
    """Each update's probe touch, the angle (rad) of its outward normal about the probe arm's EE y axis from EE z.

    From the probe's fitted contact force (EE frame; the force on the probe, so minus the outward normal); an
    update without a force is skipped.
    """
    angles = []
    for r in results:
        force_ee = np.asarray(r.probe.contacts.weights, dtype=np.float64) @ r.probe.contacts.forces_ee
        if np.linalg.norm(force_ee) > 0:
            angles.append(np.arctan2(-force_ee[0], -force_ee[2]))
    return np.asarray(angles, dtype=np.float64)


def next_lead(touches: Array, tilts: Sequence[float]) -> Array | None:
    """The lead direction (3,, unit, probe EE frame) for the next poke; None: the cell's default (no earlier touch).

    ``touches``: ``past_touches``. Candidates are the first touch turned by each of ``tilts`` (rad) about y; the
    winner has the largest smallest angle to the earlier touches, a later candidate winning only by ``TIE_RAD``.
    """
    touches = np.asarray(touches, dtype=np.float64).reshape(-1)
    if not len(touches) or not len(tilts):
        return None
    angles = touches[0] + np.asarray(tilts, dtype=np.float64)
    gaps = np.array([np.abs(wrap_angle(a - touches)).min() for a in angles])
    best = float(angles[int(np.flatnonzero(gaps >= gaps.max() - TIE_RAD)[0])])
    return np.asarray(rot_y(best)[:, 2], dtype=np.float64)  # the EE's z turned by ``best`` about y
