"""The polish's residual model (polish/problem.py, polish/contact_errors.py) against independent numpy answers."""

from __future__ import annotations

import numpy as np
import pytest

from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.geometry.se3 import transform_points
from multiscope_estimator.core.polish.config import RefineConfig
from multiscope_estimator.core.polish.problem import PolishProblem
from multiscope_estimator.core.sensing.poke import Poke
from multiscope_estimator.core.sensing.synthetic import (
    feasible_pokes,
    offset_wrenches,
)

TOOL_TRUTH = np.array([0.004, -0.003, np.deg2rad(4.0)])
PROBE_TRUTH = np.array([0.001, 0.002, np.deg2rad(-2.0)])


def _pokes(tool: ObjectModel, probe: ObjectModel, n: int, seed: int, tool_truth: np.ndarray = TOOL_TRUTH) -> list[Poke]:
    """``n`` feasible analytic pokes at the true poses (``synthetic.feasible_pokes``), seeded."""
    return feasible_pokes(tool, probe, n, np.random.default_rng(seed), tool_truth, PROBE_TRUTH)


def test_stacked_residuals_equal_each_poke_alone(wrench: ObjectModel, probe: ObjectModel) -> None:
    """The polish evaluates all pokes at once, their samples padded to the longest row: each poke's two residuals
    must equal those of a problem that holds that poke alone (no padding), at pairs around the truth. Fails when
    the stack's rows are mixed up (one poke's samples against another's wrench)."""
    from multiscope_estimator.core.polish.problem import PolishProblem  # noqa: PLC0415  (the residual model itself)

    pokes = _pokes(wrench, probe, 4, 3)
    cfg = RefineConfig(estimate_line_rel=False, sigma_line_rel=0.05)  # one line tolerance for every problem
    truth = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
    rng = np.random.default_rng(5)
    x = truth + rng.normal(0.0, [1e-3, 1e-3, 0.01, 5e-4, 5e-4, 0.005], size=(5, 6))
    stacked = PolishProblem(wrench, probe, pokes, truth, cfg)
    stacked.select(truth)
    distinct = [len(np.unique(row, axis=0)) for row in stacked.samples]
    assert min(distinct) < stacked.samples.shape[1]  # rows of different lengths: the padding is exercised
    together = stacked.batch(x)
    for p, poke in enumerate(pokes):
        alone = PolishProblem(wrench, probe, [poke], truth, cfg)
        alone.select(truth)
        np.testing.assert_allclose(together[:, 2 * p : 2 * p + 2], alone.batch(x)[:, :2], rtol=1e-12, atol=1e-12)


def test_the_jacobian_reuses_the_residuals_only_at_their_pair_and_samples(
    wrench: ObjectModel, probe: ObjectModel
) -> None:
    """``PolishProblem.jacobian`` takes the point's own row from the last ``residuals`` where the pair is the same.

    It must equal the Jacobian of a fresh problem (which evaluates the point in its batch) bit for bit, after a
    ``residuals`` at that pair, at another pair, and after ``select`` moved the samples. Fails when a stale row is
    reused (seen: the equality after the ``select`` fails when ``select`` keeps the last residuals)."""
    pokes = _pokes(wrench, probe, 3, 4)
    truth = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
    x = truth + np.array([1e-3, -1e-3, 0.02, 5e-4, 0.0, -0.01])
    y = truth - np.array([6e-3, 3e-3, 0.15, 0.0, 5e-4, 0.0])

    def fresh(at: np.ndarray, selected_at: np.ndarray) -> np.ndarray:
        problem = PolishProblem(wrench, probe, pokes, truth, RefineConfig())
        problem.select(selected_at)
        return problem.jacobian(at)

    problem = PolishProblem(wrench, probe, pokes, truth, RefineConfig())
    problem.select(truth)
    problem.residuals(x)
    before = problem.evaluations
    assert np.array_equal(problem.jacobian(x), fresh(x, truth))
    assert problem.evaluations - before == 6  # the point itself was not evaluated again
    problem.residuals(y)
    assert np.array_equal(problem.jacobian(x), fresh(x, truth))
    problem.residuals(x)
    kept = problem.samples
    problem.select(y)  # other samples: the kept residuals are stale
    assert kept.shape != problem.samples.shape or not np.array_equal(kept, problem.samples)
    assert np.array_equal(problem.jacobian(x), fresh(x, y))


