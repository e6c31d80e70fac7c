"""Argument types shared by the verbs."""

from __future__ import annotations

import argparse
from collections.abc import Callable


def float_list(count: int, what: str) -> Callable[[str], tuple[float, ...]]:
    """An argparse type for ``count`` comma-separated floats; ``what`` names them in the error (e.g. "X,Z,THETA")."""

    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in text.split(","))
        except ValueError:
            values = ()
        if len(values) != count:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return values

    return parse
