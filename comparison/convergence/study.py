"""A convergence study: every case of the ladders through one resumable sweep, analysed.

Part of :mod:`comparison.convergence`. :func:`run_study` runs the cases of
:mod:`~comparison.convergence.cases` for the ladders of
:mod:`~comparison.convergence.ladders` and analyses them with
:mod:`~comparison.convergence.analysis`; the result is a :class:`Study`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from comparison.convergence.analysis import agreement, analyse, formal_order
from comparison.convergence.cases import case_code_version, quantities, run_case
from comparison.convergence.ladders import Ladder
from comparison.sweep import canonical, run_sweep

__all__ = ["Study", "ladder_formal_order", "run_study"]


@dataclass
class Study:
    """Everything a convergence study produced."""

    ladders: list
    rows: list
    agreement: list
    sweep_summary: str
    failures: dict = field(default_factory=dict)
    records: dict = field(default_factory=dict)


def ladder_formal_order(ladder, results: list[dict]) -> float | None:
    """Formal order of a ladder whose runs gave ``results`` (stored run dicts): the FE dt
    ladder's is its finest run's time scheme's (``stats["scheme"]``)."""
    scheme = results[-1].get("stats", {}).get("scheme") if results else None
    return formal_order(ladder.solver, ladder.vary, scheme)


def run_study(
    ladders: list[Ladder], store, executor=None, *, code: str | None = None, progress=None
) -> Study:
    """Run every case of ``ladders`` through one resumable sweep and analyse the ladders."""
    specs: list[dict] = []
    index: dict[str, int] = {}
    for lad in ladders:
        for s in lad.specs:
            index.setdefault(canonical(s), len(specs))
            if index[canonical(s)] == len(specs):
                specs.append(s)
    rep = run_sweep(
        run_case,
        specs,
        store,
        executor,
        code=case_code_version() if code is None else code,
        task="convergence:run_case",
        progress=progress,
    )
    failures = {i: rep.errors[i] for i in rep.failed}
    rows: list[dict] = []
    for lad in ladders:
        res = [rep.results[index[canonical(s)]] for s in lad.specs]
        if any(r is None for r in res):
            continue  # a failed level: no order from this ladder
        qs = [quantities(r, s) for r, s in zip(res, lad.specs)]
        names = [k for k in qs[-1] if all(k in q for q in qs)]
        for name in names:
            row = {"solver": lad.solver, "vary": lad.vary, "quantity": name}
            p_f = ladder_formal_order(lad, res)
            row.update(analyse(lad.h, [q[name] for q in qs], p_formal=p_f))
            row["wall_s_fine"] = float(res[-1]["stats"].get("wall_s", math.nan))
            rows.append(row)
    recs = {c: rep.results[i] for c, i in index.items()}
    return Study(ladders, rows, agreement(rows), rep.summary(), failures, recs)
