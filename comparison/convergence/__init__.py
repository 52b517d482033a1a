"""Refinement ladders, observed orders, Richardson extrapolation and GCI for both solvers.

A *case* is one solver run described by a plain dict (a sweep spec, so it is hashed,
stored and resumed by :mod:`comparison.sweep` and runs on any executor)::

    {"solver": "bie-fast" | "bie-paper" | "fem" | "synthetic", "a0": 5.0, "t_end": 3.0,
     "dt": 0.05, "rings": 40, "level": None, "times": [...], "pressure_times": [...],
     "temperature": True}

Times and sizes are dimensionless (``k t / a_cr^2``, ``a_cr``); the FE case is converted to
SI through :mod:`comparison.mapping` and back. :func:`run_case` returns the series and the
cost counters; :func:`quantities` reads the studied numbers off them:

* ``a(t=X)``: contact radius at the chosen times (linear interpolation in t),
* ``max_t a``: the largest radius over the run,
* ``T(0,t_end)``: centre temperature at the end, ``T/T0``,
* ``p_peak(t=X)``: the pressure maximum at each pressure time, ``p a_cr^2 / P``.

A :class:`Ladder` varies one resolution parameter (or several together, by the same
ratio) over >= 4 levels; :func:`analyse` gives for each ladder and quantity the order of a
least-squares fit on the finest levels and the Celik et al. (2008) GCI of the three
finest. :func:`agreement` states whether BIE and FE extrapolated values agree within their
GCI bands. Output (:func:`write_outputs`): CSV, Markdown, JSON and log-log plots.
"""

from __future__ import annotations

from comparison.convergence.analysis import P_BOUNDS, RANGE_SAFETY, agreement, analyse
from comparison.convergence.cases import CASE_RUNNERS, case_code_version, quantities, run_case
from comparison.convergence.ladders import Ladder, LadderPlan, build_ladders
from comparison.convergence.report import (
    COLUMNS,
    agreement_text,
    markdown_table,
    plot_ladders,
    write_outputs,
)
from comparison.convergence.study import Study, run_study

__all__ = [
    "CASE_RUNNERS",
    "run_case",
    "case_code_version",
    "quantities",
    "Ladder",
    "LadderPlan",
    "build_ladders",
    "RANGE_SAFETY",
    "P_BOUNDS",
    "analyse",
    "agreement",
    "Study",
    "run_study",
    "COLUMNS",
    "markdown_table",
    "agreement_text",
    "plot_ladders",
    "write_outputs",
]