def _numpy_errors(problem: PolishProblem, x: np.ndarray) -> tuple[np.ndarray, ...]:
    """The polish's per-sample SDF, e and line tolerances as plain numpy broadcasts (the compiled kernel's answer)."""
    cfg, sdf = problem.cfg, problem.tool.sdf
    t_T_p, ee_T_tool, ee_T_probe = problem._placed(x)
    q = transform_points(t_T_p, problem.samples[None])  # (m, P, S, 3) tool frame
    q_ee = transform_points(ee_T_tool[:, None], q)
    p_ee = transform_points(ee_T_probe[:, None], problem.samples[None])
    tool_w, probe_w = problem.wrench[:, None, 0], problem.wrench[:, None, 1]  # (P, 1, 6)

    def distance(points: np.ndarray, w: np.ndarray) -> np.ndarray:
        return np.linalg.norm(w[..., 3:] - np.cross(points, w[..., :3]), axis=-1) / np.linalg.norm(w[..., :3], axis=-1)

    def sigma(points: np.ndarray, w: np.ndarray) -> np.ndarray:
        lever = np.linalg.norm(w[..., 3:], axis=-1) / np.linalg.norm(w[..., :3], axis=-1)
        spread = np.sqrt(2.0) * problem.line_rel * np.hypot(lever, np.linalg.norm(points, axis=-1))
        return np.hypot(cfg.sigma_line_m, spread)

    d = sdf(q)
    st, sp = sigma(q_ee, tool_w), sigma(p_ee, probe_w)
    e = (d / cfg.sigma_gap_m) ** 2 + (distance(q_ee, tool_w) / st) ** 2 + (distance(p_ee, probe_w) / sp) ** 2
    normal = np.einsum("mij,mpsj->mpsi", ee_T_tool[:, :3, :3], sdf.gradient(q))
    f = tool_w[..., :3]
    f_in = -np.sum(normal * f, axis=-1)
    f_perp = np.linalg.norm(f + f_in[..., None] * normal, axis=-1)
    e += (np.maximum(0.0, f_perp - cfg.mu * f_in) / np.linalg.norm(f, axis=-1) / cfg.sigma_friction) ** 2
    return d, e, st, sp


def test_compiled_contact_errors_equal_the_numpy_broadcasts(wrench: ObjectModel, probe: ObjectModel) -> None:
    """``contact_errors`` (one compiled loop over pairs, pokes and samples) equals the same model as numpy broadcasts
    (the SDF grid's own lookups, ``np.cross``, norms) at pairs about the truth, with and without a wrench offset in
    the line tolerance, including samples far outside the tool's grid. Fails when a term or a frame is wrong (seen:
    the probe's line measured from the tool's EE)."""
    from multiscope_estimator.core.polish.contact_errors import contact_errors  # noqa: PLC0415

    pokes = offset_wrenches(_pokes(wrench, probe, 4, 6), 0.05, np.random.default_rng(2))
    truth = np.concatenate([TOOL_TRUTH, PROBE_TRUTH])
    x = truth + np.random.default_rng(3).normal(0.0, [3e-3, 3e-3, 0.05, 1e-3, 1e-3, 0.02], size=(6, 6))
    x[-1, :2] += 0.5  # the tool half a metre off: every sample beyond the grid
    for rel in (0.0, 0.05):
        problem = PolishProblem(wrench, probe, pokes, truth, RefineConfig(estimate_line_rel=False, sigma_line_rel=rel))
        problem.select(truth)
        cfg = problem.cfg
        tolerances = (cfg.sigma_gap_m, cfg.sigma_line_m, problem.line_rel, cfg.mu, cfg.sigma_friction)
        got = contact_errors(problem.tool.sdf, *problem._placed(x), problem.samples, problem.wrench, tolerances)
        want = _numpy_errors(problem, x)
        assert got.shape == (4, *want[0].shape)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_allclose(g, np.broadcast_to(w, g.shape), rtol=1e-10, atol=1e-12)
    assert np.all(got[0][-1] > 0.4)  # the far pair's samples really were beyond the grid


def test_line_distance_is_the_distance_to_the_wrenchs_line_of_action() -> None:
    """A force f through r0 (torque r0 x f): ``line_distance`` of points equals |(q - r0) x f| / |f|, the
    point-to-line distance of geometry, for a stack of wrenches against a stack of points (one line per row)."""
    from multiscope_estimator.core.geometry.lines import line_distance  # noqa: PLC0415

    rng = np.random.default_rng(8)
    r0, f = rng.normal(size=(5, 1, 3)), rng.normal(size=(5, 1, 3))
    q = rng.normal(size=(5, 7, 3))
    want = np.linalg.norm(np.cross(q - r0, f), axis=-1) / np.linalg.norm(f, axis=-1)
    got = line_distance(q, np.concatenate([f, np.cross(r0, f)], axis=-1))
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-14)
    assert line_distance(q[0, 0], np.zeros(6)) == pytest.approx(0.0)  # no force: no line, and no division by 0
