"""Isolation: no code execution or unpickling of anything that comes from parameters, bags or caches.

A source scan (an independent check of the rule, not of behaviour): the shipped packages never call ``eval``/``exec``,
never import ``pickle``, never use ``yaml.load`` (only ``safe_load``), and load numpy caches with
``allow_pickle=False``. The one pickle channel is multiprocessing's private pipe to the node's own worker process
(``node/remote_filter.py``), which carries only what the node itself sent.
"""

from __future__ import annotations

import re
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
FORBIDDEN = {
    r"\beval\(": "eval",
    r"\bexec\(": "exec",
    r"^\s*(import pickle|from pickle)": "pickle import",
    r"yaml\.load\(": "yaml.load (use safe_load)",
    r"allow_pickle\s*=\s*True": "allow_pickle=True",
    r"\bmarshal\b|\bshelve\b|\bdill\b": "other unpicklers",
}


def test_no_code_execution_or_unpickling_in_the_packages() -> None:
    hits = []
    for path in SRC.rglob("*.py"):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            for pattern, what in FORBIDDEN.items():
                if re.search(pattern, line):
                    hits.append(f"{path.relative_to(SRC)}:{n}: {what}")
    assert not hits, hits
    assert (
        "allow_pickle=False" in (SRC / "multiscope_estimator/multiscope_estimator/core/geometry/objects.py").read_text()
    )


def test_tests_use_their_own_domain_and_localhost() -> None:
    conftest = (Path(__file__).parent / "conftest.py").read_text(encoding="utf-8")
    assert 'os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"' in conftest
    assert "domain_coordinator" in conftest


def test_no_runtime_package_imports_the_evaluation_package() -> None:
    """Evaluation sits on top: the runtime packages work (and ship) without it; the CLI only names its verb module."""
    pattern = re.compile(r"^\s*(from|import)\s+multiscope_evaluation\b")
    hits = []
    for pkg in ("multiscope_estimator", "panda_sim_bridge", "calibration", "multiscope_bringup"):
        for path in (SRC / pkg).rglob("*.py"):
            hits += [
                f"{path.relative_to(SRC)}:{n}"
                for n, line in enumerate(path.read_text().splitlines(), 1)
                if pattern.match(line)
            ]
    assert not hits, hits
    assert (SRC / "multiscope_evaluation/multiscope_evaluation/accuracy.py").is_file()
