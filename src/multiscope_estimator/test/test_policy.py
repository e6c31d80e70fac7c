"""Active next-poke ranking: predicted outcomes against the geometry, information where the particles disagree."""

from __future__ import annotations

from typing import Any

import numpy as np

from multiscope_estimator.core.filter.multiscope import MultiScope
from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.pipeline import EstimationPipeline, PipelineConfig
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.design import past_lines
from multiscope_estimator.core.policy.outcomes import predicted_outcomes
from multiscope_estimator.core.policy.ranking import candidate_lines, past_pushes, push_similarity, rank

COV = np.diag([4e-4] * 3 + [2.5e-5] * 3)


def test_a_line_from_the_mean_pose_touches_where_the_mean_says(wrench: ObjectModel) -> None:
    """At the pose the candidates were built from, each line stops after its standoff, pushed along its approach."""
    cfg = PolicyConfig(n_candidates=20)
    pose = np.array([0.002, -0.003, 0.1])
    points, approaches = candidate_lines(wrench, pose, cfg)
    outcomes, hits = predicted_outcomes(wrench, pose[None], points, approaches, cfg)
    depth = np.where(hits[:, 0], outcomes[:, 0, 6], 0.0)
    # the line stops at its target point, or earlier where another part of the tool is in the way (never later)
    assert np.all(depth <= cfg.standoff_m + 1e-3)
    clear = hits[:, 0] & (np.abs(depth - cfg.standoff_m) < 1e-3)
    assert clear.mean() >= 0.6
    force = outcomes[clear, 0, :3] / cfg.force_n
    assert np.median(np.sum(force * approaches[clear], axis=1)) > 0.9  # pushed along the approach (into the tool)
    torque = outcomes[clear, 0, 3:6]  # about the EE origin: r x f at the contact, the target point
    np.testing.assert_allclose(torque, np.cross(points[clear], outcomes[clear, 0, :3]), atol=3 * cfg.force_n * 1e-3)


def test_information_is_where_the_particles_disagree(wrench: ObjectModel) -> None:
    cfg = PolicyConfig(objective="information")
    same = np.zeros((30, 3))
    one = rank(wrench, same, np.ones(30), COV, cfg)
    assert one.information.max() < 1e-6  # every particle predicts the same outcome: nothing to learn
    assert one.stop and "information" in one.reason
    two = same.copy()
    two[15:, 0] += 0.005  # two modes 5 mm apart along x
    both = rank(wrench, two, np.ones(30), COV, cfg)
    assert both.information[0] > 1.0 and not both.stop
    assert np.all(np.diff(both.information) <= 0)  # best first
    # the further apart the modes, the more a poke is expected to tell (a do-nothing score fails this)
    near = same.copy()
    near[15:, 0] += 0.001
    assert rank(wrench, near, np.ones(30), COV, cfg).information[0] < both.information[0]


def test_ranking_is_deterministic_and_faces_the_probe_arm(wrench: ObjectModel) -> None:
    rng = np.random.default_rng(0)
    poses = rng.normal(0.0, [0.005, 0.005, 0.05], (30, 3))
    weights = rng.random(30)
    a = rank(wrench, poses, weights, COV, PolicyConfig(), facing_ee=np.array([1.0, 0.0, 0.0]))
    b = rank(wrench, poses, weights, COV, PolicyConfig(), facing_ee=np.array([1.0, 0.0, 0.0]))
    np.testing.assert_array_equal(a.information, b.information)
    np.testing.assert_array_equal(a.points_ee, b.points_ee)
    assert np.all(a.approaches_ee[:, 0] < 0.0)  # the probe arm is along +x: it pushes towards -x


def test_the_pose_objective_ranks_what_a_poke_tells_of_the_pose(wrench: ObjectModel) -> None:
    """Two modes 3 deg apart: the pose objective prefers a line whose outcome differs between them."""
    poses = np.zeros((30, 3))
    poses[15:, 2] = np.deg2rad(3.0)
    pose = rank(wrench, poses, np.ones(30), COV, PolicyConfig(objective="pose"))
    info = rank(wrench, poses, np.ones(30), COV, PolicyConfig(objective="information"))
    assert pose.information[0] > 0.5 and not pose.stop
    # the two objectives see the same candidates: the pose objective's first is among the informative ones
    assert pose.information[0] >= 0.5 * info.information[0]
    same = rank(wrench, np.zeros((30, 3)), np.ones(30), COV, PolicyConfig(objective="pose"))
    assert same.stop  # nothing to tell apart


