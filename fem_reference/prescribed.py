"""Sub-problems with a prescribed surface heat flux (verification against closed forms).

A uniform flux ``q`` [W/m^2] enters the body on the disk ``r <= disk_radius`` of ``z = 0``
(insulated elsewhere, no contact): the same heat and elasticity operators, mesh and time
integrators as :func:`fem_reference.solve`, without the contact problem.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable

import numpy as np
from numpy.polynomial.legendre import leggauss

from .errors import InputError
from .heat import DEFAULT_SCHEME, START_STEPS, TIME_SCHEMES, History, history_vector, step_plan
from .model import Model, default_geometry
from .parameters import Parameters


def _quadratic_shapes(nodes: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Quadratic surface shape functions (vertices at even, midpoints at odd indices)."""
    n = nodes.size
    nel = (n - 1) // 2
    e = np.clip(np.searchsorted(nodes[0 : 2 * nel + 1 : 2], x, side="right") - 1, 0, nel - 1)
    i0 = 2 * e
    x0, x1, x2 = nodes[i0], nodes[i0 + 1], nodes[i0 + 2]
    out = np.zeros((n, x.size))
    cols = np.arange(x.size)
    out[i0, cols] = (x - x1) * (x - x2) / ((x0 - x1) * (x0 - x2))
    out[i0 + 1, cols] = (x - x0) * (x - x2) / ((x1 - x0) * (x1 - x2))
    out[i0 + 2, cols] = (x - x0) * (x - x1) / ((x2 - x0) * (x2 - x1))
    return out


def disk_load(nodes: np.ndarray, radius: float) -> np.ndarray:
    """Consistent nodal load ``int_0^radius phi_j 2 pi r dr`` of a unit flux [m^2]."""
    breaks = np.unique(np.concatenate([nodes[0::2][nodes[0::2] < radius], [radius]]))
    xg, wg = leggauss(6)
    x = np.concatenate([0.5 * (b - a) * xg + 0.5 * (a + b) for a, b in itertools.pairwise(breaks)])
    w = np.concatenate([0.5 * (b - a) * wg for a, b in itertools.pairwise(breaks)])
    return _quadratic_shapes(nodes, x) @ (w * 2.0 * np.pi * x)


def prescribed_flux(
    prm: Parameters,
    flux: float,
    disk_radius: float,
    t_end: float,
    dt: float,
    level: int = 2,
    radii: Iterable[float] = (0.0,),
    times: Iterable[float] = (),
    scheme: str = DEFAULT_SCHEME,
    start_steps: int = START_STEPS,
    **geometry,
) -> dict:
    """Temperature and surface displacement under a uniform flux on a disk.

    Parameters
    ----------
    prm : Parameters
        Material (load/radius only size the mesh, as in :func:`fem_reference.solve`).
    flux : float
        Heat flux [W/m^2] on ``r <= disk_radius`` [m].
    t_end, dt : float
        End time and step [s].
    radii : iterable of float
        Surface radii [m] at which T(r, 0, t) is recorded.
    times : iterable of float
        Times [s] (on the step grid, else the next step) at which the surface u_z is kept.
    scheme : str
        Key of :data:`fem_reference.heat.TIME_SCHEMES`; the start is sub-stepped as in
        :func:`fem_reference.solve` (:func:`fem_reference.heat.step_plan`).
    start_steps : int
        Sub-stepped output steps at the start (0: the plain scheme at ``dt``).
    geometry : dict
        Overrides passed to :func:`fem_reference.model.default_geometry`.

    Returns
    -------
    dict
        ``t`` [s], ``temperature`` {r: T [K]}, ``surface`` {t: (r [m], u_z [m])} with u_z
        positive into the body, ``stats``.
    """
    if scheme not in TIME_SCHEMES:
        raise InputError(f"scheme must be one of {sorted(TIME_SCHEMES)}, got {scheme!r}")
    if not (math.isfinite(dt) and dt > 0 and math.isfinite(t_end) and t_end > 0):
        raise InputError("t_end and dt must be positive finite times [s]")
    wall0 = time.perf_counter()
    counters: dict = {}
    geo = default_geometry(prm, t_end, level, **geometry)
    if disk_radius > geo["r_contact"]:  # the thermal reach is measured from r <= r_contact
        geo["thermal_reach"] = None
    model = Model(prm, geo, counters)
    d = model.disc
    Q = np.zeros(d.n_temperature)
    Q[d.surface_all] = flux * disk_load(d.surface_all_r, disk_radius)
    radii = list(radii)
    probe = model.surface_probe(radii) if radii else None
    n_steps = max(1, math.ceil(t_end / dt - 1e-9))
    dt = t_end / n_steps
    keep = sorted(float(t) for t in times)
    plan = step_plan(scheme, n_steps, dt, start_steps=start_steps)
    history = History(plan, np.zeros(d.n_temperature))
    ts, temps, surface = [0.0], {r: [0.0] for r in radii}, {}
    for idx, ps in enumerate(plan):
        T = model.heat_solver(ps.rule.c).solve(
            history_vector(model.M_history, ps.rule, history.past(ps)) + Q
        )
        history.add(idx, ps, T)
        if ps.output is None:  # inner start sub-step (heat.step_plan)
            continue
        t = ps.output * dt
        ts.append(t)
        if probe is not None:
            for r, v in zip(radii, probe @ T):
                temps[r].append(float(v))
        while keep and keep[0] <= t + 1e-9 * dt:
            u = model.elastic.solve(model.Th @ T)
            surface[keep.pop(0)] = (d.surface_all_r.copy(), u[2 * d.surface_all + 1])
    counters["wall_s"] = time.perf_counter() - wall0
    counters["unknowns"] = d.n_displacement + d.n_temperature
    return {
        "t": np.asarray(ts),
        "temperature": {r: np.asarray(v) for r, v in temps.items()},
        "surface": surface,
        "stats": counters,
    }
