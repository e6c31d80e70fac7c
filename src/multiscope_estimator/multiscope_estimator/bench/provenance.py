"""Commit, machine and date stamped on every benchmark output."""

from __future__ import annotations

import datetime
import json
import os
import platform
import subprocess
from typing import Any


def provenance() -> dict[str, str]:
    """``commit`` (with ``-dirty`` when the tree has changes), ``machine`` and ``date`` (UTC, ISO 8601)."""
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True, check=True
        ).stdout.strip()
        commit += "-dirty" if dirty else ""
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    cpu = "unknown cpu"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    machine = f"{platform.node()} ({cpu}, {os.cpu_count()} cores, {platform.system()} {platform.machine()})"
    return {
        "commit": commit,
        "machine": machine,
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }


def append_stamped(path: str | os.PathLike[str], fields: dict[str, Any]) -> dict[str, Any]:
    """Append ``fields`` stamped with ``provenance()`` as one JSON line to ``path``; returns the stamped record.

    The one home of the tuning scripts' run logs (``benchmarks/results/*.jsonl``, BENCHMARKS.md lists every run).
    """
    doc = {**provenance(), **fields}
    with open(path, "a", encoding="utf-8") as f:
        f.write(json.dumps(doc) + "\n")
    return doc


def read_stamped(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """Every record ``append_stamped`` wrote to ``path``, oldest first (blank lines skipped; no file: none)."""
    if not os.path.exists(path):
        return []
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]