def test_past_lines_rebuild_a_candidates_line_from_its_contact(wrench: ObjectModel) -> None:
    """A contact 1 mm off the surface is put back on it, pushed along the inward normal (the candidates' own)."""
    pose = np.array([0.003, -0.002, 0.2])
    points, approaches = candidate_lines(wrench, pose, PolicyConfig(n_candidates=20))
    off = points - 0.001 * approaches  # 1 mm outside, along the outward normal
    got_p, got_a = past_lines(wrench, pose, [(p[None], np.ones(1)) for p in off])
    np.testing.assert_allclose(got_p, points, atol=3e-4)
    assert np.median(np.sum(got_a * approaches, axis=1)) > 0.95


def test_the_design_objective_goes_where_earlier_pokes_saw_least(wrench: ObjectModel) -> None:
    """Collapsed particles tell the spread objectives nothing; the design still ranks, and discounts a repeat."""
    poses = np.zeros((30, 3))
    cfg = PolicyConfig(objective="design")
    first = rank(wrench, poses, np.ones(30), COV, cfg)
    assert rank(wrench, poses, np.ones(30), COV, PolicyConfig(objective="pose")).score.max() < 1e-12
    assert first.score[0] > 0 and np.all(np.diff(first.score) <= 0)
    best = first.points_ee[0]
    again = rank(wrench, poses, np.ones(30), COV, cfg, past_contacts_ee=[(best[None], np.ones(1))] * 3)
    same = int(np.argmin(np.linalg.norm(again.points_ee - best, axis=1)))
    # three pokes on that line already: repeating it is worth less than before and it is no longer the best
    assert again.score[same] < 0.5 * first.score[0]
    assert same != 0 and np.linalg.norm(again.points_ee[0] - best) > 0.005


def test_the_depth_design_counts_only_where_the_surface_crosses_the_line(wrench: ObjectModel) -> None:
    """``design_outcome = "depth"``: a poke tells one number, so each line's gain at the mean is the matrix
    determinant lemma's log(1 + j Lambda0^-1 j / sigma^2) of the depth's own finite-difference gradient j; the
    wrench's covariance plays no part (it does in ``"wrench"``), and the wrench design, measuring more, never gains
    less on the same line."""
    pose = np.array([0.004, -0.002, 0.2])
    kw: dict[str, Any] = {"design_particles": 0, "novelty_bin": 0.0, "min_hit_fraction": 1e-6}
    depth, full = PolicyConfig(design_outcome="depth", **kw), PolicyConfig(design_outcome="wrench", **kw)
    got = rank(wrench, pose[None], np.ones(1), COV, depth)
    assert rank(wrench, pose[None], np.ones(1), 100 * COV, depth).score.tolist() == got.score.tolist()
    wide = rank(wrench, pose[None], np.ones(1), 100 * COV, full)
    assert not np.allclose(wide.score, rank(wrench, pose[None], np.ones(1), COV, full).score)
    steps = np.asarray(depth.design_step)
    lambda0_inv = np.diag(np.square(depth.design_prior_std))
    sign = np.tile([[1.0], [-1.0]], (3, 1))  # +step, -step of x, z, theta
    moved = np.repeat(pose[None], 6, axis=0) + np.repeat(np.diag(steps), 2, axis=0) * sign
    expected = []
    for p, a in zip(got.points_ee, got.approaches_ee, strict=True):
        out, hits = predicted_outcomes(wrench, moved, p[None], a[None], depth)
        j = (out[0, 0::2, 6] - out[0, 1::2, 6]) / (2 * steps)
        expected.append(np.log1p(j @ lambda0_inv @ j / depth.depth_sigma_m**2) if hits.all() else 0.0)
    np.testing.assert_allclose(got.score, expected, rtol=1e-6, atol=1e-9)
    assert np.count_nonzero(got.score) >= 0.5 * len(got.score)
    lines = zip(wide.points_ee, wide.approaches_ee, wide.score, strict=True)
    by_line = {tuple(np.round(np.r_[p, a], 9)): s for p, a, s in lines}
    for p, a, s in zip(got.points_ee, got.approaches_ee, got.score, strict=True):
        assert by_line[tuple(np.round(np.r_[p, a], 9))] >= s - 1e-9


