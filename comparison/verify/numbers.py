"""The dossier prints numbers by the reports' one rounding rule
(:mod:`comparison.report.numbers`): computed values 4 significant digits, computed errors
2, given numbers (tolerances, published and closed-form constants) as given.

Every number of the index and the case pages (Markdown and HTML alike) goes through
:func:`value`, :func:`error`, :func:`given` or :func:`tolerance`, so a quantity is never
printed with two precisions; each case's ``case.json`` keeps the full-precision numbers.
"""

from __future__ import annotations

from comparison.report.numbers import ROUNDING_RULE
from comparison.report.numbers import fmt as _fmt

__all__ = ["RULE", "error", "given", "tolerance", "value"]

#: the rule as printed on every page
RULE = ROUNDING_RULE + " Each case's case.json holds the full-precision numbers."


def value(x: float | None) -> str:
    """A computed value (4 significant digits)."""
    return _fmt(x, "value")


def error(x: float | None) -> str:
    """A computed error (2 significant digits)."""
    return _fmt(x, "error")


def given(x: float | None) -> str:
    """A number written by a source or by the case (printed as given)."""
    return _fmt(x, "given")


def tolerance(tol) -> str:
    """A tolerance: a bound (``≤ 0.01``), a window ``[lo, hi]`` of a value, or a
    requirement in words (printed as it is); bounds are given numbers."""
    if isinstance(tol, str):
        return tol
    if isinstance(tol, (list, tuple)):
        return f"in [{given(tol[0])}, {given(tol[1])}]"
    return f"≤ {given(tol)}"
