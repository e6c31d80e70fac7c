"""Observability of poke sequences against hand computations on a box (independent of the simulator)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from panda_sim_bridge.core.observability import NoiseModel, PokeGeometry, observability

TIP = np.array([0.0, 0.0, 0.075])  # the probe touches with this point of its own frame
TRUTHS = (np.zeros(3), np.zeros(3))  # both objects exactly at their EE frames


def _box() -> trimesh.Trimesh:
    """A 2 x 1 x 4 cm box in the tool EE frame, its centre at z = 5 cm (faces at x = +-1 cm, z = 3 and 7 cm)."""
    box = trimesh.creation.box(extents=(0.02, 0.01, 0.04))
    box.apply_translation((0.0, 0.0, 0.05))
    return box


def _poke(point: np.ndarray, approach: np.ndarray) -> PokeGeometry:
    """The probe's tip on ``point`` (world = tool EE frame), moving along ``approach``, probe EE unrotated."""
    w_T_probe = np.eye(4)
    w_T_probe[:3, 3] = point - TIP
    return PokeGeometry(np.eye(4), w_T_probe, approach, TIP)


def test_a_push_along_a_face_normal_sees_the_shift_along_it_through_the_depth_alone() -> None:
    # shifting the tool by d along +x moves the face, so the probe stops d earlier (depth -d); the force stays along
    # x and the hit moves along it, so no wrench changes: the information on tool x is exactly 1 / sigma_depth^2
    noise = NoiseModel()
    obs = observability(_box(), TRUTHS, [_poke(np.array([0.01, 0.0, 0.05]), np.array([-1.0, 0.0, 0.0]))], noise)
    assert obs.information[0, 0] == pytest.approx(1.0 / noise.sigma_depth**2, rel=1e-6)
    assert obs.missed == 0


def test_pokes_on_one_face_leave_the_slide_along_it_unobservable_and_a_second_face_fixes_it() -> None:
    side = [_poke(np.array([0.01, 0.0, z]), np.array([-1.0, 0.0, 0.0])) for z in (0.04, 0.05, 0.06)]
    one_face = observability(_box(), TRUTHS, side)
    assert one_face.tool_worst_std_m == np.inf
    assert one_face.std_m[1] == np.inf  # tool z: the face is a plane along it
    top = _poke(np.array([0.0, 0.0, 0.07]), np.array([0.0, 0.0, -1.0]))
    two_faces = observability(_box(), TRUTHS, [*side, top])
    assert np.isfinite(two_faces.tool_worst_std_m) and two_faces.tool_worst_std_m < 1e-3


def test_a_probe_touching_with_its_tip_cannot_show_its_rotation_about_the_tip() -> None:
    pokes = [
        _poke(np.array([0.01, 0.0, 0.04]), np.array([-1.0, 0.0, 0.0])),
        _poke(np.array([-0.01, 0.0, 0.06]), np.array([1.0, 0.0, 0.0])),
        _poke(np.array([0.0, 0.0, 0.07]), np.array([0.0, 0.0, -1.0])),
    ]
    obs = observability(_box(), TRUTHS, pokes)
    assert obs.worst_std_m == np.inf
    # the unobservable direction turns the probe about its tip: theta with the x shift that keeps the tip still
    # (R_y(theta) tip moves the tip by +z_tip * theta along x); rotations count at the 0.1 m lever
    expected = np.array([0.0, 0.0, 0.0, -TIP[2], 0.0, NoiseModel().lever_m])
    expected /= np.linalg.norm(expected)
    assert abs(obs.worst_direction @ expected) == pytest.approx(1.0, abs=1e-6)
    assert np.isfinite(obs.tool_worst_std_m)  # the tool is observable with the probe marginalised
