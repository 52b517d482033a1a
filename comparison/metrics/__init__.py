"""Agreement metrics between two dimensionless solutions, and the verdict per quantity.

Everything here is dimensionless (time ``k t / a_cr^2``, length ``a_cr``, pressure
``P / a_cr^2``, temperature ``T0``, approach ``Delta(0)``). The first series passed to
:func:`compare` is the reference (the integral-equation solution); relative differences
are taken with respect to it.

Rules (also printed in the report):

* **Common time grid**: inside the overlap ``[0, min(t_end)]``, the time levels both solvers
  share (at least ``MIN_SHARED`` and a fifth of the coarser grid), so neither is
  interpolated; otherwise the levels of the solver with fewer levels, the other solver
  interpolated with monotone cubics (PCHIP; linear for b(t)). Linear interpolation across
  the sqrt(t)-like start of T(0,t) alone puts a 1% "difference" on T at the first level of
  non-nested grids (dt 1/60 against 0.01).
* **a(t)**: ``|a_test - a_ref| / a_ref`` on that grid; max and RMS.
* **b(t)**: max ``|b_test - b_ref|`` [a_cr]. Opening/closing times of the annulus are read
  off each solver's own levels (first level with ``b > B_EPS`` after one with ``b <= B_EPS``,
  and back); the timing agrees when both have the same events and each pair differs by at
  most one time step (the larger local step of the two solvers).
* **T(r,t)**: relative difference only where the reference is not tiny, i.e.
  ``|T_ref| >= T_TINY * max_t |T_ref|`` (5% of its peak over the run); the absolute
  difference normalised by that peak is reported everywhere beside it.
* **Delta0**: the half-space's approach grows without bound (``ln t``) and a truncated FE
  body has its own elastic compliance, so only increments ``Delta0(t) - Delta0(0)`` are
  compared, and only when the scene gives ``approach_abs``.
* **p(r)**: at each requested time, both profiles (zero outside their support) on a common
  uniform radial grid of ``N_R`` points over ``[0, max a]``; relative L2 difference with the
  area weight ``r dr``, and the signed relative difference of the peak value.
* **Contact regions** (any shape: a sorted tuple of disjoint intervals ``(r_in, r_out)``
  per level, ``r_in = 0.0`` for a central disk). On the common grid each solver's region is
  its own level there (shared levels), else its edges interpolated linearly between the
  bracketing levels when those have the same number of intervals, else its nearest level.
  *Count*: the number of intervals must agree at every level except within one step (the
  larger local step of the two solvers) of an event of either solver; reported: the
  disagreeing levels and the first one. *Edges*: where the counts agree, edges are matched
  by order (edge ``2k-1`` inner, ``2k`` outer edge of interval ``k``); per edge the max
  ``|r_test - r_ref|`` [a_cr] over all those levels (judged), and beside it the max away
  from events (an edge born at an event grows like ``sqrt(t - t_e)``, so next to the event
  its difference mostly reflects the event times). *Events* ``(t, kind, r)``: the same kinds
  in the same order (events of one step ordered by kind, :func:`canonical_order`), each
  pair of times compared in steps of the larger local step of the two solvers (infinitely
  many steps when the sequences differ).
* **Regions of older results**: a result without ``regions`` (stored before the solvers
  reported them) gets them from ``a`` and ``b`` (a disk if ``b <= B_EPS``, else the
  annulus ``(b, a)``), split by the gap ``stats["separated_ring"]`` where the fast BIE
  scheme recorded one; a result without ``stats["events"]`` gets its events read off its
  regions by :func:`region_events`. A present ``regions`` field is always used as it is,
  and each series records where its regions and events came from (``provenance``), which
  the report prints.

Modules: :mod:`.constants` (thresholds, event kinds, the tolerance registry :data:`CHECKS`),
:mod:`.regions` (the region contract and its fallback, events between levels),
:mod:`.series` (:class:`Series`), :mod:`.grid` (the common time grid), :mod:`.scalar` (a, b,
T, approach, pressure), :mod:`.region_checks` (:func:`region_metrics`), :mod:`.verdict`
(:func:`compare`, :func:`verdict`) and :mod:`.claims` (:func:`linear_slope`); every name
below is importable from ``comparison.metrics`` as before the split.
"""

from .claims import linear_slope
from .constants import B_EPS, CHECKS, EVENT_KINDS, MIN_SHARED, N_R, T_TINY, Event, Region
from .grid import common_grid, on_grid
from .region_checks import canonical_order, region_metrics
from .regions import (
    check_region,
    edge_name,
    region_events,
    regions_from_radii,
    regions_on_grid,
    transition,
)
from .scalar import (
    annulus_events,
    approach_metrics,
    inner_radius_metrics,
    pressure_metrics,
    pressure_pair,
    radius_metrics,
    temperature_metrics,
)
from .series import Series
from .verdict import compare, verdict

__all__ = [
    "B_EPS",
    "CHECKS",
    "EVENT_KINDS",
    "MIN_SHARED",
    "N_R",
    "T_TINY",
    "Event",
    "Region",
    "Series",
    "annulus_events",
    "approach_metrics",
    "canonical_order",
    "check_region",
    "common_grid",
    "compare",
    "edge_name",
    "inner_radius_metrics",
    "linear_slope",
    "on_grid",
    "pressure_metrics",
    "pressure_pair",
    "radius_metrics",
    "region_events",
    "region_metrics",
    "regions_from_radii",
    "regions_on_grid",
    "temperature_metrics",
    "transition",
    "verdict",
]
