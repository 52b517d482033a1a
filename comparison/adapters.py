"""The FE model seen in the harness's dimensionless units: the one route
``a0 (or SI inputs) -> fem_reference.Parameters -> fem_reference.solve -> dimensionless``.

Every FE run of the harness (scenes, ``crosscheck fem``, convergence and work-precision
cases, regime-map spot-checks) goes through :func:`run_fem`, so that the SI conversion of
the inputs (times by ``a_cr^2/k``, radii by ``a_cr``), of the progress report and of the
results (:func:`comparison.mapping.fem_to_dimensionless`, scales recomputed independently
of ``fem_reference``) exists once.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import fem_reference
from comparison import mapping

__all__ = ["FEM_SCALES", "FemRun", "fem_inputs", "run_fem"]

#: the scales fem_reference.Parameters derives itself (compared with the mapping's)
FEM_SCALES = ("hertz_radius", "hertz_approach", "a_cr", "T0", "a0", "time_scale")


@dataclass
class FemRun:
    """One FE run in both unit systems.

    Attributes
    ----------
    data : dict
        :func:`comparison.mapping.fem_to_dimensionless` of the result (``t`` in
        k t/a_cr^2, lengths in a_cr, ``regions`` and ``events`` when the FE reports them)
        plus ``stats``: the FE counters, with ``events`` in the same units as ``data``.
    result : fem_reference.Result
        The SI result (fields, ``write_vtk``).
    si : dict
        The SI inputs [Pa, -, 1/K, W/(m K), m^2/s, -, m/s, N, m].
    scales : dict
        :func:`comparison.mapping.scales` of ``si``.
    fem_scales : dict
        The FE package's own :data:`FEM_SCALES` (SI; ``a0`` dimensionless).
    call : dict
        The SI keyword arguments ``fem_reference.solve`` received (t [s], r [m]).
    """

    data: dict[str, Any]
    result: Any
    si: dict[str, float]
    scales: dict[str, float]
    fem_scales: dict[str, float]
    call: dict[str, Any]


def fem_inputs(a0: float | None = None, si: Mapping[str, float] | None = None) -> dict:
    """SI inputs of one run: ``si`` as given, else :func:`mapping.parameters_for_a0`.

    Raises
    ------
    ValueError
        Both or neither of ``a0`` and ``si`` given (the caller's mistake, not the user's).
    """
    if (a0 is None) == (si is None):
        raise ValueError("fem_inputs: give a0 or si, exactly one")
    return dict(si) if si is not None else mapping.parameters_for_a0(a0)


def run_fem(
    t_end: float,
    *,
    a0: float | None = None,
    si: Mapping[str, float] | None = None,
    level: int = 2,
    dt: float | None = None,
    pressure_times: Iterable[float] = (),
    temperature_radii: Iterable[float] = (),
    fields_at: Iterable[float] = (),
    progress: Callable[[int, float, float], None] | None = None,
    solve: Callable | None = None,
    parameters: Callable | None = None,
    **options,
) -> FemRun:
    """Run ``fem_reference.solve`` on dimensionless inputs and return dimensionless series.

    Parameters
    ----------
    t_end : float
        End time in k t/a_cr^2.
    a0, si
        The physics: ``a0 = a(0)/a_cr`` (the documented steel-like material and a load
        giving it) or the SI inputs of ``fem_reference.Parameters``; exactly one.
    level : int
        FE mesh level.
    dt : float, optional
        Time step in k t/a_cr^2 (None: the FE default).
    pressure_times, fields_at : iterable of float
        Times in k t/a_cr^2 at which pressures / full fields are kept.
    temperature_radii : iterable of float
        Surface radii in a_cr at which T(r, t) is recorded.
    progress : callable, optional
        ``progress(step, t, a)`` after every FE step, t in k t/a_cr^2, a in a_cr.
    solve, parameters : callable, optional
        Stand-ins for ``fem_reference.solve`` and ``fem_reference.Parameters`` (tests);
        default: those two, looked up at call time.
    **options
        Passed to ``solve`` unchanged (SI, e.g. ``rtol``, ``scheme``).

    Returns
    -------
    FemRun
    """
    si = fem_inputs(a0, si)
    prm = (parameters or fem_reference.Parameters)(**si)
    sc = mapping.scales(si)
    ts, acr = sc["time_scale"], sc["a_cr"]
    call = {
        "t_end": t_end * ts,
        "level": level,
        "dt": None if dt is None else dt * ts,
        "pressure_times": [t * ts for t in pressure_times],
        "temperature_radii": [r * acr for r in temperature_radii],
        "fields_at": [t * ts for t in fields_at],
        **options,
    }
    res = (solve or fem_reference.solve)(prm, progress=_scaled(progress, ts, acr), **call)
    data = mapping.fem_to_dimensionless(res, prm)
    data["stats"] = dict(getattr(res, "stats", None) or {})
    if "events" in data:  # the series are dimensionless; SI events beside them would mislead
        data["stats"]["events"] = data["events"]
    fem_scales = {k: float(getattr(prm, k)) for k in FEM_SCALES if hasattr(prm, k)}
    return FemRun(data, res, si, sc, fem_scales, call)


def _scaled(progress, ts: float, acr: float):
    """The FE's ``progress(step, t [s], a [m])`` as ``progress(step, t/ts, a/a_cr)``."""
    if progress is None:
        return None

    def report(step: int, t: float, a: float) -> None:
        progress(step, float(t) / ts, float(a) / acr)

    return report
