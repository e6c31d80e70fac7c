"""Object models, SDF, built-in tools, grasp validity and segmentation."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.ndimage import map_coordinates
from scipy.spatial import cKDTree

from multiscope_estimator.core.common.errors import GraspError, ModelError
from multiscope_estimator.core.filter.segmentation import (
    SegmentationConfig,
    init_clp_sets_by_face,
    init_clps_by_face,
    segment_tool,
)
from multiscope_estimator.core.geometry.grasp import (
    GripperModel,
    PriorRange,
    grasp_violation,
    sample_valid_grasps,
    valid_grasps,
)
from multiscope_estimator.core.geometry.objects import SNAP_SPACING, ObjectModel, build_object, load_mesh, load_object
from multiscope_estimator.core.geometry.sdf import SdfGrid
from multiscope_estimator.core.geometry.se3 import invert, se2_to_matrix, transform_points, weighted_se2_mean
from multiscope_estimator.core.geometry.shapes import BUILTIN_OBJECTS


def box_sdf_exact(p: np.ndarray, half: np.ndarray) -> np.ndarray:
    q = np.abs(p) - half
    return np.linalg.norm(np.maximum(q, 0), axis=-1) + np.minimum(q.max(axis=-1), 0)


def test_sdf_matches_exact_box(box: ObjectModel) -> None:
    rng = np.random.default_rng(0)
    p = rng.uniform(-0.04, 0.04, (5000, 3))
    exact = box_sdf_exact(p, np.array([0.02, 0.01, 0.03]))
    got = box.sdf(p)
    near = np.abs(exact) < 0.015
    assert np.max(np.abs(got[near] - exact[near])) < 5e-4
    assert np.all(np.sign(got[np.abs(exact) > 2e-3]) == np.sign(exact[np.abs(exact) > 2e-3]))
    g = box.sdf.gradient(np.array([[0.025, 0.0, 0.0]]))
    np.testing.assert_allclose(g[0], [1, 0, 0], atol=0.05)


def test_sdf_lookup_is_scipy_trilinear_with_the_distance_beyond_the_grid() -> None:
    rng = np.random.default_rng(4)
    grid = SdfGrid(origin=np.array([-0.01, 0.02, -0.03]), resolution=2e-3, values=rng.normal(0, 0.01, (7, 2, 12)))
    upper = grid.origin + grid.resolution * (np.array(grid.values.shape) - 1)
    pts = rng.uniform(grid.origin - 0.01, upper + 0.01, (4000, 3))  # about half of them beyond the grid's box
    pts[:100] = grid.origin + grid.resolution * rng.integers(-2, 14, (100, 3))  # on voxel planes and edges
    idx = (pts - grid.origin) / grid.resolution
    expected = map_coordinates(grid.values, idx.T, order=1, mode="nearest")
    expected += np.linalg.norm(pts - np.clip(pts, grid.origin, upper), axis=1)
    np.testing.assert_allclose(grid(pts), expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(grid(pts.reshape(40, 100, 3)), expected.reshape(40, 100), rtol=0, atol=1e-15)
    grads = [map_coordinates(g, idx.T, order=1, mode="nearest") for g in np.gradient(grid.values, grid.resolution)]
    g = np.stack(grads, axis=1)
    np.testing.assert_allclose(grid.gradient(pts), g / np.linalg.norm(g, axis=1, keepdims=True), atol=1e-12)
    assert np.isnan(grid(np.array([[np.nan, 0.0, 0.0], [0.0, np.inf, 0.0]]))).all()
    assert grid(np.zeros((0, 3))).shape == (0,)


def test_builtins_are_watertight_with_documented_sizes() -> None:
    for name in BUILTIN_OBJECTS:
        mesh = load_mesh(name)
        assert mesh.is_watertight and mesh.is_volume, name
    w = load_mesh("wrench")
    assert w.extents[1] == pytest.approx(0.010)
    assert 0.115 < w.extents[2] < 0.135
    # jaw opening: a ray across the slot at z = 0.085 travels 12.7 mm in free space between the jaws
    hits, _, _ = w.ray.intersects_location([[-0.02, 0.0, 0.085]], [[1.0, 0.0, 0.0]])
    xs = np.sort(hits[:, 0])
    gap = xs[(xs > -0.007) & (xs < 0.007)]
    assert gap[-1] - gap[0] == pytest.approx(0.0127, abs=1e-6)


def test_bad_meshes_give_one_line_errors(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ModelError, match="unknown object"):
        load_mesh("spanner")
    with pytest.raises(ModelError, match="not found"):
        load_mesh(str(tmp_path / "missing.stl"))
    bad = tmp_path / "bad.stl"
    bad.write_text("not a mesh")
    with pytest.raises(ModelError):
        load_mesh(str(bad))


def test_mesh_path_works_like_a_name(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "my_box.stl"
    trimesh.creation.box(extents=[0.02, 0.01, 0.03]).export(path)
    model = load_object(str(path))
    assert model.name == "my_box"
    assert model.sdf(np.zeros((1, 3)))[0] == pytest.approx(-0.005, abs=3e-4)


def test_non_watertight_mesh_keeps_a_sound_sign() -> None:
    mesh = trimesh.creation.box(extents=[0.04, 0.02, 0.06])
    mesh.update_faces(np.arange(len(mesh.faces)) != 0)  # one triangle removed
    assert not mesh.is_watertight
    model = build_object(mesh, "holed_box", use_cache=False)
    rng = np.random.default_rng(0)
    p = rng.uniform(-0.035, 0.035, (3000, 3))
    exact = box_sdf_exact(p, np.array([0.02, 0.01, 0.03]))
    far = np.abs(exact) > 2e-3
    agree = np.mean(np.sign(model.sdf(p)[far]) == np.sign(exact[far]))
    plain = np.mean(mesh.contains(p[far]) == (exact[far] < 0))  # trimesh's single-direction ray parity
    assert agree > 0.995
    assert 1.0 - agree < 0.5 * (1.0 - plain)


def test_grasp_validity_and_prior(wrench: ObjectModel) -> None:
    gripper = GripperModel()
    assert valid_grasps(wrench, np.zeros((1, 3)), gripper)[0]
    assert not valid_grasps(wrench, np.array([[0.05, 0.0, 0.0]]), gripper)[0]  # fingers hold air
    rng = np.random.default_rng(0)
    poses = sample_valid_grasps(wrench, 50, PriorRange(), gripper, rng)
    assert poses.shape == (50, 3)
    assert valid_grasps(wrench, poses, gripper).all()
    with pytest.raises(GraspError):
        sample_valid_grasps(wrench, 5, PriorRange(centre=(0.5, 0.0, 0.0), half_x=0.0, half_z=0.0), gripper, rng, 3)


def test_prior_box_contains_its_poses_and_wraps_the_angle() -> None:
    prior = PriorRange(centre=(0.01, 0.0, 3.1), half_x=0.02, half_z=0.01, half_theta=0.5)
    poses = np.array(
        [
            [0.01, 0.0, 3.1],  # the centre
            [0.029, -0.009, -2.8],  # 3.1 + 0.38 rad, written past pi
            [0.031, 0.0, 3.1],  # x 0.021 from the centre
            [0.01, 0.011, 3.1],  # z
            [0.01, 0.0, 2.5],  # theta 0.6 short
            [0.01, 0.0, -2.6],  # theta 0.58 past
        ]
    )
    assert prior.contains(poses).tolist() == [True, True, False, False, False, False]


def test_se3_round_trip_and_angle_mean() -> None:
    rng = np.random.default_rng(0)
    poses = rng.uniform(-1, 1, (20, 3))
    T = se2_to_matrix(poses)
    p = rng.normal(size=(20, 5, 3))
    np.testing.assert_allclose(transform_points(invert(T), transform_points(T, p)), p, atol=1e-12)
    mean, cov = weighted_se2_mean(np.array([[0, 0, np.pi - 0.1], [0, 0, -np.pi + 0.1]]), np.ones(2))
    assert abs(abs(mean[2]) - np.pi) < 1e-12 and cov[2, 2] == pytest.approx(0.01)


def test_segmentation_of_box_gives_six_faces(box: ObjectModel) -> None:
    seg = segment_tool(box, SegmentationConfig(n_clusters=6), np.random.default_rng(0))
    assert seg.n_faces == 6


def test_segmentation_separates_wrench_jaw_faces(wrench: ObjectModel) -> None:
    seg = segment_tool(wrench, SegmentationConfig(), np.random.default_rng(0))

    # the two inner jaw faces share no normal: +x and -x facing, at x = -6.35 mm and +6.35 mm inside the head
    def face_at(x: float) -> int:
        d = np.linalg.norm(seg.points - np.array([x, 0.0, 0.085]), axis=1)
        return int(seg.labels[np.argmin(d)])

    left, right = face_at(-0.00635), face_at(0.00635)
    assert left >= 0 and right >= 0 and left != right
    # the two outer handle sides (+x and -x) are separate faces too, and the two flat sides (+y, -y)
    outer = {face_at(-0.007), face_at(0.007)}
    assert len(outer) == 2


@pytest.mark.parametrize("n_per_face", [1, 2])
def test_clp_seed_sets_take_n_per_face_samples_of_every_face_then_a_uniform_top_up(
    wrench: ObjectModel, n_per_face: int
) -> None:
    seg = segment_tool(wrench, SegmentationConfig(), np.random.default_rng(0))
    n_min = seg.n_faces * n_per_face + 5  # five top-up samples per set
    rng = np.random.default_rng(3)
    points, normals = init_clp_sets_by_face(seg, n_per_face, n_min, 300, rng)
    assert points.shape == normals.shape == (300, n_min, 3)
    # each sample is a segmentation sample with its own normal
    index = {p.tobytes(): i for i, p in enumerate(seg.points)}
    idx = np.array([[index[p.tobytes()] for p in row] for row in points])
    np.testing.assert_array_equal(normals, seg.normals[idx])
    faces = np.repeat(np.arange(seg.n_faces), n_per_face)
    np.testing.assert_array_equal(seg.labels[idx[:, : len(faces)]], np.broadcast_to(faces, (300, len(faces))))
    # uniform within a face: the largest face's picks spread over it (no sample over 4x its expected count)
    big = int(np.argmax([len(m) for m in seg.face_members]))
    picks = idx[:, big * n_per_face : (big + 1) * n_per_face].reshape(-1)
    assert len(np.unique(picks)) > 0.9 * len(picks)
    top_up = idx[:, len(faces) :].reshape(-1)
    assert len(np.unique(seg.labels[top_up])) > seg.n_faces // 2  # over the whole surface, not one face
    # one set equals the single-set function's draw from the same stream; the sets differ
    first, _ = init_clps_by_face(seg, n_per_face, n_min, np.random.default_rng(3))
    np.testing.assert_array_equal(first, points[0])
    assert not np.array_equal(points[0], points[1])


_OPEN_MESH_UNDER_LIMIT = """
import resource, sys, time
import numpy as np, trimesh
resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))  # 3 GiB of address space (threads reserve some)
from multiscope_estimator.core.geometry.objects import load_object
t0 = time.perf_counter()
model = load_object(sys.argv[1], use_cache=False)
inside = model.sdf(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.2]]))
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
print(f"{time.perf_counter() - t0:.2f} {peak:.3f} {inside[0]:.5f} {inside[1]:.5f} {model.watertight}")
"""


def test_open_mesh_of_many_triangles_loads_bounded(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """An open 50k-triangle wrench (2 % of its triangles removed) loads in a subprocess limited to 3 GiB."""
    import subprocess  # noqa: PLC0415
    import sys  # noqa: PLC0415

    mesh = load_mesh("wrench")
    while len(mesh.faces) < 50_000:
        mesh = mesh.subdivide()
    keep = np.random.default_rng(0).random(len(mesh.faces)) > 0.02
    holed = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    assert not holed.is_watertight
    path = tmp_path / "open_wrench.stl"
    holed.export(path)
    out = subprocess.run(
        [sys.executable, "-c", _OPEN_MESH_UNDER_LIMIT, str(path)],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    _seconds, peak_gb, inside, outside, watertight = out.stdout.split()
    assert float(peak_gb) < 2.0  # the bound; the ray vote this replaced grew past 24 GiB
    assert float(inside) < -1e-3 and float(outside) > 0.05  # the handle's centre is inside, 20 cm up is outside
    assert watertight == "False"


def test_oversized_meshes_are_refused_before_building(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from multiscope_estimator.core.geometry import objects  # noqa: PLC0415

    big = trimesh.creation.box(extents=[20.0, 10.0, 30.0])  # a box in millimetres read as metres
    with pytest.raises(ModelError, match="is the mesh in metres"):
        build_object(big, "mm_box", use_cache=False)
    path = tmp_path / "many.stl"
    trimesh.creation.icosphere(subdivisions=4, radius=0.02).export(path)  # 5,120 triangles
    monkeypatch.setattr(objects, "MAX_TRIANGLES", 1000)
    with pytest.raises(ModelError, match="triangles"):
        load_mesh(str(path))
    monkeypatch.setattr(objects, "MAX_MESH_FILE_BYTES", 100)
    with pytest.raises(ModelError, match="MB"):
        load_mesh(str(path))


def test_snap_table_snaps_to_within_half_a_voxel_of_the_exact_nearest_sample(box: ObjectModel) -> None:
    """The CPF's snapping table against the exact k-d tree: a snapped point is no farther from the query than the
    exact nearest sample plus the voxel's half-diagonal; far outside the table the exact answer is used."""
    rng = np.random.default_rng(3)
    base = box.surface_points[rng.integers(len(box.surface_points), size=2000)]
    query = base + rng.uniform(-5e-3, 5e-3, size=base.shape)
    exact, _ = box.nearest_surface(query)
    snapped, normals = box.snap_surface(query)
    extra = np.linalg.norm(snapped - query, axis=1) - np.linalg.norm(exact - query, axis=1)
    assert extra.max() <= np.sqrt(3) * SNAP_SPACING + 1e-12  # triangle inequality through the voxel centre
    assert np.mean(extra < 1e-12) > 0.5  # and mostly the same sample
    on_surface = np.isin(snapped, box.surface_points).all(axis=1)
    assert on_surface.all() and np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    far = np.array([[1.0, 0.0, 0.0], [0.0, -2.0, 0.5]])
    np.testing.assert_array_equal(box.snap_surface(far)[0], box.nearest_surface(far)[0])


