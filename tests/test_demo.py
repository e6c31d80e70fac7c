"""`multiscope demo` runs end to end and writes its result; it refuses to overwrite."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from multiscope_bringup import cli


def test_demo_writes_result(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert cli.main(["demo", "--actions", "1", "--out", str(out)]) == 0
    data = json.loads((out / "result.json").read_text())
    assert len(data["actions"]) == 1
    assert data["commit"]
    assert "tool_err_cm" in capsys.readouterr().out
    assert cli.main(["demo", "--actions", "1", "--out", str(out)]) == 2


def test_demo_unknown_tool_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["demo", "--tool", "spanner", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "unknown object" in err
