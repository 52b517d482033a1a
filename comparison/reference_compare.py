"""A run against a BIE reference table: :func:`compare` and :func:`summary`.  Part of
:mod:`comparison.reference_tables`, whose docstring describes the API.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from comparison.reference_data import COLUMNS, QUANTITIES, Table


@dataclass
class Row:
    """One comparison of a run with a table value.

    Attributes
    ----------
    a0, t : float
        The case and the time ``k t / a_cr^2``.
    quantity : str
        Key of :data:`QUANTITIES` or a region edge ``r_in[k]`` / ``r_out[k]`` (interval
        ``k``), or ``intervals`` (the number of intervals, when the topologies differ).
    reference, band : float
        Table value and band half-width.
    computed : float
        The run's value (nan when the run does not hold the quantity).
    error : float
        ``computed - reference``.
    allowed : float
        ``band + rtol |reference| + atol`` of :func:`compare`.
    passed : bool or None
        ``|error| <= allowed``; None when the run does not hold the quantity.
    note : str
        Why a row is not judged, or how the run's value was read.
    """

    a0: float
    t: float
    quantity: str
    reference: float
    band: float
    computed: float
    error: float
    allowed: float
    passed: bool | None
    note: str = ""

    @property
    def rel_error(self) -> float:
        """``|error| / |reference|`` (inf for a zero reference with a non-zero error)."""
        if self.reference == 0.0:
            return 0.0 if self.error == 0.0 else math.inf
        return abs(self.error) / abs(self.reference)


def _series(result: Any) -> dict:
    """The dimensionless series of a run as a dict (t, a, b, delta0, T_center, pressure,
    regions), whatever container it came in."""
    data = getattr(result, "data", None)  # comparison.adapters.FemRun
    if isinstance(data, Mapping):
        result = data
    if isinstance(result, Mapping):
        temp = result.get("temperature") or {}
        tc = result.get("T_center")
        if tc is None:
            tc = next((v for r, v in temp.items() if float(r) == 0.0), None)
        press = {}
        for tp, rp in (result.get("pressure") or {}).items():
            r, p = (rp["r"], rp["p"]) if isinstance(rp, Mapping) else rp
            press[float(tp)] = (np.asarray(r, float), np.asarray(p, float))
        return {
            "t": np.asarray(result["t"], float),
            "a": np.asarray(result["a"], float),
            "b": np.asarray(result["b"], float),
            "delta0": np.asarray(result["delta0"], float),
            "T_center": None if tc is None else np.asarray(tc, float),
            "pressure": press,
            "regions": result.get("regions"),
        }
    temp = getattr(result, "temperature", {}) or {}
    tc = next((v for r, v in temp.items() if float(r) == 0.0), None)
    return {
        "t": np.asarray(result.t, float),
        "a": np.asarray(result.a, float),
        "b": np.asarray(result.b, float),
        "delta0": np.asarray(result.delta0, float),
        "T_center": None if tc is None else np.asarray(tc, float),
        "pressure": {
            float(tp): (np.asarray(r, float), np.asarray(p, float))
            for tp, (r, p) in (getattr(result, "pressure", {}) or {}).items()
        },
        "regions": getattr(result, "regions", None),
    }


def _at(s: dict, q: str, t: float, t_tol: float) -> tuple[float, str]:
    """The run's value of scalar ``q`` at ``t`` and how it was read."""
    ts = s["t"]
    if t < ts[0] - t_tol or t > ts[-1] + t_tol:
        return math.nan, f"the run covers t in [{ts[0]:g}, {ts[-1]:g}]"
    if q == "p_center":
        if not s["pressure"]:
            return math.nan, "the run stored no pressure snapshot"
        tp = min(s["pressure"], key=lambda x: abs(x - t))
        if abs(tp - t) > t_tol:
            return math.nan, f"no pressure snapshot within {t_tol:g} of t (nearest {tp:g})"
        r, p = s["pressure"][tp]
        if r[0] > 1e-12:
            return math.nan, "the snapshot does not reach r = 0"
        return float(p[0]), f"snapshot at t = {tp:.6g}"
    y = s[q]
    if y is None:
        return math.nan, "the run did not compute T at r = 0"
    i = int(np.argmin(np.abs(ts - t)))
    if abs(ts[i] - t) <= t_tol:
        return float(y[i]), ""
    return float(np.interp(t, ts, y)), "linear interpolation in t"


