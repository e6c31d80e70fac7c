"""Shared fixtures of the estimator core tests: built-in models (SDF cached on disk after the first build)."""

from __future__ import annotations

import pytest

from multiscope_estimator.core.geometry.objects import ObjectModel, build_object, load_object


@pytest.fixture(scope="session")
def wrench() -> ObjectModel:
    return load_object("wrench")


@pytest.fixture(scope="session")
def probe() -> ObjectModel:
    return load_object("probe")


@pytest.fixture(scope="session")
def box() -> ObjectModel:
    import trimesh  # noqa: PLC0415

    return build_object(trimesh.creation.box(extents=[0.04, 0.02, 0.06]), "box")
