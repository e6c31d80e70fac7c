"""The workspace's nodes as child processes: start one from ``install/``, stop a group with SIGINT, read its counts.

Shared by ``multiscope sim`` / ``replay`` (the live system) and the load benchmark.
"""

from __future__ import annotations

import json
import signal
import subprocess
from collections.abc import Iterable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[3]


def start_node(exe: str, params: dict[str, Any], env: dict[str, str], log: Path) -> subprocess.Popen[bytes]:
    """``install/<exe> --ros-args -p k:=v ...`` (lists as JSON), output to ``log``."""
    cmd = [str(ROOT / "install" / exe), "--ros-args"]
    for k, v in params.items():
        cmd += ["-p", f"{k}:={json.dumps(v) if isinstance(v, list) else v}"]
    return subprocess.Popen(cmd, env=env, stdout=log.open("wb"), stderr=subprocess.STDOUT)


def stop_all(procs: Iterable[subprocess.Popen[bytes]], timeout_s: float) -> None:
    """SIGINT every process still running (in the given order), wait up to ``timeout_s`` each, then kill."""
    procs = list(procs)
    for proc in procs:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in procs:
        try:
            proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()


def _last_printed(log: Path, prefix: str) -> str | None:
    """What follows ``prefix`` on the last line of ``log`` that starts with it; None if none (or no log)."""
    try:
        lines = log.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return None
    for line in reversed(lines):
        if line.startswith(prefix):
            return line[len(prefix) :]
    return None


def estimator_final_counts(log: Path) -> dict[str, int] | None:
    """The per-input receive counts estimator_node printed on exit (its log), None when it did not get there."""
    from multiscope_estimator.node.estimator_node import FINAL_COUNTS_PREFIX  # noqa: PLC0415  (imports rclpy)

    text = _last_printed(log, FINAL_COUNTS_PREFIX)
    return None if text is None else {str(k): int(v) for k, v in json.loads(text).items()}


def estimator_longest_pause(log: Path) -> float | None:
    """The longest pause between input drains estimator_node printed on exit (s), None when it did not get there."""
    from multiscope_estimator.node.estimator_node import LONGEST_PAUSE_PREFIX  # noqa: PLC0415  (imports rclpy)

    text = _last_printed(log, LONGEST_PAUSE_PREFIX)
    return None if text is None else float(text)


def estimator_counts(log: Path, bag: Path) -> tuple[dict[str, int], str]:
    """The estimator's per-input receive counts and their source: its final line in ``log``, else ``bag``'s status.

    The last recorded status can be up to 1 s stale; it is the fallback when the node did not exit cleanly.
    """
    final = estimator_final_counts(log)
    if final is not None:
        return final, "final counts"
    return estimator_received(bag), "last status (may be stale)"


def estimator_received(bag: Path) -> dict[str, int]:
    """The estimator's per-input receive counts from its last recorded EstimatorStatus (up to 1 s stale)."""
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    from multiscope_bringup.bag import typestore  # noqa: PLC0415

    with AnyReader([bag], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == "/multiscope/status"]
        last: Any = None
        for conn, _, raw in reader.messages(connections=conns):
            last = reader.deserialize(raw, conn.msgtype)
    if last is None:
        return {}
    return {str(n): int(c) for n, c in zip(last.input_names, last.received, strict=True)}