def test_novelty_orders_by_the_directions_already_pushed(wrench: ObjectModel) -> None:
    """``novelty_bin``: after a push along the best line, the first candidate pushes along another direction."""
    poses = np.zeros((30, 3))
    plain = rank(wrench, poses, np.ones(30), COV, PolicyConfig(objective="design", novelty_bin=0.0))
    pushed = plain.approaches_ee[:1]
    cfg = PolicyConfig(objective="design", novelty_bin=0.1, novelty_after=1)
    novel = rank(wrench, poses, np.ones(30), COV, cfg, None, None, pushed)
    # the most novel bin first: the first candidate's direction is the one least like the push (an independent
    # minimum over the same candidates), and within a bin the design score still decides
    cos = novel.approaches_ee @ pushed[0]
    assert cos[0] <= cos.min() + 0.05 + 1e-9 and cos[0] < 0.5
    first_bin = np.round(cos / 0.1) == np.round(cos[0] / 0.1)
    assert np.all(np.diff(novel.score[first_bin]) <= 0)
    # without pushes, or fewer than novelty_after of them: the plain order
    same = rank(wrench, poses, np.ones(30), COV, cfg)
    np.testing.assert_array_equal(same.points_ee, plain.points_ee)
    later = PolicyConfig(objective="design", novelty_bin=0.1, novelty_after=2)
    one_push = rank(wrench, poses, np.ones(30), COV, later, None, None, pushed)
    np.testing.assert_array_equal(one_push.points_ee, plain.points_ee)


def test_push_similarity_is_the_cosine_scaled_by_the_distance_from_the_push_line() -> None:
    """``push_similarity`` on lines by hand: one push along +x through (0, 0, 0.05), ``novelty_line_m`` 1 cm."""
    cfg = PolicyConfig(novelty_line_m=0.01)
    points = np.array([[0.02, 0, 0.05], [0, 0, 0.06], [0, 0, 0.08], [0.01, 0, 0.05], [0, 0, 0.05]])
    approaches = np.array([[1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0], [0, 0, 1.0]])
    contacts = [(np.array([[0.0, 0, 0.05], [0.0, 0, 0.05]]), np.array([0.5, 0.5]))]
    got = push_similarity(points, approaches, np.array([[1.0, 0, 0]]), contacts, cfg)
    # along the line; 1 cm across (exp(-1)); 3 cm across (exp(-9)); the opposite push on the line; across it
    np.testing.assert_allclose(got, [1.0, np.exp(-1.0), np.exp(-9.0), -1.0, 0.0], atol=1e-12)
    # the direction alone: off, or without the contacts
    plain = [1.0, 1.0, 1.0, -1.0, 0.0]
    np.testing.assert_allclose(push_similarity(points, approaches, np.array([[1.0, 0, 0]]), None, cfg), plain)
    off = PolicyConfig(novelty_line_m=0.0)
    np.testing.assert_allclose(push_similarity(points, approaches, np.array([[1.0, 0, 0]]), contacts, off), plain)


def test_a_push_along_the_same_direction_a_lever_away_counts_as_novel(wrench: ObjectModel) -> None:
    """``novelty_line_m``: an earlier push is alike only near its line of action, not along its direction anywhere."""
    poses = np.zeros((30, 3))
    plain = rank(wrench, poses, np.ones(30), COV, PolicyConfig(objective="design", novelty_bin=0.0))
    # the push: the lowest line on the handle pushing along +x, at the point its line touched
    along_x = np.flatnonzero(plain.approaches_ee[:, 0] > 0.99)
    first = along_x[np.argmin(plain.points_ee[along_x, 2])]
    pushed, at = plain.approaches_ee[first][None], plain.points_ee[first]
    contacts = [(at[None], np.ones(1))]
    # the lines parallel to the push, with their distance from its line (the offset across the push, by hand)
    proposed = plain.hit_fraction >= PolicyConfig().min_hit_fraction  # the others are ordered last in any case
    parallel = proposed & (plain.approaches_ee @ pushed[0] > 0.99)
    across = plain.points_ee - at
    across -= np.outer(across @ pushed[0], pushed[0])
    far = parallel & (np.linalg.norm(across, axis=1) > 0.03)  # the handle's far end and the head: a lever away
    near = parallel & (np.linalg.norm(across, axis=1) < 0.005)  # the same spot again
    other = proposed & (plain.approaches_ee @ pushed[0] < 0.7)  # another direction
    assert far.sum() >= 3 and near.sum() >= 2 and other.any()

    def positions(line_m: float, past: list[tuple[np.ndarray, np.ndarray]] | None) -> np.ndarray:
        cfg = PolicyConfig(objective="design", novelty_bin=0.5, novelty_after=1, novelty_line_m=line_m)
        got = rank(wrench, poses, np.ones(30), COV, cfg, None, past, pushed)
        index = {
            tuple(np.round(np.r_[p, a], 9)): i
            for i, (p, a) in enumerate(zip(got.points_ee, got.approaches_ee, strict=True))
        }
        return np.array(
            [index[tuple(np.round(np.r_[p, a], 9))] for p, a in zip(plain.points_ee, plain.approaches_ee, strict=True)]
        )

    by_line, by_direction = positions(0.01, contacts), positions(0.0, contacts)
    # a lever away a parallel line is novel: before every line near the push; by direction alone it is a repeat,
    # after every line pushing along another direction
    assert by_line[far].max() < by_line[near].min() and by_line[far].min() < by_direction[far].min()
    assert by_direction[far].min() > by_direction[other].max()
    # without the earlier contacts the direction alone decides (they feed the design as well: compared without)
    np.testing.assert_array_equal(positions(0.01, None), positions(0.0, None))


