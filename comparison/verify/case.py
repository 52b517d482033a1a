"""A verification case: what it verifies, against which reference, and how it is run.

The static description (purpose, reference, source, uncertainty, method) lives here in
code; what a run produces (the quantities and the series its figures are drawn from) is a
JSON-able dict, stored by the sweep and reused by a rerun (:mod:`comparison.verify.engine`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from comparison.verify.quantity import Quantity

__all__ = ["CLOSED_FORM_CODE", "SCENE_CODE", "Case", "CaseRun", "failures", "result"]

#: sources a closed-form case's result depends on (besides bie_solver and fem_reference)
CLOSED_FORM_CODE = (
    "comparison/gci.py",
    "comparison/mapping.py",
    "comparison/verify/case.py",
    "comparison/verify/quantity.py",
    "comparison/verify/references.py",
    "comparison/verify/fe_cases.py",
    "comparison/verify/bie_cases.py",
    "comparison/verify/published.py",
)
#: sources a scene's result (and its report) depends on: the harness without the dossier
#: and the commands (``!``: leave out; see :func:`comparison.verify.engine.code_files`)
SCENE_CODE = (
    "comparison/**/*.py",
    "comparison/scenes/*.toml",
    "!comparison/verify/*",
    "!comparison/commands/*",
    "comparison/verify/case.py",
    "comparison/verify/quantity.py",
    "comparison/verify/scene_cases.py",
)


@dataclass(frozen=True)
class Case:
    """One case of the dossier.

    Attributes
    ----------
    key : str
        Identifier (file names, ``--cases``).
    title : str
        One line: what is verified.
    group : str
        ``"integral equations"``, ``"finite elements"``, ``"harness"``, ``"scene"``,
        ``"tables"``.
    reference : str
        The reference solution, by name.
    source : str
        Where the reference comes from.
    uncertainty : str
        How large the reference's own error is, and why.
    method : str
        How the computed value is obtained (solver, settings, sampling).
    run : callable
        ``run(dossier_folder) -> dict`` with ``quantities`` (list of :class:`Quantity` as
        JSON, the headline quantity first: the index shows it) and ``series`` (data for
        the figures). A worker finds the case by its key in the catalogue, so ``run``
        need not be picklable (the scenes use ``functools.partial``).
    cost_s : float
        Rough wall time on one core, seconds: the longest cases are started first.
    code : tuple of str
        Files (glob patterns relative to the folder holding ``comparison/``; ``!`` leaves
        matches out) whose bytes key the stored result besides the solver packages:
        editing them reruns the case.
    links : tuple of (text, href)
        Extra links of the case page.
    short : str
        The reference and its source in a few words, for the index ("" : ``reference``).
    """

    key: str
    title: str
    group: str
    reference: str
    source: str
    uncertainty: str
    method: str
    run: Callable[[Path], dict[str, Any]]
    cost_s: float = 1.0
    code: tuple[str, ...] = CLOSED_FORM_CODE
    links: tuple[tuple[str, str], ...] = field(default_factory=tuple)
    short: str = ""


@dataclass
class CaseRun:
    """A case with its (stored or fresh) result, as the dossier reads it."""

    case: Case
    result: dict[str, Any] | None
    error: str = ""
    wall_s: float | None = None
    reused: bool = False

    @property
    def quantities(self) -> list[Quantity]:
        if not self.result:
            return []
        return [Quantity.from_json(q) for q in self.result["quantities"]]

    @property
    def verdict(self) -> str:
        """``"pass"``, ``"fail"`` (a quantity missed, or the case did not run) or
        ``"not judged"`` (a case with nothing to compare, as the ``bie-only`` scene)."""
        if self.result is None:
            return "fail"
        qs = self.quantities
        if not qs:
            return "not judged"
        return "pass" if all(q.passed for q in qs) else "fail"

    @property
    def governing(self) -> Quantity | None:
        """The quantity the index shows: the worst failed one (furthest past its
        tolerance), else the case's headline (its first quantity)."""
        qs = self.quantities
        failed = [q for q in qs if not q.passed]
        if failed:
            return max(failed, key=lambda q: q.ratio)
        return qs[0] if qs else None


def result(quantities: list[Quantity], series: dict[str, Any] | None = None, **info) -> dict:
    """The dict a case's ``run`` returns."""
    return {"quantities": [q.to_json() for q in quantities], "series": series or {}, **info}


def failures(res: dict) -> list[str]:
    """The quantities of a case result that miss their tolerance, one line each (empty
    when the case passes): what the tests assert on."""
    out = []
    for d in res["quantities"]:
        q = Quantity.from_json(d)
        if not q.passed:
            out.append(
                f"{q.name}: reference {q.reference!r}, computed {q.computed!r}, "
                f"error {q.error!r}, tolerance {q.tolerance!r}"
                + (f" at {q.where}" if q.where else "")
            )
    return out
