"""Shared fixtures: an isolated ROS 2 context per test (own domain id, localhost discovery)."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import Any

import pytest

# Localhost discovery for every test process, set before any rclpy import initialises the middleware.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.pop("ROS_LOCALHOST_ONLY", None)


@contextlib.contextmanager
def _isolated_context() -> Iterator[Any]:
    rclpy = pytest.importorskip("rclpy")
    from domain_coordinator import domain_id  # noqa: PLC0415  (only with the sourced workspace)

    with domain_id() as did:
        ctx = rclpy.context.Context()
        rclpy.init(context=ctx, domain_id=int(did))
        try:
            yield ctx
        finally:
            ctx.try_shutdown()


@pytest.fixture
def ros_context() -> Iterator[Any]:
    """An initialised rclpy Context on a domain id reserved for this test (domain_coordinator)."""
    with _isolated_context() as ctx:
        yield ctx


@pytest.fixture(scope="module")
def module_ros_context() -> Iterator[Any]:
    """The same, shared by the tests of one module (for setups too costly to repeat per test)."""
    with _isolated_context() as ctx:
        yield ctx