def test_past_pushes_are_the_unit_mean_contact_forces() -> None:
    """The push direction of an update: its weighted mean contact force, normalised (by hand)."""
    from types import SimpleNamespace  # noqa: PLC0415

    contacts = SimpleNamespace(forces_ee=np.array([[0.0, 0.0, 2.0], [0.0, 2.0, 0.0]]), weights=np.array([0.75, 0.25]))
    got = past_pushes([SimpleNamespace(tool=SimpleNamespace(contacts=contacts))])  # type: ignore[list-item]
    np.testing.assert_allclose(got, [[0.0, 0.5 / np.hypot(0.5, 1.5), 1.5 / np.hypot(0.5, 1.5)]])


def test_first_objective_ranks_only_the_first_poke(wrench: ObjectModel) -> None:
    """``first_objective``: with no earlier poke the ranking is that objective's own (checked against a config that
    names it as ``objective``); once a poke was made, ``objective``'s, as without the field."""
    rng = np.random.default_rng(0)
    poses = rng.uniform([-0.01, -0.01, -0.3], [0.01, 0.01, 0.3], size=(30, 3))
    w = np.ones(30)
    cfg = PolicyConfig(objective="design", first_objective="information", novelty_bin=0.0)
    info = rank(wrench, poses, w, COV, PolicyConfig(objective="information", novelty_bin=0.0))
    design = PolicyConfig(objective="design", novelty_bin=0.0)
    first = rank(wrench, poses, w, COV, cfg)
    np.testing.assert_array_equal(first.points_ee, info.points_ee)
    np.testing.assert_array_equal(first.score, info.score)
    assert not np.array_equal(first.points_ee, rank(wrench, poses, w, COV, design).points_ee)
    contacts = [(first.points_ee[:1], np.ones(1))]
    later = rank(wrench, poses, w, COV, cfg, None, contacts)
    np.testing.assert_array_equal(later.points_ee, rank(wrench, poses, w, COV, design, None, contacts).points_ee)


def test_tip_spread_is_the_tips_rms_offset_and_ignores_turns_about_the_tip(probe: ObjectModel) -> None:
    """Two particles 4 mm apart along x: each tip 2 mm from their mean on one of the plane's two axes; particles
    turned about the tip itself (poses solved by hand from the tip point) put it in one place: no spread."""
    from multiscope_estimator.core.geometry.objects import tip_point  # noqa: PLC0415
    from multiscope_estimator.core.geometry.se3 import se2_to_matrix  # noqa: PLC0415
    from multiscope_estimator.core.policy.ranking import tip_spread_m  # noqa: PLC0415

    shifted = np.array([[0.0, 0.0, 0.2], [0.004, 0.0, 0.2]])
    assert np.isclose(tip_spread_m(probe, shifted, np.ones(2)), 0.002 / np.sqrt(2))
    tip = tip_point(probe.mesh)
    turned = []
    for theta in (-0.6, 0.0, 0.4, 0.9):
        rot = se2_to_matrix(np.array([0.0, 0.0, theta]))[:3, :3]
        t = tip - rot @ tip  # R tip + t = tip: the tip stays put
        turned.append([t[0], t[2], theta])
    assert tip_spread_m(probe, np.array(turned), np.ones(4)) < 1e-9
    assert tip_spread_m(probe, np.array(turned) * [1.0, 1.0, 0.0], np.ones(4)) > 1e-3  # shifted, not turned


