"""Joint-state pairing for calibration: nearest stamp within tolerance, thinning, and counted rejections."""

from __future__ import annotations

import numpy as np

from multiscope_calibration.core.samples import JointSampleLog


def test_pairs_each_sample_with_the_nearest_partner_within_tolerance() -> None:
    log = JointSampleLog()
    for k in range(10):
        log.add(0, k * 10_000_000, np.full(7, float(k)))  # 100 Hz
    for k in range(10):
        log.add(1, k * 10_000_000 + (3_000_000 if k < 5 else 7_000_000), np.full(7, float(k)))
    stamps, q1, q2 = log.pairs(tolerance_ns=4_000_000, max_pairs=100)
    # the first five are 3 ms apart (paired with the same k); the last five 7 ms late, i.e. 3 ms before k + 1
    assert len(stamps) == 9
    np.testing.assert_array_equal(q1[:5, 0], q2[:5, 0])
    np.testing.assert_array_equal(q2[5:, 0], q1[5:, 0] - 1)
    tight = log.pairs(tolerance_ns=2_000_000, max_pairs=100)
    assert len(tight[0]) == 0


def test_thinning_keeps_first_and_last_and_spreads_evenly() -> None:
    log = JointSampleLog()
    for k in range(1000):
        for arm in (0, 1):
            log.add(arm, k * 1_000_000, np.full(7, float(k)))
    stamps, q1, _ = log.pairs(tolerance_ns=1, max_pairs=11)
    assert len(stamps) == 11
    np.testing.assert_allclose(q1[:, 0], np.linspace(0, 999, 11).round())


def test_rejections_are_counted_not_kept() -> None:
    log = JointSampleLog()
    assert log.add(0, 10, np.zeros(7))
    assert not log.add(0, 10, np.zeros(7))  # repeated stamp
    assert not log.add(0, 5, np.zeros(7))  # backwards
    assert not log.add(0, 20, np.full(7, np.nan))
    assert not log.add(0, 30, np.zeros(6))
    assert log.counts() == (1, 0)
    assert log.rejected == {"stamp_not_increasing": 2, "joint_state_not_finite": 1, "joint_count_changed": 1}
    log.clear()
    assert log.counts() == (0, 0) and not log.rejected
