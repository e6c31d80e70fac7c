"""Reliability at run time: corrupted and disrupted input streams through a real estimator_node.

The cases live in ``multiscope_bringup/reliability/cases.py`` (RELIABILITY.md is rendered from the same cases by
``./multiscope benchmark reliability``); each judges itself, and this asserts every row.
"""

from __future__ import annotations

from typing import Any

import pytest

from multiscope_evaluation.reliability.cases import RUNTIME_CASES, Setup, setup

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def shared(module_ros_context: Any) -> Setup:
    return setup(module_ros_context)


@pytest.mark.parametrize("name", sorted(RUNTIME_CASES))
def test_runtime_case(shared: Setup, name: str) -> None:
    for row in RUNTIME_CASES[name](shared):
        assert row.ok, f"{row.case}: expected {row.expected}; observed {row.observed}"
        assert row.lost == 0, f"{row.case}: {row.lost} messages delivered but not counted"
