"""The default scheme (``method="fast"``): spectral in space, Hankel-space history in time.

Design (docs/methods.md, "The fast scheme")
-------------------------------------------
*Space.*  The contact region is a set of intervals (:mod:`bie_solver.regions`).  An
interval on the axis carries the Legendre basis of :mod:`bie_solver.fast_disk`,
``p = sum_k c_k P_{2k}(w)/w`` with ``w = sqrt(1 - r^2/a^2)``, ``k < M`` (``M`` is the
``rings`` argument), in which the Boussinesq operator is diagonal and exact; every other
interval carries the graded Chebyshev basis of :mod:`bie_solver.fast_annulus` with ``2M``
unknowns.  :mod:`bie_solver.fast_region` assembles any K intervals into one collocation
system; the thermal operators act in Hankel space.  The edges are the unknowns of a
nonlinear search: every edge's square-root (stress-intensity-like) coefficient must
vanish.  A lone disk uses a secant iteration started from a cubic extrapolation of the
previous radii (3-4 solves to ``1e-10 a``); any other region a damped Newton-Broyden
iteration whose Jacobian carries over between the steps of one topology.

*Topology.*  Each step starts from the previous topology with predicted edges.  A solved
level that has negative pressure inside an interval, or negative gap in a hole or outside,
marks an event inside the step; :mod:`bie_solver.fast_events` locates it in time by
interpolating the violated margin, builds the new region from the local asymptotics of the
opening, and the step is solved again.  Features whose square width reaches zero within the
step (an interval vanishing, a hole closing or two intervals merging) are removed before
the solve.  Events are recorded in ``stats["events"]`` as ``(t, kind, r)``.

*Time.*  The pressure is piecewise linear in time between uniform levels ``t_j = j dt``
(hat functions; the initial level is the Hertz solution, exact at ``t = 0``) and every
kernel is integrated exactly against the hats (:mod:`bie_solver.hankel`): trapezoidal
product integration, second order on smooth solutions.  The transforms ``p^_j(xi)`` of the
levels are stored on a near xi grid that follows the contact region
(:mod:`bie_solver.fast_history`); the history sum uses
per-lag weights computed once per run, truncated where ``exp(-xi^2 L dt) < 1e-18``, so a
step costs ``O(K sqrt(n))`` multiply-adds for the history plus the trials.  Beyond
``xi_near = 6.5/sqrt(dt)`` only the current interval contributes; that far part is
evaluated once per step (and again when an inner edge moves by more than 1% of the
smallest hole).

*Defaults* (``dt=None``, ``rings=None``): ``dt = 1/60``, ``M = 14`` (``ceil(a0)`` above
``a0 = 14``, :func:`default_rings`): max relative error of
``a(t)`` on ``t in [0, 3]`` for ``a0 = 5`` below ``1e-4`` against the project's converged
reference (``tests/data/bie_reference_a0_5.json``); measured 7.4e-5 in about 1.2 s.

Failure modes raise :class:`~bie_solver.errors.SolverError`: no admissible region after
the topology attempts of a step (the message lists them), non-finite values, or
interpenetration beyond the discretisation level.
"""

from __future__ import annotations

import math

from . import fast_steps as fs
from . import stepping
from .errors import InputError
from .fast_stepper import (  # noqa: F401  (the stepper's names, re-exported)
    MAX_ATTEMPTS,
    MAX_M,
    MIN_M,
    RING_INCREMENT,
    UNRESOLVED,
    YOUNG_LEVELS,
    FastStepper,
)
from .result import Result

BETA = fs.BETA
C_T = fs.C_T

DEFAULT_DT = 1.0 / 60.0
DEFAULT_M = 14


def default_rings(a0: float) -> int:
    """Basis size for ``rings=None``: 14 up to ``a0 = 14``, then ``ceil(a0)`` (at most 40).

    The disk block spans up to ``a0`` critical radii, and the pressure features scale with
    ``a_cr``.  Measured at a0 = 20 (dt = 0.05): the centre of the disk-plus-ring contact
    opens at t = 7.442 with 14 functions and at 7.5196, 7.5201, 7.5205 with 17, 20, 24
    (the FE puts it at 7.52), while up to a0 = 15 the event times move by < 0.005 from 14
    to 20 functions."""
    return DEFAULT_M if a0 <= 14 else min(40, int(math.ceil(a0)))


