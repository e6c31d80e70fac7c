"""The one place the core compiles Python loops to machine code (numba), and with which settings.

Some of the filter's maths is a tiny problem solved hundreds of thousands of times per poke (a friction-cone fit per
contact particle, a trilinear SDF lookup per point): as numpy array programs those spent most of their time in
interpreter overhead, a few microseconds per operation on arrays of a few hundred elements. numba compiles the
per-problem loop instead.

Settings:
- a signature per kernel: it is compiled when its module is imported, not by its first call (the first poke is as
  fast as the others); callers pass C-contiguous float64 arrays, as a signature matches nothing else;
- ``cache=True``: the compiled code is kept beside the module (``__pycache__``; numba falls back to a per-user cache
  where that is not writable), so only the first process after an install compiles (1-2 s a kernel; loading one is
  about 0.1 s). numba checks only the kernel's own file against its cache: a kernel that calls kernels of other
  modules names them (``uses``), and their source is part of its cache's name, so editing a callee recompiles it
  (without: a stale callee, silently; seen when a test meant to fail did not);
- ``nogil=True``: the node's other threads run while a kernel does;
- ``error_model="numpy"``: a float division by zero gives inf or NaN as in numpy (numba's default raises);
- no ``fastmath``: IEEE arithmetic in the order written, so results do not depend on the compiler's reassociation.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import TypeVar, cast

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

F = TypeVar("F", bound=Callable[..., object])


def kernel(signature: str, uses: tuple[ModuleType, ...] = ()) -> Callable[[F], F]:
    """Decorator: compile a function of scalars and numpy arrays for ``signature``, with the core's settings.

    ``signature`` is in numba's notation, e.g. ``"void(float64[:, ::1], float64[::1])"``; the compiled function is
    typed as the Python one. ``uses``: the other modules whose kernels it calls (their source keys its cache).
    """

    def compile_(fn: F) -> F:
        if uses:  # numba names the cache files by the qualified name: a digest of the callees' source in it
            digest = hashlib.sha1(b"".join(Path(str(m.__file__)).read_bytes() for m in uses)).hexdigest()[:12]
            fn.__qualname__ = f"{fn.__qualname__}_{digest}"
        return cast(F, numba.njit(signature, cache=True, nogil=True, error_model="numpy")(fn))

    return compile_


def contiguous(x: ArrayLike) -> NDArray[np.float64]:
    """``x`` as a kernel takes it: C-contiguous float64 (``x`` itself where it already is, else a copy)."""
    return np.ascontiguousarray(x, dtype=np.float64)
