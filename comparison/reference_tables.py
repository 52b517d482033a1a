"""Reference benchmark tables of the BIE (``benchmarks/tables/``): load them, compare a run.

The tables hold the converged dimensionless solution of the transient problem for
``a0`` in {2, 5, 10, 15, 20} at a dozen times each, every value with the half-width of
its uncertainty band (docs/benchmark-tables.md says how they were made).  Units are those
of docs/formulation.md: time ``k t / a_cr^2``, lengths ``a_cr``, approach ``Delta(0)``,
pressure ``P / a_cr^2``, temperature ``T0``.

API (stable; other code such as the verification dossier relies on it)
-----------------------------------------------------------------------
* :func:`available` -- the ``a0`` values with a table.
* :func:`load(a0) <load>` -> :class:`Table` -- values, bands, regions.
* :func:`compare(result, table) <compare>` -> list of :class:`Row` -- a run (a
  ``bie_solver.Result``, a ``comparison.adapters.FemRun``, the dict of
  ``comparison.mapping.fem_to_dimensionless`` or a ``--json`` dict) at the table's times.
* :func:`summary(rows) <summary>` -> dict -- counts and the worst row per quantity.

Files: ``a0-<a0>.csv`` (one row per time: the time, the topology, then each quantity of
:data:`QUANTITIES` followed by its band), ``regions-a0-<a0>.csv`` (long form: one row
per time and interval, its edges and their bands) and ``events-a0-<a0>.csv`` (the
topology events: kind, time, radius, bands); ``ladders.json`` records how each table was
made (:attr:`Table.meta`).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "BAND_COLUMNS",
    "COLUMNS",
    "QUANTITIES",
    "REGION_COLUMNS",
    "TABLES_DIR",
    "Row",
    "Table",
    "available",
    "format_value",
    "significant_digits",
    "compare",
    "load",
    "summary",
]

#: where the committed tables live
TABLES_DIR = Path(__file__).resolve().parent.parent / "benchmarks" / "tables"

#: quantity key -> CSV header of its value (the header is the dimensionless group itself)
COLUMNS: dict[str, str] = {
    "a": "a/a_cr",
    "b": "b/a_cr",
    "delta0": "Delta/Delta(0)",
    "p_center": "p(0)*a_cr^2/P",
    "T_center": "T(0)/T0",
}
#: the tabulated scalar quantities, in column order
QUANTITIES: tuple[str, ...] = tuple(COLUMNS)
#: header of the time column and of the topology column
TIME_COLUMN = "k*t/a_cr^2"
TOPOLOGY_COLUMN = "topology"
#: headers of the long-form region file
REGION_COLUMNS = (
    TIME_COLUMN,
    "interval",
    "r_in/a_cr",
    "r_in_band/a_cr",
    "r_out/a_cr",
    "r_out_band/a_cr",
)


#: quantity key -> CSV header of its band (absolute half-width, same unit as the value)
BAND_COLUMNS: dict[str, str] = {
    "a": "a_band/a_cr",
    "b": "b_band/a_cr",
    "delta0": "Delta_band/Delta(0)",
    "p_center": "p(0)_band*a_cr^2/P",
    "T_center": "T(0)_band/T0",
}


def band_column(quantity: str) -> str:
    """CSV header of the band of ``quantity`` (``a`` -> ``a_band/a_cr``)."""
    return BAND_COLUMNS[quantity]


def format_value(value: float, band: float) -> tuple[str, str, float]:
    """The value with the digits its band supports, and the band rounded up.

    The band gets two significant digits; the value is rounded at the band's second digit
    and the rounding (at most half a unit there) is added to the band before it is rounded
    up.  Returns ``(value_str, band_str, band_out)``."""
    if band == 0.0 and value == 0.0:
        return "0", "0", 0.0
    band = max(band, 1e-12 * abs(value))
    d = min(14, max(0, 1 - math.floor(math.log10(band))))
    while True:
        unit = 10.0**-d
        out = math.ceil((band + 0.5 * unit) / unit * (1 - 1e-12)) * unit
        # rounding up may carry into the next decade (9.96e-6 -> 1.0e-5): one digit fewer
        d_out = min(14, max(0, 1 - math.floor(math.log10(out) + 1e-12)))
        if d_out >= d:
            break
        d = d_out
    vs = f"{round(value, d):.{d}f}"
    if float(vs) == 0.0:
        vs = f"{0.0:.{d}f}"  # no "-0.000"
    return vs, f"{out:.1e}", out


def significant_digits(value_str: str) -> int:
    """Significant digits of a printed value (0 for an exact zero)."""
    digits = value_str.replace("-", "").replace(".", "").lstrip("0")
    return len(digits)


@dataclass
class Table:
    """One reference table.

    Attributes
    ----------
    a0 : float
        Hertz radius ``a(0) / a_cr``.
    t : ndarray, shape (n,)
        Times ``k t / a_cr^2``.
    topology : list of str
        Topology name per time (``disk``, ``annulus``, ``disk+1 ring``, ``2 annuli``, ...).
    values : dict[str, ndarray]
        Quantity key of :data:`QUANTITIES` -> reference values (dimensionless).
    bands : dict[str, ndarray]
        Same keys -> absolute half-width of the uncertainty band: the converged value is
        within ``value +- band`` (GCI, safety factor 1.25; docs/benchmark-tables.md).
    regions : list of tuple
        Per time the region ``((r_in, r_out), ...)`` [a_cr].
    region_bands : list of tuple
        Per time ``((r_in_band, r_out_band), ...)`` [a_cr], aligned with ``regions``.
    meta : dict
        How the table was made (``ladders.json``): ``t_end``, ``dts`` (the time-step
        ladder, finest first), ``rings`` (the basis ladder), ``dt_base``,
        ``xi_far_check``, ``solver_source`` (commit of the solver).
    events : list of dict
        Topology events of the run (``events-a0-<a0>.csv``): ``kind``, ``t`` and
        ``t_band`` [a_cr^2/k], ``r`` and ``r_band`` [a_cr]; empty for a lone disk.
    path : Path
        The CSV file read.
    """

    a0: float
    t: np.ndarray
    topology: list
    values: dict
    bands: dict
    regions: list = field(default_factory=list)
    region_bands: list = field(default_factory=list)
    events: list = field(default_factory=list)
    meta: dict = field(default_factory=dict)
    path: Path | None = None

    def value(self, quantity: str, t: float) -> tuple[float, float]:
        """``(value, band)`` of ``quantity`` at the tabulated time ``t`` (exact match)."""
        i = self._index(t)
        return float(self.values[quantity][i]), float(self.bands[quantity][i])

    def _index(self, t: float) -> int:
        i = int(np.argmin(np.abs(self.t - float(t))))
        if abs(self.t[i] - float(t)) > 1e-9 * max(1.0, abs(float(t))):
            raise KeyError(f"t = {t!r} is not a time of the a0 = {self.a0:g} table")
        return i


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


def _a0_name(a0: float) -> str:
    return f"{float(a0):g}"


def available(directory: Path | str | None = None) -> list[float]:
    """The ``a0`` values that have a table in ``directory`` (default :data:`TABLES_DIR`)."""
    d = Path(directory) if directory is not None else TABLES_DIR
    out = []
    for p in d.glob("a0-*.csv"):
        try:
            out.append(float(p.stem[3:]))
        except ValueError:
            continue
    return sorted(out)


def _read_csv(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def load(a0: float, directory: Path | str | None = None) -> Table:
    """Read the table of ``a0`` (and its region file when present).

    Parameters
    ----------
    a0 : float
        One of :func:`available` (2, 5, 10, 15, 20).
    directory : path or None
        Folder of the CSV files; default :data:`TABLES_DIR`.

    Raises
    ------
    FileNotFoundError
        No table for ``a0`` (the message lists the available ones).
    """
    d = Path(directory) if directory is not None else TABLES_DIR
    path = d / f"a0-{_a0_name(a0)}.csv"
    if not path.is_file():
        have = ", ".join(_a0_name(x) for x in available(d)) or "none"
        raise FileNotFoundError(f"no reference table for a0 = {a0!r} in {d} (have: {have})")
    rows = _read_csv(path)
    t = np.array([float(r[TIME_COLUMN]) for r in rows])
    values = {q: np.array([float(r[COLUMNS[q]]) for r in rows]) for q in QUANTITIES}
    bands = {q: np.array([float(r[band_column(q)]) for r in rows]) for q in QUANTITIES}
    table = Table(
        a0=float(a0),
        t=t,
        topology=[r[TOPOLOGY_COLUMN] for r in rows],
        values=values,
        bands=bands,
        path=path,
    )
    rpath = d / f"regions-a0-{_a0_name(a0)}.csv"
    if rpath.is_file():
        table.regions, table.region_bands = _regions(_read_csv(rpath), t)
    mpath = d / "ladders.json"
    if mpath.is_file():
        table.meta = json.loads(mpath.read_text()).get(_a0_name(a0), {})
    epath = d / f"events-a0-{_a0_name(a0)}.csv"
    if epath.is_file():
        table.events = [
            {
                "kind": r["kind"],
                "t": float(r[TIME_COLUMN]),
                "t_band": float(r["t_band"]),
                "r": float(r["r/a_cr"]),
                "r_band": float(r["r_band/a_cr"]),
            }
            for r in _read_csv(epath)
        ]
    return table


def _regions(rows: list[dict], t: np.ndarray) -> tuple[list, list]:
    by_t: dict[int, list] = {i: [] for i in range(t.size)}
    for r in rows:
        i = int(np.argmin(np.abs(t - float(r[TIME_COLUMN]))))
        by_t[i].append(
            (
                int(r["interval"]),
                (float(r["r_in/a_cr"]), float(r["r_out/a_cr"])),
                (float(r["r_in_band/a_cr"]), float(r["r_out_band/a_cr"])),
            )
        )
    regs, bands = [], []
    for i in range(t.size):
        items = sorted(by_t[i])
        regs.append(tuple(x[1] for x in items))
        bands.append(tuple(x[2] for x in items))
    return regs, bands


# ---------------------------------------------------------------------------- comparing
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
