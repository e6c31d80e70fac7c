"""The ./multiscope front end: help lists every verb; bad input is one line on stderr with exit status 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from multiscope_bringup import cli

ROOT = Path(__file__).resolve().parents[1]


def test_help_lists_every_verb(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for verb in ("demo", "sim", "estimate", "replay", "calibrate", "report", "benchmark"):
        assert verb in out


def test_unknown_verb_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["frobnicate"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "unknown verb 'frobnicate'" in err


def test_bad_option_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main(["demo", "--no-such-option"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "Traceback" not in err


def test_root_script_dispatches() -> None:
    proc = subprocess.run([str(ROOT / "multiscope"), "nope"], capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("multiscope: error: unknown verb")
    assert "Traceback" not in proc.stderr


def test_python_is_311() -> None:
    assert sys.version_info[:2] == (3, 11)
