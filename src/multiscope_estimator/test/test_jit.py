"""The core's compiled kernels (``core/common/jit.py``): a cached kernel sees its callees' edits."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

CALLEE = """from multiscope_estimator.core.common.jit import kernel


@kernel("float64(float64)")
def value(x):
    return x + {offset}
"""
CALLER = """import callee
from multiscope_estimator.core.common.jit import kernel


@kernel("float64(float64)", uses={uses})
def twice(x):
    return 2.0 * callee.value(x)


print(twice(1.0))
"""


def _run(folder: Path) -> float:
    out = subprocess.run([sys.executable, "caller.py"], cwd=folder, capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


def test_a_cached_kernel_recompiles_when_a_kernel_it_uses_changes(tmp_path: Path) -> None:
    """numba checks a cached kernel against its own file only; with ``uses`` naming the callee's module, editing the
    callee (and not the caller) must change the caller's answer in the next process. Fails without the digest in
    the cache's name (the caller then keeps the first callee's code: 4.0 twice)."""
    (tmp_path / "caller.py").write_text(CALLER.format(uses="(callee,)"))
    (tmp_path / "callee.py").write_text(CALLEE.format(offset=1.0))
    assert _run(tmp_path) == 4.0
    (tmp_path / "callee.py").write_text(CALLEE.format(offset=2.0))
    assert _run(tmp_path) == 6.0
    assert len(list((tmp_path / "__pycache__").glob("caller.twice_*.nbi"))) == 2  # cached, one per callee digest
