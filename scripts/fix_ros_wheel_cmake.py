"""Rewrite the ros-jazzy PyPI wheels' CMake files to this interpreter's include paths.

The wheels were built under ``/opt/python/cp311-cp311`` and their installed ``*.cmake`` files name that machine's
Python and numpy include directories, so CMake fails with "includes non-existent path". This rewrites the two
strings in place. It is idempotent: a second run finds nothing to change.
"""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path

import numpy

WHEEL_NUMPY_INCLUDE = "/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include"
WHEEL_PYTHON_INCLUDE = "/opt/python/cp311-cp311/include/python3.11"


def main() -> int:
    """Rewrite every ``$PREFIX/share/**/*.cmake`` that names the wheel build machine's include dirs."""
    replacements = {
        # numpy first: the python include path is not a prefix of it, but keep the longest match first anyway
        WHEEL_NUMPY_INCLUDE: numpy.get_include(),
        WHEEL_PYTHON_INCLUDE: sysconfig.get_paths()["include"],
    }
    changed = 0
    for path in (Path(sys.prefix) / "share").rglob("*.cmake"):
        text = path.read_text(encoding="utf-8")
        new = text
        for old, repl in replacements.items():
            new = new.replace(old, repl)
        if new != text:
            path.write_text(new, encoding="utf-8")
            changed += 1
    print(f"fix_ros_wheel_cmake: rewrote {changed} CMake file(s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
