"""Result of a finite-element run (SI units)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .parameters import Parameters


class Stats(dict):
    """Cost counters and diagnostics of a run: a plain dict whose printed form summarises
    the long series (``per_step_*``, ``events``) as ``<N values>``, so ``print(res.stats)``
    stays readable; indexing, ``dict(stats)``, pickling and JSON see every value."""

    #: series longer than this are summarised by their length in the repr
    SHOWN = 10

    def __repr__(self) -> str:
        def short(v):
            if isinstance(v, (list, tuple, np.ndarray)) and len(v) > self.SHOWN:
                return f"<{len(v)} values>"
            return repr(v)

        return "{" + ", ".join(f"{k!r}: {short(v)}" for k, v in self.items()) + "}"


@dataclass
class Result:
    """Time series and cost counters of :func:`fem_reference.solve`.

    Attributes
    ----------
    t : ndarray
        Times [s], starting at 0 (the isothermal Hertz state).
    a, b : ndarray
        Outer and inner contact radius [m]: ``a[n] = regions[n][-1][1]``, the outermost
        edge, and ``b[n] = regions[n][0][0]``, the inner edge of the innermost interval
        (``b = 0`` while the centre is in contact).
    approach : ndarray
        Approach Delta of the rigid flat [m].
    temperature : dict
        ``{r [m]: T(r, z=0, t) [K]}`` for the requested radii.
    pressure : dict
        ``{t [s]: (r [m], p [Pa])}`` nodal pressures ``lambda_j / w_j`` of the candidate
        surface nodes at the requested times (linear in time between steps).
    force : ndarray
        Sum of the nodal contact forces at every step [N] (equals the load).
    multiplier_min : ndarray
        Smallest nodal contact force at every step [N] (>= 0).
    stats : Stats
        Counters named as in ``bie_solver`` where they mean the same (units in the name, SI):
        ``wall_s`` (whole run), ``steps``, ``unknowns`` (displacement + temperature dofs),
        ``solves`` (sparse back-substitutions: one forward/backward pair with the LU factors
        per right-hand side, precomputation and field snapshots included, the condition
        estimates' excluded), ``iterations`` (active-set iterations, the t = 0 Hertz
        problem, the start sub-steps and every pass of the backward-Euler sub-step's
        fixed point included), ``per_step_iterations`` (per output
        step, its sub-steps summed; the Hertz problem's are the rest of ``iterations``),
        ``condition_max`` (max of ``condition_contact_max``, the 1-norm condition estimate
        of the scaled dense contact system per active set, LAPACK ``dgecon`` on its LU, or
        for a system solved on kept factors Higham's estimator where a bound (exact up to
        the kept system's own estimate, taken 3x) does not already rule out a new maximum
        (``fem_reference.saddle.Bordered``), and
        ``condition_factorised_max``, the 1-norm estimate of every Jacobi-scaled sparse
        factorisation; for the m x m contact system ``kappa_2 / m <= kappa_1 <= m kappa_2``),
        ``events`` (a list
        of ``(t [s], kind, r [m])`` between consecutive levels, kind one of
        ``fem_reference.regions.KINDS``, timed inside the step), ``dt_s``; with ``rtol``:
        ``dt_error_estimate``, ``dt_error_order``, ``wall_s_error_estimate``.
        FE only: ``wall_setup_s``, ``wall_factorise_s``, ``wall_precompute_s``,
        ``wall_steps_s``, ``wall_fields_s``, ``cpu_s`` (CPU seconds of the whole run) and
        its parts ``cpu_back_substitution_s`` (every sparse back-substitution, wherever
        called), ``cpu_responses_s`` (the per-step-coefficient responses ``V_c``, ``S_c``,
        their back-substitutions included), ``cpu_history_product_s`` (the per-step dense
        product ``V_c^T (M h)``; ``history_columns_kept`` is the mean fraction of the
        temperature dofs whose columns it read, the rest being below round-off or held at
        zero, ``fem_reference.history_product``; ``history_rows_kept`` the mean fraction of its
        rows computed, the candidates far beyond the contact being bounded instead,
        ``fem_reference.stepper``),
        ``cpu_contact_solve_s`` (active-set loops),
        ``cpu_condition_s`` (contact condition estimates; ``fem_reference.stepper``),
        ``displacement_dofs``, ``temperature_dofs``, ``temperature_dofs_free`` (the ones not held at
        T = 0: the far boundaries and the dofs beyond the thermal reach,
        ``fem_reference.model.THERMAL_REACH``), ``contact_nodes``, ``factorisations``,
        ``contact_problems`` (t = 0 plus output steps plus start sub-steps), ``start_substeps``,
        ``step_coefficients`` (distinct heat step matrices), ``responses_computed`` (of those, the
        ones whose ``n`` responses were computed; the one-solve start coefficient is solved by a
        fixed point on the next one's, ``proxy_iterations`` of it, ``fem_reference.stepper``),
        ``condition_bound``, ``level``, ``scheme``, ``h_contact_m``, ``r_out_m``, ``z_out_m``,
        ``r_extra``, ``blas_threads`` (the BLAS thread count of the run, 0: not controlled;
        ``fem_reference.threads``).
    params : Parameters
    fields : dict
        ``{t [s]: {"T", "u_r", "u_z", "sigma_rr", "sigma_zz", "sigma_theta", "sigma_rz",
        "von_mises"}}`` vertex values [K, m, Pa] at the requested ``fields_at`` times.
    mesh_points : ndarray or None
        (N, 2) vertex coordinates (r, z) [m] (set when fields were requested).
    mesh_cells : ndarray or None
        (M, 4) quadrilateral vertex indices.
    regions : list
        Contact region per time level (same length as ``t``): a sorted tuple of disjoint
        intervals ``((r_in, r_out), ...)`` of floats [m], ``r_in = 0.0`` for a central
        disk; one interval per run of active nodes (``contact.region``).
    """

    t: np.ndarray
    a: np.ndarray
    b: np.ndarray
    approach: np.ndarray
    temperature: dict
    pressure: dict
    force: np.ndarray
    multiplier_min: np.ndarray
    stats: dict
    params: Parameters
    fields: dict = field(default_factory=dict)
    mesh_points: Any = None
    mesh_cells: Any = None
    regions: list = field(default_factory=list)

    def __post_init__(self) -> None:
        if not isinstance(self.stats, Stats):
            self.stats = Stats(self.stats)

    def write_vtk(self, folder):
        """Write the requested fields as a ``.pvd`` + ``.vtu`` series into ``folder``."""
        from .vtk import write_series

        return write_series(self, folder)

    def to_json(self) -> dict:
        """JSON-ready summary in SI units.

        Returns
        -------
        dict
            ``solver`` ("fem"), ``units``, ``t`` [s], ``a``, ``b``, ``approach`` [m],
            ``regions`` (per level a list of ``[r_in, r_out]`` [m]), ``events`` (a list of
            ``[t, kind, r]``, the same as ``stats["events"]``), ``temperature`` (a list of
            ``{"r": r [m], "T": [K per level]}``), ``pressure`` (a list of ``{"t": t [s],
            "r": [m], "p": [Pa]}``), ``parameters`` (the SI inputs) and ``stats``.
        """
        return {
            "solver": "fem",
            "units": {"t": "s", "length": "m", "temperature": "K", "pressure": "Pa"},
            "t": _floats(self.t),
            "a": _floats(self.a),
            "b": _floats(self.b),
            "approach": _floats(self.approach),
            "regions": [[[r_in, r_out] for r_in, r_out in reg] for reg in self.regions],
            "events": [[float(t), kind, float(r)] for t, kind, r in self.stats.get("events", [])],
            "temperature": [{"r": float(r), "T": _floats(T)} for r, T in self.temperature.items()],
            "pressure": [
                {"t": float(t), "r": _floats(r), "p": _floats(p)}
                for t, (r, p) in self.pressure.items()
            ],
            "parameters": self.params.as_dict(),
            "stats": {k: _plain(v) for k, v in self.stats.items()},
        }


def _floats(x) -> list[float]:
    return [float(v) for v in np.asarray(x, float).ravel()]


def _plain(v):
    """A stats value as JSON types (numpy scalars to Python, tuples to lists)."""
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v.item() if isinstance(v, np.generic) else v
