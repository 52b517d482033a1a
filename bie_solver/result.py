"""Result container shared by every scheme of :mod:`bie_solver`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class Stats(dict):
    """The cost counters and checks of a run: a plain dict whose printed form summarises
    the per-step series (``per_step_*``, events), so ``print(res.stats)`` stays readable;
    indexing, iteration and JSON see every value."""

    SHOWN = 8

    def __repr__(self) -> str:
        def short(v):
            if isinstance(v, (list, tuple, np.ndarray)) and len(v) > self.SHOWN:
                return f"<{len(v)} values>"
            return repr(v)

        return "{" + ", ".join(f"{k!r}: {short(v)}" for k, v in self.items()) + "}"


@dataclass
class Result:
    """Dimensionless solution of the contact problem.

    Units: lengths in ``a_cr``, time ``k t / a_cr^2``, pressure ``P / a_cr^2``,
    temperature ``T0``, approach ``Delta(0)`` (the Hertz approach).

    Attributes
    ----------
    method : str
        Registry name of the scheme that produced the result.
    a0 : float
        Dimensionless Hertz radius ``a(0) / a_cr``.
    t : ndarray, shape (n_steps + 1,)
        Time levels, ``t[0] = 0``.
    a, b : ndarray
        Outer and inner contact radius (``b = 0`` while the region is a disk).
    delta0 : ndarray
        Approach ``Delta(t) / Delta(0)``.
    temperature : dict[float, ndarray]
        ``T(r, t) / T0`` series for each requested radius ``r`` (empty if none requested).
    pressure : dict[float, tuple[ndarray, ndarray]]
        ``(r, p)`` at each requested time (the stored snapshot closest to it).
    regions : list of tuple
        Contact region per time level: a sorted tuple of intervals ``(r_in, r_out)``
        (``r_in = 0`` for a central disk); ``a`` is the last ``r_out`` and ``b`` the first
        ``r_in`` (:mod:`bie_solver.regions`).  Schemes that track only ``a`` and ``b`` get
        the disk or annulus they describe.
    stats : dict
        Cost counters: ``wall_s``, ``steps``, ``rings``, ``unknowns``, ``solves``,
        ``iterations`` and ``iterations_max`` (nonlinear contact iterations: the solves of
        the edge search or of the active set, total and max per step; the same names as
        in fem_reference, ``radius_iterations`` is their former name), plus
        scheme-specific entries.
    """

    method: str
    a0: float
    t: np.ndarray
    a: np.ndarray
    b: np.ndarray
    delta0: np.ndarray
    temperature: dict = field(default_factory=dict)
    pressure: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    regions: list | None = None

    def __post_init__(self):
        self.stats = Stats(self.stats)
        # the names both solvers share (fem_reference has the same); the former names stay
        for common, former in (
            ("iterations", "radius_iterations"),
            ("iterations_max", "radius_iterations_max"),
        ):
            if former in self.stats and common not in self.stats:
                self.stats[common] = self.stats[former]
        if self.regions is None:
            self.regions = [
                ((0.0, float(a)),) if b <= 0 else ((float(b), float(a)),)
                for a, b in zip(self.a, self.b)
            ]

    def to_json(self) -> dict:
        """Serialisable dict following the ``--json`` contract (docs/index.md, "Results")."""
        out = {
            "solver": f"bie:{self.method}",
            "a0": float(self.a0),
            "time_unit": "k t / a_cr^2",
            "length_unit": "a_cr",
            "t": self.t.tolist(),
            "a": self.a.tolist(),
            "b": self.b.tolist(),
            "regions": [[[float(lo), float(hi)] for lo, hi in reg] for reg in self.regions],
            "delta0": self.delta0.tolist(),
            "T_center": self.temperature[0.0].tolist() if 0.0 in self.temperature else None,
            "temperature": {repr(float(r)): v.tolist() for r, v in self.temperature.items()},
            "pressure": {
                repr(float(tp)): {"r": rp[0].tolist(), "p": rp[1].tolist()}
                for tp, rp in self.pressure.items()
            },
            "stats": {
                k: (
                    v.item() if hasattr(v, "item") else [list(e) for e in v] if k == "events" else v
                )
                for k, v in self.stats.items()
            },
        }
        return out
