"""Regime map of the contact topology over a0 (``crosscheck map``).

For log-spaced ``a0`` the BIE fast scheme (default dt and basis) runs until the contact is
a disk again within ``tol`` (1%) of ``bie_solver.steady_radius(a0)``, or until ``t_max``.
Units: time ``k t / a_cr^2``, lengths ``a_cr``.

*Topology* of one time level (:func:`topology`), from its region (sorted intervals
``(r_in, r_out)``, ``r_in = 0`` for a central disk): ``disk``, ``annulus``,
``disk+k ring(s)``, ``k annuli`` (``no contact`` for an empty region).

*Settle time*: the first level from which every later level of the run is a disk within
``tol`` of the steady radius (None: not settled by the end of the run).

*Strategy* (``bie_solver.solve`` takes a fixed ``t_end`` and cannot continue a run):
a first run to :func:`first_t_end` (from settle times measured once); if it has not settled,
the decay ``|a - a_s| ~ C t^-q`` fitted on its tail predicts the settle time
(:func:`predict_settle`) and the run is redone to 1.2 times that (at least 1.5 times the
last ``t_end``, capped at ``t_max``); a third attempt, if needed, runs to ``t_max``.
Measured: a0 = 0.3 settles at t = 0.13 but a run to t = 40 costs 35 s (the history sum grows
like sqrt(steps)), and a0 = 50 to t = 40 costs 6-12 min, most of it in the ring phase
(t = 10 to 22), so running every a0 to ``t_max`` wastes time and a second attempt is
costly: the first guess is generous, and the runs start largest a0 first.

Every run (an ``a0`` with its ``t_max``, ``tol`` and :data:`STRATEGY`, keyed with the solver
code version) goes through :func:`comparison.sweep.run_sweep` on any executor, so an
interrupted map resumes; a run that raises is recorded as failed with its message. FE
spot-checks (:func:`fem_run`) compare the topology sequence and event times at a few a0.
Output (:func:`write_map`): ``regime_map.png``, ``events.csv``/``events.md``, ``map.md``,
``map.html`` and ``map.json``.

Modules: :mod:`.defaults` (the study's defaults), :mod:`.topology`, :mod:`.settle` (settle
time and the ``t_end`` strategy), :mod:`.tasks` (the sweep tasks :func:`map_run` and
:func:`fem_run`), :mod:`.compare` (FE against BIE), :mod:`.thresholds`, :mod:`.study`
(:class:`MapStudy`, :func:`run_map`), :mod:`.text`, :mod:`.table`, :mod:`.figure` and
:mod:`.page` (:func:`write_map`); the names below are importable from
``comparison.regime_map`` as before the split.
"""

from .compare import compare_fem
from .defaults import A0_MAX as A0_MAX
from .defaults import A0_MIN as A0_MIN
from .defaults import FE_LEVEL as FE_LEVEL
from .defaults import FE_TARGETS as FE_TARGETS
from .defaults import POINTS as POINTS
from .defaults import STRATEGY as STRATEGY
from .defaults import T_MAX as T_MAX
from .defaults import TOL as TOL
from .figure import COLOURS as COLOURS
from .figure import MARKERS as MARKERS
from .figure import _failure_time as _failure_time
from .figure import plot_map as plot_map
from .page import render_html as render_html
from .page import render_markdown as render_markdown
from .page import write_map
from .settle import SETTLE_GUESS as SETTLE_GUESS
from .settle import first_t_end, predict_settle, settle_time
from .study import MapStudy, default_a0s, run_map
from .table import EVENT_COLUMNS as EVENT_COLUMNS
from .table import event_rows as event_rows
from .table import threshold_rows as threshold_rows
from .tasks import fem_run, map_run
from .text import _short as _short
from .thresholds import FEATURES, bracket, thresholds
from .topology import EVENT_KINDS, segments, topology

__all__ = [
    "EVENT_KINDS",
    "FEATURES",
    "MapStudy",
    "bracket",
    "compare_fem",
    "default_a0s",
    "fem_run",
    "first_t_end",
    "map_run",
    "predict_settle",
    "run_map",
    "segments",
    "settle_time",
    "thresholds",
    "topology",
    "write_map",
]
