"""The one rounding rule of every reported number (tables, figure labels, notes).

Three kinds of number, so that a reader can tell from the digits what a number is:

* ``"value"``: a computed quantity (a radius, a peak pressure, a scale, a wall time):
  4 significant digits, trailing zeros kept (0.7800 and 0.7826 carry the same digits);
* ``"error"``: a computed error, difference or ratio (relative differences, the share of
  a tolerance used): 2 significant digits, trailing zeros kept;
* ``"given"``: a number the user or the paper wrote (scene inputs, tolerances, the
  paper's quoted values, time levels k dt): printed as given, up to 6 significant digits
  so that round-off (0.9700000000000001) does not show.

Integers print as integers, exact zeros as ``0``, booleans as yes/no, None as a dash.
"""

from __future__ import annotations

import math
from typing import Any, Literal

Kind = Literal["value", "error", "given"]

#: significant digits per kind (``given`` strips trailing zeros, the others keep them)
DIGITS = {"value": 4, "error": 2, "given": 6}

#: the rule in words, printed once on every report page
ROUNDING_RULE = (
    "Rounding: computed values carry 4 significant digits, computed errors, differences "
    "and ratios 2 (trailing zeros kept, so 0.7800 and 0.7826 are equally precise); inputs, "
    "tolerances, time levels and the paper's numbers are printed as given. Integers are "
    "exact; '–' means no number."
)


def fmt(v: Any, kind: Kind = "value") -> str:
    """Format ``v`` by the report's rounding rule (module notes).

    Parameters
    ----------
    v : any
        A number (int, float, numpy scalar), bool, None or text (returned as is).
    kind : {"value", "error", "given"}
        Which digits apply: computed value, computed error/ratio, or a given number.

    Returns
    -------
    str
        The printed form, e.g. ``fmt(0.78, "value") == "0.7800"``,
        ``fmt(0.002431, "error") == "0.0024"``, ``fmt(0.97, "given") == "0.97"``.
    """
    if kind not in DIGITS:
        raise ValueError(f"kind must be one of {sorted(DIGITS)}, got {kind!r}")
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int) or (hasattr(v, "dtype") and getattr(v.dtype, "kind", "") in "iu"):
        return str(int(v))
    if not isinstance(v, float) and not hasattr(v, "__float__"):
        return str(v)
    x = float(v)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == 0.0:
        return "0"
    n = DIGITS[kind]
    if kind == "given":
        return f"{x:.{n}g}"
    return _significant(x, n)


def _significant(x: float, n: int) -> str:
    """``x`` rounded to ``n`` significant digits, trailing zeros kept; fixed notation for
    1e-4 <= |x| < 1e6 (so that 12% and 150% read as such), scientific outside."""
    mant = f"{x:.{n - 1}e}"  # rounding first: 9.99996 -> 1.000e+01 sets the exponent
    e = int(mant.split("e")[1])
    if -4 <= e < 6:
        return f"{float(mant):.{max(n - 1 - e, 0)}f}"
    return mant


def pct(v: float | None) -> str:
    """A ratio as a percentage by the ``error`` rule: ``pct(0.1234) == "12%"``."""
    return "–" if v is None else fmt(100.0 * v, "error") + "%"