def test_grasp_violation_is_the_palm_depth_and_zero_exactly_on_valid_grasps(box: ObjectModel) -> None:
    """The 4 x 2 x 6 cm box lowered 2 cm puts the palm plane (4.5 cm below the pads) 5 mm deep in its bottom face;
    centred it is a valid grasp; and on random poses the violation is zero where ``valid_grasps`` holds."""
    gripper = GripperModel()
    assert grasp_violation(box, np.zeros((1, 3)), gripper).max() == 0.0
    depth = grasp_violation(box, np.array([[0.0, -0.02, 0.0]]), gripper).max()
    assert abs(depth - 0.005) < 1e-3, depth
    poses = PriorRange(half_x=0.04, half_z=0.04).sample(300, np.random.default_rng(0))
    valid = valid_grasps(box, poses, gripper)
    assert 0 < valid.sum() < len(valid)
    assert np.array_equal(grasp_violation(box, poses, gripper).max(axis=1) == 0.0, valid)


def test_thinned_surface_keeps_one_sample_per_cube_and_covers_the_rest(box: ObjectModel) -> None:
    """``thinned_surface_points``: a subset of the samples in their order, one per occupied cube of the edge, and
    every sample within a cube's diagonal of a kept one (the independent answer: a k-d tree over the kept)."""
    cell = 1.5e-3
    kept = box.thinned_surface_points(cell)
    where = {tuple(p): i for i, p in enumerate(box.surface_points)}
    index = np.array([where[tuple(p)] for p in kept])
    assert (np.diff(index) > 0).all()  # a subset, in the samples' order
    cubes = {tuple(c) for c in np.floor(box.surface_points / cell).astype(int)}
    assert len(kept) == len(cubes) < len(box.surface_points) / 2
    gap, _ = cKDTree(kept).query(box.surface_points)
    assert gap.max() <= np.sqrt(3) * cell
    assert box.thinned_surface_points(cell) is kept  # cached
