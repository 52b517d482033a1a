"""One checked quantity of a verification case: reference, computed, error, tolerance.

Three kinds of check, each judged here and nowhere else:

* ``abs``: ``|computed - reference| <= tolerance``;
* ``rel``: ``|computed / reference - 1| <= tolerance``;
* ``bound``: an error measure computed by the case (a maximum over a series, an L2 norm
  of a profile difference) ``<= tolerance``; ``reference`` and ``computed`` are then the
  values where it is largest, when the case has them, and ``error`` is the measure;
* ``window``: ``lo <= computed <= hi`` (observed orders of convergence); ``reference``
  is the design value, ``error`` is ``None``;
* ``match``: a yes/no check whose tolerance is a sentence (two event sequences equal,
  each event within one step); ``error`` is ``None``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

__all__ = ["Quantity", "q_abs", "q_bound", "q_match", "q_rel", "q_window"]


@dataclass
class Quantity:
    """A checked quantity (JSON-able through :meth:`to_json`).

    Attributes
    ----------
    name : str
        What is compared, with its unit (``"a(0) [m]"``).
    kind : {"abs", "rel", "bound", "window", "match"}
        How ``error`` is formed and judged (module notes).
    reference, computed : float or None
        The reference value and the value of the code under test.
    error : float or None
        The error measure that is judged (None for a window).
    tolerance : float, [lo, hi] or str
        The bound on ``error``, the window of ``computed``, or what must match.
    passed : bool
        The verdict.
    where : str
        Where the error is measured (``"t = 0.97"``), or ``""``.
    given : bool
        The reference is a number written by its source (a published or closed-form
        constant: printed as given), not one computed by the case.
    """

    name: str
    kind: str
    reference: float | None
    computed: float | None
    error: float | None
    tolerance: Any
    passed: bool
    where: str = ""
    given: bool = False

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> Quantity:
        return cls(**d)

    @property
    def ratio(self) -> float:
        """Error over tolerance (1 at the limit); a window: distance from its centre over
        its half width; a match: 0 or inf. Picks the governing quantity of a case."""
        if self.kind == "match":
            return 0.0 if self.passed else math.inf
        if self.kind == "window":
            lo, hi = self.tolerance
            if self.computed is None or not math.isfinite(self.computed):
                return math.inf
            return abs(self.computed - 0.5 * (lo + hi)) / (0.5 * (hi - lo))
        if self.error is None or not math.isfinite(self.error):
            return math.inf
        if not self.tolerance:  # an exact requirement: met (0) or not (inf)
            return 0.0 if self.error <= 0 else math.inf
        return self.error / self.tolerance


def _finite(x) -> bool:
    return x is not None and math.isfinite(float(x))


def q_abs(
    name: str, reference: float, computed: float, tol: float, where: str = "", given: bool = False
) -> Quantity:
    """``|computed - reference| <= tol`` (``given``: the reference is a written number)."""
    err = abs(float(computed) - float(reference)) if _finite(computed) else math.nan
    return Quantity(
        name, "abs", float(reference), float(computed), err, tol, err <= tol, where, given
    )


def q_rel(name: str, reference: float, computed: float, tol: float, where: str = "") -> Quantity:
    """``|computed / reference - 1| <= tol``."""
    err = abs(float(computed) / float(reference) - 1.0) if _finite(computed) else math.nan
    return Quantity(name, "rel", float(reference), float(computed), err, tol, err <= tol, where)


def q_bound(
    name: str,
    error: float,
    tol: float,
    reference: float | None = None,
    computed: float | None = None,
    where: str = "",
) -> Quantity:
    """An error measure formed by the case, ``error <= tol``."""
    err = float(error)
    ok = math.isfinite(err) and err <= tol
    ref = None if reference is None else float(reference)
    comp = None if computed is None else float(computed)
    return Quantity(name, "bound", ref, comp, err, tol, ok, where)


def q_window(
    name: str, computed: float, lo: float, hi: float, design: float | None = None, where: str = ""
) -> Quantity:
    """``lo <= computed <= hi`` (``design``: the value theory gives, shown as reference)."""
    c = float(computed)
    ok = math.isfinite(c) and lo <= c <= hi
    ref = None if design is None else float(design)
    return Quantity(name, "window", ref, c, None, [float(lo), float(hi)], ok, where, True)


def q_match(name: str, passed: bool, requirement: str, where: str = "") -> Quantity:
    """A yes/no check: ``requirement`` says what must hold, ``where`` what was found."""
    return Quantity(name, "match", None, None, None, requirement, bool(passed), where)
