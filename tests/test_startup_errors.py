"""Reliability at start-up and with bad bags: the cases of ``reliability/startup.py``, each asserted."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from multiscope_evaluation.reliability.cases import CaseResult
from multiscope_evaluation.reliability.startup import cli_cases, node_cases, process_cases


def _check(rows: list[CaseResult]) -> None:
    assert rows
    bad = [f"{r.case}: expected {r.expected}; observed {r.observed}" for r in rows if not r.ok]
    assert not bad, "\n".join(bad)


def test_cli_and_bag_errors(tmp_path: Path) -> None:
    _check(cli_cases(tmp_path))


@pytest.mark.ros
def test_estimator_configure_errors(ros_context: Any, tmp_path: Path) -> None:
    _check(node_cases(ros_context, tmp_path))


@pytest.mark.ros
def test_executables_refuse_bad_parameters_in_one_line(tmp_path: Path) -> None:
    _check(process_cases(tmp_path))
