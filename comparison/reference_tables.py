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

from comparison.reference_compare import Row, compare, summary
from comparison.reference_data import (
    BAND_COLUMNS,
    COLUMNS,
    QUANTITIES,
    REGION_COLUMNS,
    TABLES_DIR,
    TIME_COLUMN,
    TOPOLOGY_COLUMN,
    Table,
    available,
    band_column,
    format_value,
    load,
    significant_digits,
)

__all__ = [
    "BAND_COLUMNS",
    "COLUMNS",
    "QUANTITIES",
    "REGION_COLUMNS",
    "TABLES_DIR",
    "TIME_COLUMN",
    "TOPOLOGY_COLUMN",
    "Row",
    "Table",
    "available",
    "band_column",
    "format_value",
    "significant_digits",
    "compare",
    "load",
    "summary",
]
