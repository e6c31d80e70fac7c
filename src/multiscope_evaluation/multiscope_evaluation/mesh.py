"""Mesh benchmark: time and peak memory of building an object model from meshes of several sizes, open and closed.

Each case runs in a fresh subprocess (so its peak resident memory is its own) on the wrench subdivided to at least
N triangles, closed or with 2 % of its triangles removed (open), written to a binary STL and loaded by path with the
SDF cache off: parse, checks, SDF grid, surface samples, exactly what the estimator does with a user's file.
Targets (issue 12): at most 20 s and 2 GiB for up to 200,000 triangles, watertight or not.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from multiscope_estimator.bench.provenance import provenance
from multiscope_estimator.core.geometry.objects import load_mesh

SIZES = (3_000, 12_000, 50_000, 200_000)
TARGET_S = 20.0
TARGET_GB = 2.0
_CHILD = """
import resource, sys, time
from multiscope_estimator.core.geometry.objects import load_object
t0 = time.perf_counter()
model = load_object(sys.argv[1], use_cache=False)
print(time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 2**30)
"""


def benchmark_mesh(min_triangles: int, open_mesh: bool) -> trimesh.Trimesh:
    """The wrench subdivided to at least ``min_triangles``; ``open_mesh``: 2 % of the triangles removed (seeded)."""
    mesh = load_mesh("wrench")
    while len(mesh.faces) < min_triangles:
        mesh = mesh.subdivide()
    if open_mesh:
        keep = np.random.default_rng(0).random(len(mesh.faces)) > 0.02
        mesh = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    return mesh


def run_mesh_benchmark(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Run every case, print a table with the verdicts and write ``mesh.json``; returns the document."""
    rows: list[dict[str, Any]] = []
    head = f"{'triangles':>10} {'mesh':>7} {'build s':>8} {'peak GiB':>9}"
    print(f"{head}  target (<= {TARGET_S:g} s, {TARGET_GB:g} GiB)")
    with tempfile.TemporaryDirectory() as tmp:
        for size in SIZES[:2] if quick else SIZES:
            for open_mesh in (False, True):
                mesh = benchmark_mesh(size, open_mesh)
                path = Path(tmp) / f"wrench_{size}_{'open' if open_mesh else 'closed'}.stl"
                mesh.export(path)
                child = subprocess.run(
                    [sys.executable, "-c", _CHILD, str(path)], check=False, capture_output=True, text=True, timeout=600
                )
                if child.returncode != 0:
                    raise RuntimeError(f"building {path.name} failed: {child.stderr.strip().splitlines()[-1:]}")
                seconds, peak = (float(v) for v in child.stdout.split())
                met = seconds <= TARGET_S and peak <= TARGET_GB
                rows.append(
                    {
                        "triangles": len(mesh.faces),
                        "watertight": bool(mesh.is_watertight),
                        "build_s": round(seconds, 2),
                        "peak_gib": round(peak, 3),
                        "target_met": met,
                    }
                )
                kind = "closed" if mesh.is_watertight else "open"
                print(f"{len(mesh.faces):>10} {kind:>7} {seconds:8.2f} {peak:9.3f}  {'met' if met else 'MISSED'}")
    doc = {
        **provenance(),
        "quick": quick,
        "targets": {"build_s": TARGET_S, "peak_gib": TARGET_GB, "up_to_triangles": 200_000},
        "cases": rows,
        "all_targets_met": all(r["target_met"] for r in rows),
    }
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / ("mesh_quick.json" if quick else "mesh.json")).write_text(json.dumps(doc, indent=2) + "\n")
    return doc
