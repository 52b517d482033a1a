"""Case runners: one solver run per spec dict, and the scalars a study reads off it.

Part of :mod:`comparison.convergence` (the spec format and the studied quantities are
described there). :data:`CASE_RUNNERS` maps a solver name to its runner; :func:`run_case`
is the sweep task; :func:`case_code_version` is the code version its stored runs carry.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np

import bie_solver
from comparison import adapters, mapping
from comparison.io import jsonable
from comparison.sweep import code_version

__all__ = ["CASE_RUNNERS", "case_code_version", "quantities", "run_case"]


# ------------------------------------------------------------------------------- cases
def _stats(stats: dict) -> dict:
    """The scalar counters (the per-step series and events stay out of the store)."""
    return {
        k: v
        for k, v in jsonable(stats or {}).items()
        if isinstance(v, (int, float, str, bool)) or v is None
    }


def _pack(t, a, b, T_center, pressure: dict, stats: dict, wanted_p: Sequence[float]) -> dict:
    peaks = {}
    keys = np.array(sorted(pressure)) if pressure else np.array([])
    for tp in wanted_p:
        if keys.size:
            k = float(keys[np.argmin(np.abs(keys - tp))])
            r, p = pressure[k]
            peaks[repr(float(tp))] = float(np.max(p))
    return jsonable(
        {
            "t": np.asarray(t, float),
            "a": np.asarray(a, float),
            "b": np.asarray(b, float),
            "T_center": None if T_center is None else np.asarray(T_center, float),
            "p_peak": peaks,
            "stats": _stats(stats),
        }
    )


def _run_bie(spec: dict) -> dict:
    method = spec["solver"].split("-", 1)[1]
    res = bie_solver.solve(
        spec["a0"],
        spec["t_end"],
        method=method,
        dt=spec.get("dt"),
        rings=spec.get("rings"),
        pressure_times=tuple(spec.get("pressure_times", ())),
        temperature_radii=(0.0,) if spec.get("temperature") else (),
    )
    return _pack(
        res.t,
        res.a,
        res.b,
        res.temperature.get(0.0),
        res.pressure,
        res.stats,
        spec.get("pressure_times", ()),
    )


def _run_fem(spec: dict) -> dict:
    run = adapters.run_fem(
        spec["t_end"],
        a0=spec["a0"],
        level=spec["level"],
        dt=spec.get("dt"),
        pressure_times=spec.get("pressure_times", ()),
        temperature_radii=(0.0,) if spec.get("temperature") else (),
    )
    d = run.data
    return _pack(
        d["t"],
        d["a"],
        d["b"],
        d["T_center"],
        d["pressure"],
        d["stats"],
        spec.get("pressure_times", ()),
    )


def _run_synthetic(spec: dict) -> dict:
    """Manufactured stand-in with known orders (tests, dry runs of the machinery).

    ``a' = -lam (a - a_inf_h)``, ``a(0) = a0``, Crank-Nicolson in time (order 2 in dt),
    ``a_inf_h = a_inf (1 + 2 / rings^2)`` (order 2 in 1/rings); ``T(0,t)`` is the
    trapezoidal integral of ``a0 - a`` (order 2), the pressure peak ``3 / (2 pi a^2)``.
    ``variant = "paper"`` steps with implicit Euler instead (order 1).
    """
    t0 = time.perf_counter()
    a0, t_end, dt = spec["a0"], spec["t_end"], spec["dt"]
    n = int(round(t_end / dt))
    if not math.isclose(n * dt, t_end, rel_tol=1e-9):
        raise ValueError(f"synthetic: t_end={t_end} is not a multiple of dt={dt}")
    lam, a_inf = 0.8, 1.0 * (1.0 + 2.0 / spec["rings"] ** 2)
    t = np.linspace(0.0, t_end, n + 1)
    a = np.empty(n + 1)
    a[0] = a0
    c = lam * dt / 2.0
    if spec.get("variant") == "paper":
        for k in range(n):  # implicit Euler: the first-order, slower-converging variant
            a[k + 1] = (a[k] + lam * dt * a_inf) / (1.0 + lam * dt)
    else:
        for k in range(n):
            a[k + 1] = ((1.0 - c) * a[k] + 2.0 * c * a_inf) / (1.0 + c)
    T = np.concatenate([[0.0], np.cumsum(0.5 * dt * ((a0 - a[1:]) + (a0 - a[:-1])))]) * 0.01
    pressure = {
        float(tp): (np.array([0.0]), np.array([3.0 / (2.0 * math.pi * np.interp(tp, t, a) ** 2)]))
        for tp in spec.get("pressure_times", ())
    }
    stats = {
        "wall_s": time.perf_counter() - t0,
        "steps": n,
        "rings": spec["rings"],
        "unknowns": spec["rings"],
    }
    return _pack(
        t,
        a,
        np.zeros_like(a),
        T if spec.get("temperature") else None,
        pressure,
        stats,
        spec.get("pressure_times", ()),
    )


#: solver name -> case runner (module-level functions: picklable for process pools/Dask)
CASE_RUNNERS: dict[str, Callable[[dict], dict]] = {
    "bie-fast": _run_bie,
    "bie-paper": _run_bie,
    "fem": _run_fem,
    "synthetic": _run_synthetic,
}


def run_case(spec: dict) -> dict:
    """Run one case (the sweep task); returns series, pressure peaks and cost counters."""
    solver = spec["solver"]
    if solver not in CASE_RUNNERS:
        raise ValueError(f"solver must be one of {sorted(CASE_RUNNERS)}, got {solver!r}")
    t0 = time.perf_counter()
    out = CASE_RUNNERS[solver](spec)
    out["stats"].setdefault("wall_s", time.perf_counter() - t0)
    out["stats"]["case_wall_s"] = time.perf_counter() - t0
    return out


def case_code_version() -> str:
    """Code version of a case: the solver packages plus the SI route the FE case takes
    (the mapping and the adapter)."""
    return code_version(extra_files=[mapping.__file__, adapters.__file__])


def quantities(result: dict, spec: dict) -> dict[str, float]:
    """The studied scalars of one case (see the module docstring)."""
    t = np.asarray(result["t"], float)
    a = np.asarray(result["a"], float)
    q: dict[str, float] = {}
    for tq in spec.get("times", ()):
        q[f"a(t={tq:g})"] = float(np.interp(tq, t, a))
    q["max_t a"] = float(np.max(a))
    if result.get("T_center") is not None:
        q["T(0,t_end)"] = float(result["T_center"][-1])
    for k, v in result.get("p_peak", {}).items():
        q[f"p_peak(t={float(k):g})"] = float(v)
    return q