def test_settled_needs_an_explained_estimate_that_stopped_moving() -> None:
    """``settled``: after settle_pokes updates, a polish cost per poke within the bound (less what the wrench offset
    explains) and a last step under 1 mm and 0.5 deg; any one of them missing (or the rule off) and it is not
    settled."""
    from types import SimpleNamespace  # noqa: PLC0415

    from multiscope_estimator.core.policy.stopping import settled  # noqa: PLC0415

    def update(x: float, theta: float, cost: float, applied: float = 1.0, noise: float = 0.0) -> SimpleNamespace:
        polish = {"cost": cost, "pokes": 3.0, "applied": applied, "noise_cost": noise}
        return SimpleNamespace(tool=SimpleNamespace(mean=np.array([x, 0.0, theta])), refinement=polish)

    cfg = PolicyConfig(settle_pokes=3, settle_cost_per_poke=0.6, settle_m=1e-3, settle_rad=np.deg2rad(0.5))
    first = [update(0.0, 0.0, 9.0), update(0.01, 0.0, 9.0)]
    assert settled([*first, update(0.0105, 0.002, 0.9)], cfg)  # type: ignore[arg-type]
    assert not settled([*first, update(0.0105, 0.002, 0.9)], PolicyConfig(settle_pokes=0))  # type: ignore[arg-type]
    assert not settled([*first, update(0.0125, 0.0, 0.9)], cfg)  # type: ignore[arg-type]  # moved 2.5 mm
    assert not settled([*first, update(0.01, 0.02, 0.9)], cfg)  # type: ignore[arg-type]  # turned 1.1 deg
    assert not settled([*first, update(0.01, 0.0, 3.0)], cfg)  # type: ignore[arg-type]  # 1.0 per poke: unexplained
    # ... unless the pokes' wrench offset explains the excess (noisy pokes at the truth)
    assert settled([*first, update(0.01, 0.0, 3.0, noise=2.4)], cfg)  # type: ignore[arg-type]
    assert not settled([*first, update(0.01, 0.0, 3.0, noise=0.9)], cfg)  # type: ignore[arg-type]
    assert not settled([*first, update(0.01, 0.0, 0.9, 0.0)], cfg)  # type: ignore[arg-type]  # polish not applied
    assert not settled(first, PolicyConfig(settle_pokes=2, settle_cost_per_poke=0.6, settle_m=0.02))  # type: ignore[arg-type]
    two = PolicyConfig(settle_pokes=2, settle_cost_per_poke=0.6, settle_m=0.01)
    assert settled([first[0], update(0.005, 0.0, 1.0)], two)  # type: ignore[arg-type]


def test_only_a_settled_estimate_stops() -> None:
    """``stop_decision``: the ranking's own stop (the particles tight) stops nothing by itself, its reason kept; a
    settled estimate stops whatever the ranking says."""
    from types import SimpleNamespace  # noqa: PLC0415

    from multiscope_estimator.core.policy.stopping import stop_decision  # noqa: PLC0415

    def update(x: float, cost: float) -> SimpleNamespace:
        polish = {"cost": cost, "pokes": 3.0, "applied": 1.0}
        return SimpleNamespace(tool=SimpleNamespace(mean=np.array([x, 0.0, 0.0])), refinement=polish)

    tight = SimpleNamespace(stop=True, reason="the tool pose is tight")
    open_ = SimpleNamespace(stop=False, reason="the best candidate is expected to give 1.00 nats")
    cfg = PolicyConfig(settle_pokes=3, settle_cost_per_poke=0.6, settle_m=1e-3, settle_rad=np.deg2rad(0.5))
    moving = [update(0.0, 0.3), update(0.01, 0.3), update(0.02, 0.3)]  # 1 cm per poke
    still = [update(0.0, 0.3), update(0.01, 0.3), update(0.0101, 0.3)]
    stop, why = stop_decision(tight, moving, cfg)  # type: ignore[arg-type]
    assert not stop and why.startswith("the tool pose is tight") and "not settled" in why
    assert not stop_decision(tight, moving[:1], cfg)[0]  # type: ignore[arg-type]
    assert stop_decision(open_, still, cfg)[0] and stop_decision(tight, still, cfg)[0]  # type: ignore[arg-type]


