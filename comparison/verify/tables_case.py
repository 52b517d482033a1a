"""The FE checked against the BIE reference benchmark tables (``benchmarks/tables/``,
:mod:`comparison.reference_tables`): one case per table of a cheap ``a0``.

The tables' bands (about 1e-5 relative) are far below the FE's discretisation error, so
the FE is allowed the band plus the scenes' tolerances on top (:data:`ALLOWANCE`: the
same budget as the FE-BIE cross-checks of the shipped scenes, docs/scenes.md). A table
value the FE does not hold (no snapshot at that time) is not judged.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from comparison import reference_tables as rt
from comparison.adapters import run_fem
from comparison.verify.case import CLOSED_FORM_CODE, Case
from comparison.verify.quantity import q_bound

__all__ = ["ALLOWANCE", "FE_SETTINGS", "TABLE_A0", "run_table_case", "table_cases"]

#: quantity -> (rtol, atol) allowed on top of the band: a and T(0) as radius_rel and
#: temperature_rel, b and the region edges as inner_radius_abs / edge_abs (0.1 a_cr), the
#: centre pressure as the scenes' pressure_rel_l2 of a0 = 2 and 5 (5%); the approach
#: passes through zero, so it is allowed 0.01 Delta(0) absolute (the FE's is
#: truncation-sensitive; measured worst 0.0021 at a0 = 2)
ALLOWANCE = {
    "a": (0.02, 0.0),
    "b": (0.0, 0.1),
    "delta0": (0.0, 0.01),
    "p_center": (0.05, 0.0),
    "T_center": (0.02, 0.0),
}
#: the FE run of every table case (the shipped scenes' FE settings)
FE_SETTINGS = {"level": 1, "dt": 0.02}
#: tables checked in the dossier: the cheap ones (a0 = 15 and 20 cost minutes of FE each;
#: the scenes a0-15 and a0-20 cross-check those cases with the BIE)
TABLE_A0 = (2.0, 5.0, 10.0)
NAMES = {
    "a": "a(t) [a_cr]",
    "b": "b(t) [a_cr]",
    "delta0": "Delta(t)/Delta(0)",
    "p_center": "p(0, t) [P/a_cr^2]",
    "T_center": "T(0, t) [T0]",
}


def _quantities(rows_by_q: dict) -> list:
    """The worst row of each quantity as a quantity (error over its allowance <= 1)."""
    qs = []
    for q, rows in rows_by_q.items():
        judged = [r for r in rows if r.passed is not None]
        if not judged:
            continue
        worst = max(judged, key=lambda r: abs(r.error) / r.allowed if r.allowed else np.inf)
        rtol, atol = ALLOWANCE.get(q.split("[")[0], ALLOWANCE["b"])
        n_fail = sum(not r.passed for r in judged)
        label = NAMES.get(q, f"region edge {q} [a_cr]")
        name = (
            f"{label}: |FE - table| / (band + {rtol:g} |table| + {atol:g}), worst of "
            f"{len(judged)} times" + (f", {n_fail} outside" if n_fail else "")
        )
        ratio = abs(worst.error) / worst.allowed if worst.allowed else np.inf
        quantity = q_bound(name, ratio, 1.0, worst.reference, worst.computed, f"t = {worst.t:g}")
        quantity.passed = all(r.passed for r in judged)
        qs.append(quantity)
    return qs


def run_table_case(a0: float, root: Path | None = None) -> dict:
    """The FE (level 1, dt 0.02) at the times of the table of ``a0``."""
    table = rt.load(a0)
    t_end = float(table.t.max())
    run = run_fem(
        t_end,
        a0=a0,
        pressure_times=[float(t) for t in table.t],
        temperature_radii=(0.0,),
        **FE_SETTINGS,
    )
    rows_by_q: dict = {}
    for q in rt.QUANTITIES:
        rtol, atol = ALLOWANCE[q]
        rows = rt.compare(run, table, quantities=(q,), rtol=rtol, atol=atol, regions=q == "b")
        for r in rows:
            rows_by_q.setdefault(r.quantity, []).append(r)
    series = {
        "t": table.t.tolist(),
        "table": {q: table.values[q].tolist() for q in rt.QUANTITIES},
        "band": {q: table.bands[q].tolist() for q in rt.QUANTITIES},
        "fe": {q: [r.computed for r in rows_by_q.get(q, [])] for q in rt.QUANTITIES},
    }
    return {
        "quantities": [x.to_json() for x in _quantities(rows_by_q)],
        "series": series,
        "table": {"path": str(table.path), "meta": table.meta},
    }


def table_cases() -> list[Case]:
    """One case per committed table among :data:`TABLE_A0` (none when no table exists)."""
    out = []
    for a0 in rt.available():
        if a0 not in TABLE_A0:
            continue
        out.append(
            Case(
                key=f"tables-fe-a0-{a0:g}",
                title=f"FE against the BIE reference tables, a0 = {a0:g}: a, b, Delta, "
                "p(0), T(0) and the region edges",
                group="tables",
                short=f"BIE reference table a0-{a0:g}.csv, with its bands",
                reference=f"benchmarks/tables/a0-{a0:g}.csv: the converged BIE solution "
                "(fast scheme, Richardson over dt and basis ladders)",
                source="comparison.reference_tables; docs/benchmark-tables.md (how the "
                "tables are made)",
                uncertainty="each value carries its band (GCI with safety factor 1.25, "
                "typically 1e-5 relative): far below the FE allowance",
                method=f"comparison.adapters.run_fem, FE level {FE_SETTINGS['level']}, "
                f"dt = {FE_SETTINGS['dt']:g}, snapshots at the table times; "
                "comparison.reference_tables.compare with the band plus the scenes' "
                "tolerances (a, T(0): 2%; p(0): 5%; Delta: 0.01 Delta(0); b and edges: 0.1 a_cr)",
                run=functools.partial(run_table_case, a0),
                cost_s=3.0 * a0,
                code=(
                    *CLOSED_FORM_CODE,
                    "comparison/adapters.py",
                    "comparison/reference_tables.py",
                    "comparison/verify/tables_case.py",
                    f"benchmarks/tables/*a0-{a0:g}.csv",
                ),
            )
        )
    return out
