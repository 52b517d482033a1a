"""The runner's progress bar: tqdm over simulated time, sized for the terminal behind it."""

from __future__ import annotations

import os
import shutil
import sys

from tqdm import tqdm

#: (columns, lines) assumed for a terminal that reports no size
FALLBACK_SIZE = (80, 24)


def terminal_size(stream) -> tuple[int, int]:
    """(columns, lines) of the terminal behind ``stream``; a size it does not report (0,
    as on a pty nobody sized, or an error) comes from ``COLUMNS``/``LINES``
    (:func:`shutil.get_terminal_size`), else from :data:`FALLBACK_SIZE`.

    tqdm reads the size itself and takes a reported 0 as -1: -1 columns print an empty
    line instead of the bar, -1 lines hide the bar (and Python 3.11's ``shutil`` passes
    a reported 0 on as well).
    """
    cols = lines = 0
    try:
        cols, lines = os.get_terminal_size(stream.fileno())
    except (AttributeError, ValueError, OSError):
        pass
    if cols <= 0 or lines <= 0:
        env_cols, env_lines = shutil.get_terminal_size(FALLBACK_SIZE)
        cols, lines = cols if cols > 0 else env_cols, lines if lines > 0 else env_lines
    return (cols if cols > 0 else FALLBACK_SIZE[0], lines if lines > 0 else FALLBACK_SIZE[1])


def progress_bar(label: str, total: float, quiet: bool):
    """tqdm bar over simulated time on a terminal's stderr; returns ``(callback, close)``.

    The callback takes ``(step, t, a)``, t in k t/a_cr^2 and a in a_cr (both solvers
    report so: the FE through :func:`comparison.adapters.run_fem`). Off (``None``) when
    ``quiet`` or when stderr is not a terminal (a log file gets no bar).
    """
    stream = sys.stderr
    if quiet or not stream.isatty():
        return None, lambda: None
    cols, lines = terminal_size(stream)
    bar = tqdm(
        total=round(total, 6),
        desc=f"{label:>11}",
        unit="t",
        leave=True,
        file=stream,
        ncols=cols,
        nrows=lines,
        dynamic_ncols=False,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.3f}/{total:.3f} "
        "[{elapsed}<{remaining}{postfix}]",
    )

    def cb(step: int, t: float, a: float) -> None:
        bar.n = round(float(t), 6)
        bar.set_postfix_str(f"step={int(step)} a={float(a):.4f}", refresh=False)
        bar.refresh()

    return cb, bar.close
