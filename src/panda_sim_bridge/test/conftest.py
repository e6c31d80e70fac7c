"""Fixtures of panda_sim_bridge's DDS tests."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
import rclpy


@pytest.fixture
def context() -> Iterator[Any]:
    """An initialised rclpy Context on a domain id reserved for this test (domain_coordinator)."""
    from domain_coordinator import domain_id  # noqa: PLC0415

    with domain_id() as did:
        ctx = rclpy.context.Context()
        rclpy.init(context=ctx, domain_id=int(did))
        yield ctx
        ctx.try_shutdown()
