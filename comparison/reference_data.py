"""The BIE reference tables' files (``benchmarks/tables/``): their columns, the printed
form of a value with its band, and :func:`load` / :func:`available`.  Part of
:mod:`comparison.reference_tables`, whose docstring describes the files and the API.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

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