DEFAULT_XI_FAR = 320.0
#: default far-grid end times the outer radius: ``xi_far = min(320, max(120, FAR_XI_A / a))``.
#: Measured truncation error of a(t) against xi_far = 640-1280 (t <= 2): a0 = 20: 3e-8 at
#: 320, 3e-7 at 160, 1.2e-6 at 80 (xi_far a >= 720), 3.2e-6 with no far grid; a0 = 5: 5.8e-7
#: at 320, 2.2e-6 at 160; a0 = 2: 1.1e-6 at 320, 1.4e-5 at 160.  600 keeps the truncation
#: near 1e-6, 50 times below the default dt error.  The grid ends at least at
#: ``fast_steps.XI_FAR_MIN = 120`` (the topology decisions need it; see there).
FAR_XI_A = 600.0


def make_stepper(
    a0: float,
    t_end: float,
    dt: float | None = None,
    rings: int | None = None,
    temperature_radii=(),
    thermal: bool = True,
    xi_near: float | None = None,
    xi_far: float | None = None,
    xi_panel: float | None = None,
    far_panel: float = 5.0,
    tol: float = 1e-10,
    resolve_radius: float = 0.0,
) -> tuple[FastStepper, int, float]:
    """The stepper of :func:`solve_fast` for these arguments, with its number of steps and
    its step (``t_end / nsteps``); other modules that march the scheme themselves (the
    field writers) build it here so that the grids are the same as the solver's.
    ``resolve_radius`` is the largest radius [a_cr] at which such a module reads the
    thermal fields: the near grid, which follows the shrinking region
    (:mod:`bie_solver.fast_history`), keeps resolving it."""
    dt = DEFAULT_DT if dt is None else float(dt)
    M = default_rings(a0) if rings is None else int(rings)
    if not MIN_M <= M <= MAX_M:
        raise InputError(f"rings must be in [{MIN_M}, {MAX_M}] for method='fast', got {M}")
    nsteps = max(1, int(math.ceil(t_end / dt - 1e-9)))
    dt = t_end / nsteps
    radii = tuple(float(x) for x in temperature_radii)
    rmax = max([1.5 * a0] + list(radii))
    panel = xi_panel if xi_panel is not None else 12.0 / (a0 + rmax)
    xnear = xi_near if xi_near is not None else max(20.0, 6.5 / math.sqrt(dt))
    xfar = xi_far if xi_far is not None else DEFAULT_XI_FAR
    far_xa = None if xi_far is not None else FAR_XI_A
    stepper = FastStepper(
        a0,
        nsteps * dt,
        dt,
        M,
        radii,
        thermal,
        xnear,
        xfar,
        panel,
        far_panel,
        tol,
        far_xa,
        grow_rings=rings is None,
        r_resolve=resolve_radius,
        adapt_grid=xi_panel is None,
    )
    return stepper, nsteps, dt


def solve_fast(
    a0,
    t_end,
    dt=None,
    rings=None,
    pressure_times=(),
    temperature_radii=(),
    thermal=True,
    progress=None,
    xi_near=None,
    xi_far=None,
    xi_panel=None,
    far_panel=5.0,
    tol=1e-10,
    **options,
) -> Result:
    """Fast scheme; see the module docstring.

    Extra options: ``xi_near`` (end of the history grid, default ``max(20, 6.5/sqrt(dt))``),
    ``xi_far`` (end of the current-interval grid, default ``min(320, max(120, 600 / a))``
    for a lone disk, 120 for any other region), ``xi_panel``
    (panel width of the 10-point Gauss rule on the near grid, default ``12 / (a0 + r_max)``,
    about two periods of the fastest oscillation ``cos(xi (a0 + r_max))`` per panel, at
    the start of a grid that follows the shrinking region (:mod:`bie_solver.fast_history`;
    ``stats["xi_nodes_last"]``, ``stats["xi_regrids"]``); given, the uniform grid of that
    panel, kept to the end),
    ``far_panel`` (far-grid panel times ``a``, default 5), ``tol`` (relative edge
    tolerance)."""
    if options:
        raise InputError(f"fast: unknown option(s) {sorted(options)}")
    stepper, nsteps, dt = make_stepper(
        a0, t_end, dt, rings, temperature_radii, thermal, xi_near, xi_far, xi_panel, far_panel, tol
    )
    radii = tuple(float(x) for x in temperature_radii)
    return stepping.run(stepper, "fast", a0, nsteps, dt, pressure_times, radii, progress)