def _region_rows(s: dict, table: Table, i: int, t_tol: float, allowed) -> list[Row]:
    regs = s["regions"]
    if not regs or not table.regions:
        return []
    t = float(table.t[i])
    k = int(np.argmin(np.abs(s["t"] - t)))
    if abs(s["t"][k] - t) > t_tol:
        return []  # no level at this time: edges are not interpolated across levels
    ref, band, got = table.regions[i], table.region_bands[i], tuple(regs[k])
    if len(ref) != len(got):
        n_ref, n_got = float(len(ref)), float(len(got))
        return [Row(table.a0, t, "intervals", n_ref, 0.0, n_got, n_got - n_ref, 0.0, False)]
    rows = []
    for j, ((lo, hi), (blo, bhi), (glo, ghi)) in enumerate(zip(ref, band, got)):
        for name, rv, bv, gv in ((f"r_in[{j}]", lo, blo, glo), (f"r_out[{j}]", hi, bhi, ghi)):
            tol = allowed(rv, bv)
            err = float(gv) - rv
            rows.append(Row(table.a0, t, name, rv, bv, float(gv), err, tol, abs(err) <= tol))
    return rows


def compare(
    result: Any,
    table: Table,
    *,
    quantities: Sequence[str] = QUANTITIES,
    rtol: float = 0.0,
    atol: float = 0.0,
    regions: bool = True,
    t_tol: float = 1e-9,
) -> list[Row]:
    """Compare a run with a table at the table's times.

    Parameters
    ----------
    result : bie_solver.Result, comparison.adapters.FemRun or dict
        The run in dimensionless units (``t`` k t/a_cr^2, lengths a_cr, ...); a dict may
        be :func:`comparison.mapping.fem_to_dimensionless` output or ``Result.to_json()``.
        ``p_center`` needs pressure snapshots at the table's times (``pressure_times =
        table.t``) and ``T_center`` the temperature at ``r = 0``; rows the run cannot
        fill have ``passed = None`` and a note.
    table : Table
        From :func:`load`.
    quantities : sequence of str
        Keys of :data:`QUANTITIES` to compare.
    rtol, atol : float
        The run's own allowance on top of the table's band (dimensionless):
        ``allowed = band + rtol |reference| + atol``.  0 asks for agreement within the band.
    regions : bool
        Also compare each region edge, when the run reports regions and has a level at
        the table time (edges are not interpolated).
    t_tol : float
        A run level within ``t_tol`` of a table time is read directly; otherwise the
        scalar series are interpolated linearly in time (a second-order error the caller's
        ``rtol`` must absorb).

    Returns
    -------
    list of Row
        Ordered by time, then quantity.
    """
    unknown = [q for q in quantities if q not in COLUMNS]
    if unknown:
        raise ValueError(f"quantities must be among {list(QUANTITIES)}, got {unknown}")
    s = _series(result)

    def allowed(ref: float, band: float) -> float:
        return band + rtol * abs(ref) + atol

    rows: list[Row] = []
    for i, t in enumerate(table.t):
        for q in quantities:
            ref, band = float(table.values[q][i]), float(table.bands[q][i])
            got, note = _at(s, q, float(t), t_tol)
            tol = allowed(ref, band)
            if math.isnan(got):
                rows.append(Row(table.a0, float(t), q, ref, band, got, math.nan, tol, None, note))
                continue
            err = got - ref
            rows.append(Row(table.a0, float(t), q, ref, band, got, err, tol, abs(err) <= tol, note))
        if regions:
            rows.extend(_region_rows(s, table, i, t_tol, allowed))
    return rows


def summary(rows: Sequence[Row]) -> dict:
    """Counts (``passed``, ``failed``, ``not_judged``) and per quantity the row with the
    largest ``|error| / allowed`` (``worst``: quantity -> Row)."""
    out = {"passed": 0, "failed": 0, "not_judged": 0, "worst": {}}
    for r in rows:
        key = "not_judged" if r.passed is None else "passed" if r.passed else "failed"
        out[key] += 1
        if r.passed is None:
            continue
        base = r.quantity.split("[")[0]
        ratio = abs(r.error) / r.allowed if r.allowed > 0 else (0.0 if r.error == 0 else math.inf)
        prev = out["worst"].get(base)
        if prev is None or ratio > prev[0]:
            out["worst"][base] = (ratio, r)
    out["worst"] = {k: v[1] for k, v in out["worst"].items()}
    return out
