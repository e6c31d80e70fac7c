"""Evaluation: the FCL task check against the jaw's geometry, and the quick accuracy suite end to end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from multiscope_evaluation.task import JAW_HALF_WIDTH, SCREW_SIDE, task_success


def test_task_tolerance_is_the_jaw_clearance() -> None:
    clearance = JAW_HALF_WIDTH - SCREW_SIDE / 2  # 12.7 / 2 - 8.9 / 2 = 1.9 mm a side (paper Sec. V-D)
    assert clearance == pytest.approx(1.9e-3)
    assert task_success(np.zeros(3), np.zeros(3))
    for sign in (-1.0, 1.0):
        assert task_success(np.array([sign * (clearance - 2e-4), 0.0, 0.0]), np.zeros(3))
        assert not task_success(np.array([sign * (clearance + 2e-4), 0.0, 0.0]), np.zeros(3))


def test_task_errors_along_the_approach_and_gross_misses() -> None:
    # an error along the jaw axis only changes how deep the head sits: 3 mm either way is fine
    assert task_success(np.array([0.0, 0.003, 0.0]), np.zeros(3))
    assert task_success(np.array([0.0, -0.003, 0.0]), np.zeros(3))
    # far off sideways: no collision at all, but the head is not in the jaw
    assert not task_success(np.array([0.05, 0.0, 0.0]), np.zeros(3))
    # a rotation about the grasp point swings the jaw, 83 mm away, sideways: 2 deg is 2.9 mm at the jaw
    assert not task_success(np.array([0.0, 0.0, np.deg2rad(2.0)]), np.zeros(3))
    # the check is relative: the same error on a displaced truth gives the same answer
    truth = np.array([0.01, -0.005, 0.2])
    assert task_success(truth + np.array([0.001, 0.0, 0.0]), truth) == task_success(
        np.array([0.001, 0.0, 0.0]), np.zeros(3)
    )


@pytest.mark.slow
def test_quick_accuracy_benchmark_runs(tmp_path: Path) -> None:
    from multiscope_bringup import cli  # noqa: PLC0415

    assert cli.main(["benchmark", "accuracy", "--quick", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "accuracy_quick.json").read_text())
    stats = doc["tools"]["wrench"]
    for key in ("tool_trans_cm_mean", "tool_trans_cm_std", "tool_rot_deg_mean", "probe_trans_cm_mean"):
        assert np.isfinite(stats[key])
    assert 0.0 <= stats["task_success_rate"] <= 1.0
    assert stats["tool_trans_cm_mean"] < 3.0  # looser than any target: the code path, not the accuracy
    assert {"random_gt", "loss_ablation", "action_ablation", "clp_init"} <= set(doc)
    assert all((tmp_path / f).exists() for f in doc["figures"])
    # per-trial records carry every action's errors
    assert all(len(r["per_action"]) == len(r["actions_used"]) for r in doc["records"])
