"""The look-ahead over the poses earlier pokes leave open: the curve against a box's geometry, the discrete Bayes."""

from __future__ import annotations

import numpy as np

from multiscope_estimator.core.geometry.objects import ObjectModel
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.policy.lookahead import ambiguity, explaining_curve
from multiscope_estimator.core.policy.ranking import rank

COV = np.diag([4e-4] * 3 + [2.5e-5] * 3)
# two pokes on the box's top face (4 cm wide along x, at z = +3 cm), pushed straight down: the face must pass
# through both contacts, so the rotation and z are pinned and x is free while both stay on the face (+-1 cm)
CONTACTS = np.array([[-0.01, 0.0, 0.03], [0.01, 0.0, 0.03]])
PUSHES = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, -1.0]])
HALF = (0.026, 0.026, float(np.deg2rad(45.0)))
GRID = (0.002, 0.002, float(np.deg2rad(3.0)))


def test_the_curve_is_the_box_sliding_along_the_face_both_contacts_lie_on(box: ObjectModel) -> None:
    curve = explaining_curve(box, np.zeros(3), CONTACTS, PUSHES, HALF, GRID, float(np.deg2rad(35.0)), 60)
    np.testing.assert_allclose(curve[0], np.zeros(3))  # the estimate first
    np.testing.assert_allclose(curve[:, 1], 0.0, atol=3e-4)  # z pinned
    np.testing.assert_allclose(curve[:, 2], 0.0, atol=1e-9)  # the rotation pinned (the face through both points)
    # x free over the face: both contacts on the 4 cm face means x within +-1 cm (the independent answer)
    assert curve[:, 0].min() < -0.008 and curve[:, 0].max() > 0.008
    assert np.all(np.abs(curve[:, 0]) <= 0.01 + 3e-4)


def test_ambiguity_is_the_rms_distance_the_posterior_leaves() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.03, 0.0]])
    d01, d12 = 0.01, np.hypot(0.01, 0.03)
    depths = np.array([[0.0, 0.1, 0.2], [0.05, 0.05, 0.05], [0.05, 0.05, 0.2], [0.05, 0.0, 0.0]])
    hits = np.array([[True] * 3, [True] * 3, [True] * 3, [True, False, False]])
    got = ambiguity(depths, hits, poses, 0.002, 0.1)
    d2 = np.array([[0.0, d01**2, 0.03**2], [d01**2, 0.0, d12**2], [0.03**2, d12**2, 0.0]])
    np.testing.assert_allclose(got[0], 0.0, atol=1e-9)  # every pose told apart
    np.testing.assert_allclose(got[1], -np.sqrt(d2.sum() / 9))  # none told apart: the prior's RMS distance
    np.testing.assert_allclose(got[2], -np.sqrt(d01**2 / 3))  # poses 0 and 1 alike, 2 apart
    np.testing.assert_allclose(got[3], -np.sqrt(d12**2 / 3))  # a miss is seen: 1 and 2 alike, 0 apart


def test_the_lookahead_ranks_first_a_line_that_tells_the_slide_apart(box: ObjectModel) -> None:
    """After two pokes down on the top face, a push along x (the free slide) scores best; one more down, worst."""
    n = 30
    rng = np.random.default_rng(3)
    poses = rng.normal(0.0, [2e-4, 2e-4, 1e-3], (n, 3))
    past = [(CONTACTS[i][None], np.ones(1)) for i in range(2)]
    cfg = PolicyConfig(lookahead_at=2, novelty_bin=0.0, n_candidates=200)
    ranking = rank(box, poses, np.ones(n), COV, cfg, None, past, PUSHES)
    along_x = np.abs(ranking.approaches_ee[:, 0]) > 0.9
    down = ranking.approaches_ee[:, 2] < -0.9
    assert along_x.any() and down.any()
    assert along_x[0]
    # a line down the middle of the top face (met at every slide) tells nothing of the slide: the posterior is the
    # curve's spread, about the RMS distance of two points uniform over 2 cm (2 cm / sqrt 6 = 0.82 cm); nearer the
    # face's edges a line misses at some slides, which tells a little; along x the 2 mm depth noise is what stays
    middle = down & (np.abs(ranking.points_ee[:, 0]) < 0.009)
    assert middle.sum() >= 5
    assert np.all(ranking.score[middle] < -0.006)
    assert ranking.score[down].max() < ranking.score[along_x].min()
    assert np.all(ranking.score[along_x] > -0.003)
    # off (the design at the particles): the same candidates, scored otherwise
    plain = rank(box, poses, np.ones(n), COV, PolicyConfig(novelty_bin=0.0, n_candidates=200), None, past, PUSHES)
    assert not np.allclose(np.sort(plain.score), np.sort(ranking.score))