def test_prior_particles_are_the_filters_own_initial_draw(wrench: ObjectModel, probe: ObjectModel) -> None:
    """What the first poke is ranked on (live, where the filter runs in a worker process) is the particle set the
    filter itself starts from, and another seed draws another set."""
    no_kinematics: Any = (None, None)  # prior_particles needs none
    pipe = EstimationPipeline(wrench, probe, no_kinematics, PipelineConfig(seed=7))
    tool, probe_poses = pipe.prior_particles()
    first = pipe.filter
    assert isinstance(first, MultiScope)
    np.testing.assert_array_equal(tool, first.poses[0])
    np.testing.assert_array_equal(probe_poses, first.poses[1])
    # a filter that cannot be asked (the live node's worker process): the same particles, made again
    remote: Any = object
    again = EstimationPipeline(wrench, probe, no_kinematics, PipelineConfig(seed=7), remote).prior_particles()
    np.testing.assert_array_equal(again[0], tool)
    np.testing.assert_array_equal(again[1], probe_poses)
    other = EstimationPipeline(wrench, probe, no_kinematics, PipelineConfig(seed=8)).prior_particles()[0]
    assert not np.allclose(other, tool)


def test_moved_onto_is_one_rigid_motion_onto_the_target() -> None:
    """``se3.moved_onto``: the moved poses' weighted mean is the target, and every pose is the same matrix product
    ``target @ inv(mean) @ pose`` (composed here with 4x4 matrices, not the function's 2-D arithmetic)."""
    from multiscope_estimator.core.geometry.se3 import invert, moved_onto, se2_to_matrix, weighted_se2_mean  # noqa: PLC0415

    rng = np.random.default_rng(3)
    poses = rng.normal([0.004, -0.002, 0.6], [0.003, 0.003, 0.05], (25, 3))
    w = rng.uniform(0.2, 1.0, 25)
    w /= w.sum()
    target = np.array([-0.006, 0.011, -0.55])
    moved = moved_onto(poses, w, target)
    np.testing.assert_allclose(weighted_se2_mean(moved, w)[0], target, atol=1e-12)
    mean = weighted_se2_mean(poses, w)[0]
    motion = se2_to_matrix(target) @ invert(se2_to_matrix(mean))
    np.testing.assert_allclose(se2_to_matrix(moved), motion @ se2_to_matrix(poses), atol=1e-12)


def test_the_ranking_reads_the_particles_moved_onto_a_polished_estimate(wrench: ObjectModel) -> None:
    """``ranking_belief``: the filter's particles in another answer (60 deg off) and a polished estimate; the lines
    are built on the estimate (each candidate point on the tool's surface there), not on the particles' answer.
    Without a polish applied, or with ``at_estimate`` off, the particles as they are."""
    from types import SimpleNamespace  # noqa: PLC0415

    from multiscope_estimator.core.geometry.se3 import invert, se2_to_matrix, transform_points  # noqa: PLC0415
    from multiscope_estimator.core.policy.ranking import ranking_belief  # noqa: PLC0415

    rng = np.random.default_rng(5)
    particles = rng.normal([0.003, 0.006, 0.45], [0.002, 0.002, 0.03], (40, 3))
    w = np.ones(40) / 40
    estimate = np.array([-0.004, 0.008, -0.53])

    def result(applied: float) -> SimpleNamespace:
        tool = SimpleNamespace(poses=particles, weights=w, mean=estimate)
        return SimpleNamespace(tool=tool, refinement={"applied": applied})

    cfg = PolicyConfig(objective="design", design_particles=10)
    poses, weights = ranking_belief(result(1.0), cfg)  # type: ignore[arg-type]
    ranking = rank(wrench, poses, weights, COV, cfg)
    on_surface = wrench.sdf(transform_points(invert(se2_to_matrix(estimate)), ranking.points_ee[:5]))
    assert np.all(np.abs(on_surface) < 1e-3)  # the believed surface at the estimate (a candidate is a surface sample)
    assert ranking.hit_fraction[0] > 0.9
    for unmoved in (ranking_belief(result(0.0), cfg), ranking_belief(result(1.0), PolicyConfig(at_estimate=False))):
        assert unmoved[0] is particles  # type: ignore[comparison-overlap]
    raw = rank(wrench, particles, w, COV, cfg)  # the particles' answer: its lines are off the estimate's surface
    off = wrench.sdf(transform_points(invert(se2_to_matrix(estimate)), raw.points_ee[:5]))
    assert np.max(np.abs(off)) > 3e-3
