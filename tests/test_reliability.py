"""Reliability at run time: corrupted and disrupted input streams through a real estimator_node.

The cases live in ``multiscope_bringup/reliability/cases.py`` (RELIABILITY.md is rendered from the same cases by
``./multiscope benchmark reliability``); each judges itself, and this asserts every row.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from multiscope_evaluation.reliability.cases import RUNTIME_CASES, Setup, setup

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def shared() -> Iterator[Setup]:
    rclpy = pytest.importorskip("rclpy")
    from domain_coordinator import domain_id  # noqa: PLC0415

    with domain_id() as did:
        ctx = rclpy.context.Context()
        rclpy.init(context=ctx, domain_id=int(did))
        try:
            yield setup(ctx)
        finally:
            ctx.try_shutdown()


@pytest.mark.parametrize("name", sorted(RUNTIME_CASES))
def test_runtime_case(shared: Setup, name: str) -> None:
    for row in RUNTIME_CASES[name](shared):
        assert row.ok, f"{row.case}: expected {row.expected}; observed {row.observed}"
        assert row.lost == 0, f"{row.case}: {row.lost} messages delivered but not counted"
