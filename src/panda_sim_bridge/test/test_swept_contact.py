"""The first touch of a probe translating onto the tool (``swept_contact``), against contacts worked out by hand."""

from __future__ import annotations

import numpy as np
import trimesh

from panda_sim_bridge.core.swept_contact import first_contact


def _points(mesh: trimesh.Trimesh) -> np.ndarray:
    samples, _ = trimesh.sample.sample_surface_even(mesh, 500, seed=0)
    return np.vstack([mesh.vertices, samples])


def test_a_probe_point_meets_a_tool_face() -> None:
    """A 2 cm cube tool; a thin rod (its end a point) 5 cm off its +x face, moving along -x: touches after 5 cm."""
    tool = trimesh.creation.box((0.02, 0.02, 0.02))
    probe = trimesh.creation.cone(0.002, 0.01)  # apex at +z: turned to point along -x below
    pose = np.eye(4)
    pose[:3, :3] = trimesh.transformations.rotation_matrix(-np.pi / 2, [0, 1, 0])[:3, :3]  # +z onto -x
    pose[:3, 3] = [0.01 + 0.05 + 0.01, 0.003, -0.004]  # apex at x = 0.06
    hit = first_contact(tool, probe, _points(probe), pose, np.array([-1.0, 0.0, 0.0]), 0.2)
    assert hit is not None
    assert abs(hit.distance_m - 0.05) < 1e-9
    np.testing.assert_allclose(hit.point_tool, [0.01, 0.003, -0.004], atol=1e-9)
    np.testing.assert_allclose(hit.normal_tool, [1.0, 0.0, 0.0], atol=1e-12)


def test_a_tool_corner_meets_a_probe_face() -> None:
    """The cube turned 45 deg about y (a corner edge towards +x at x = 0.01 sqrt 2); a flat probe plate moving along
    -x from x = 0.05: the tool's edge meets the plate's face, which only the reverse cast finds, after
    0.05 - 0.01 sqrt 2; the tool's outward normal there is the plate's face normal reversed (+x)."""
    tool = trimesh.creation.box((0.02, 0.02, 0.02))
    tool.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, [0, 1, 0]))
    plate = trimesh.creation.box((0.002, 0.05, 0.05))  # its -x face at x = -0.001 in its own frame
    pose = np.eye(4)
    pose[:3, 3] = [0.051, 0.0, 0.0]
    hit = first_contact(tool, plate, np.asarray(plate.vertices), pose, np.array([-1.0, 0.0, 0.0]), 0.2)
    assert hit is not None
    assert abs(hit.distance_m - (0.05 - 0.01 * np.sqrt(2))) < 1e-9
    assert abs(hit.point_tool[0] - 0.01 * np.sqrt(2)) < 1e-9
    np.testing.assert_allclose(hit.normal_tool, [1.0, 0.0, 0.0], atol=1e-12)


def test_a_probe_passing_beside_the_tool_misses_and_travel_is_a_limit() -> None:
    tool = trimesh.creation.box((0.02, 0.02, 0.02))
    probe = trimesh.creation.icosphere(radius=0.002)
    beside = np.eye(4)
    beside[:3, 3] = [0.06, 0.0, 0.02]  # 1.8 cm past the cube's top face: it passes over it
    assert first_contact(tool, probe, _points(probe), beside, np.array([-1.0, 0.0, 0.0]), 0.2) is None
    ahead = np.eye(4)
    ahead[:3, 3] = [0.06, 0.0, 0.0]
    assert first_contact(tool, probe, _points(probe), ahead, np.array([-1.0, 0.0, 0.0]), 0.03) is None  # 4.8 cm away
    hit = first_contact(tool, probe, _points(probe), ahead, np.array([-1.0, 0.0, 0.0]), 0.06)
    assert hit is not None and abs(hit.distance_m - 0.048) < 1e-4  # the sphere's mesh is faceted, 0.1 mm


def test_a_probe_already_inside_touches_at_once() -> None:
    tool = trimesh.creation.box((0.02, 0.02, 0.02))
    probe = trimesh.creation.icosphere(radius=0.002)
    inside = np.eye(4)
    inside[:3, 3] = [0.009, 0.0, 0.0]
    hit = first_contact(tool, probe, _points(probe), inside, np.array([-1.0, 0.0, 0.0]), 0.2)
    assert hit is not None and hit.distance_m == 0.0
