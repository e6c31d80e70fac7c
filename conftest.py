"""Workspace-wide pytest hooks, for every test path of pyproject.toml: a skip is a failure (see below)."""

from __future__ import annotations

from typing import Any

import pytest

# A skipped test is a failure unless it names a missing optional dependency (pytest.importorskip's "could not
# import"): a skip must never hide the fault a test exists to catch. Applies to every test path in pyproject.toml.
_SKIPS: list[str] = []


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """Collect the skips whose reason is not a missing optional dependency."""
    if report.skipped and not hasattr(report, "wasxfail"):
        reason = str(report.longrepr[-1]) if isinstance(report.longrepr, tuple) else str(report.longrepr)
        if "could not import" not in reason:
            _SKIPS.append(f"{report.nodeid}: {reason}")


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """Turn a passing run with unexplained skips into a failing one."""
    if _SKIPS and exitstatus == 0:
        session.exitstatus = 1


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """Say which skips failed the run."""
    for line in _SKIPS:
        terminalreporter.write_line(f"SKIP IS A FAILURE: {line}", red=True)
