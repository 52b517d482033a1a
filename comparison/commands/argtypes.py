"""argparse value types shared by the subcommands.

Each raises ``argparse.ArgumentTypeError``; argparse prefixes the option's name, so a bad
value becomes one line ``crosscheck X: error: argument --opt: must be ...`` and exit 2.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable


def positive_float(text: str) -> float:
    """A finite number > 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a positive finite number, got {text!r}"
        ) from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive finite number (> 0), got {text!r}")
    return v


def float_in(lo: float, hi: float) -> Callable[[str], float]:
    """A finite number in the half-open range ``(lo, hi]``."""

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            v = math.nan
        if not (math.isfinite(v) and lo < v <= hi):
            raise argparse.ArgumentTypeError(f"must be a number in ({lo:g}, {hi:g}], got {text!r}")
        return v

    return parse


def int_in(lo: int, hi: int | None = None) -> Callable[[str], int]:
    """An integer in ``[lo, hi]`` (no upper bound when ``hi`` is None)."""
    allowed = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"must be an integer {allowed}, got {text!r}"
            ) from None
        if v < lo or (hi is not None and v > hi):
            raise argparse.ArgumentTypeError(f"must be an integer {allowed}, got {text!r}")
        return v

    return parse


def add_threads_option(parser, max_threads: int) -> None:
    """``--threads N`` (0..``max_threads``) of ``crosscheck bie`` and ``fem``
    (docs/threads.md); each solver package gives its own ``max_threads``."""
    parser.add_argument(
        "--threads",
        type=int_in(0, max_threads),
        default=None,
        metavar="N",
        help=(
            f"BLAS threads of the run, 0..{max_threads} (0: the BLAS libraries' own "
            "setting; default: $CROSSCHECK_THREADS, else 1; docs/threads.md)"
        ),
    )
