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


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["sim", "--random-gt", "--gt-offset", "0,0,5"], "do not combine"),
        (["sim", "--tool", "/no/such/tool.stl"], "mesh file not found"),
        (["sim", "--probe", "spanner"], "--probe: unknown object"),
        (["demo", "--in-process", "--tool", "tool.step"], "not a built-in"),
        (["sim", "--gt-offset", "0,0"], "X,Z,THETA_DEG"),
        (["sim", "--fidelity", "realistic"], "--fidelity: unknown fidelity 'realistic'"),
        (["demo", "--in-process", "--fidelity", "friction+wobble"], "unknown fidelity"),
    ],
)
def test_object_and_truth_arguments_fail_in_one_line(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    try:
        rc = cli.main([*argv, "--out", str(tmp_path / "run")])
    except SystemExit as exc:  # argparse's own errors (OneLineParser) exit
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "run").exists()


def test_random_gt_draws_both_objects_inside_the_prior_by_seed() -> None:
    from multiscope_bringup.truth import random_ground_truth  # noqa: PLC0415
    from multiscope_estimator.core.filter.config import MultiScopeConfig  # noqa: PLC0415

    cfg = MultiScopeConfig()
    draws = [random_ground_truth("hex_key", "probe", s) for s in range(6)]
    assert random_ground_truth("hex_key", "probe", 3) == draws[3]  # seeded
    assert len({d[0] for d in draws}) == 6 and len({d[1] for d in draws}) == 6
    for tool, probe in draws:
        for pose, prior in ((tool, cfg.prior_tool), (probe, cfg.prior_probe)):
            assert abs(pose[0]) <= prior.half_x and abs(pose[1]) <= prior.half_z and abs(pose[2]) <= prior.half_theta


@pytest.mark.parametrize(
    ("argv", "error"),
    [
        (["truth_basin", "--first", "5"], "--first 5: tuning never uses the benchmark's seeds (< 1000)"),
        (["poke_oracle", "--seeds", "1001,7"], "seed 7: tuning never uses the benchmark's seeds (< 1000)"),
    ],
)
def test_diagnostics_refuse_the_benchmarks_seeds(
    argv: list[str], error: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """``multiscope diagnose NAME``: the research diagnostics behind the CLI, tuning seeds enforced as before."""
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["diagnose", *argv])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"multiscope diagnose {argv[0]}: error: {error}", err


def test_diagnose_lists_every_diagnostic(capsys: pytest.CaptureFixture[str]) -> None:
    from multiscope_evaluation.diagnose_verb import DIAGNOSTICS  # noqa: PLC0415

    diagnostics = Path(__file__).resolve().parents[1] / "src/multiscope_evaluation/multiscope_evaluation/diagnostics"
    assert set(DIAGNOSTICS) == {p.stem for p in diagnostics.glob("*.py")} - {"__init__"}
    with pytest.raises(SystemExit):
        cli.main(["diagnose", "--help"])
    out = capsys.readouterr().out
    assert all(name in out for name in DIAGNOSTICS), out
