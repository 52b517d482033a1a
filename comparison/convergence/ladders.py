"""Refinement ladders: which cases a convergence study runs, coarse to fine.

Part of :mod:`comparison.convergence`. A :class:`LadderPlan` holds the coarsest settings
and the refinement; :func:`build_ladders` turns it into :class:`Ladder` objects whose
``specs`` are case specs for :func:`comparison.convergence.cases.run_case`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

__all__ = ["Ladder", "LadderPlan", "build_ladders"]


# ----------------------------------------------------------------------------- ladders
@dataclass
class Ladder:
    """One refinement ladder, coarsest level first.

    Attributes
    ----------
    solver : str
        Key of :data:`CASE_RUNNERS`.
    vary : str
        What is refined: ``"dt"``, ``"rings"``, ``"level"``, ``"dt+rings"``, ``"dt+level"``.
    specs : list of dict
        Case specs, coarse to fine.
    h : list of float
        Representative size of each level (dt, 1/rings, 2^-level; dt when together).
    """

    solver: str
    vary: str
    specs: list
    h: list

    @property
    def label(self) -> str:
        return f"{self.solver}:{self.vary}"


@dataclass
class LadderPlan:
    """Coarsest settings and refinement of the ladders (dimensionless dt).

    Each parameter varied alone is refined per level (dt by ``ratio``, BIE rings by the
    solver's ``rings_ratio``, FE level by 1, i.e. h / 2) while the others sit at their
    finest value (FE: ``fem_dt_level`` / ``fem_level_dt`` may pin them elsewhere to save
    time); ``together`` refines all of them at once (``fem_together``: also for the FE,
    whose finest together level is the most expensive run of a study).

    ``bie``: solver -> (coarsest dt, coarsest rings, rings ratio). The fast scheme's
    ``rings`` is its number of spectral unknowns M (cost grows steeply with M), so it is
    refined by sqrt(2); the paper scheme's ring count doubles.
    """

    n_levels: int = 4
    ratio: float = 2.0
    bie: dict = field(
        default_factory=lambda: {
            "bie-fast": (0.1, 5, math.sqrt(2.0)),
            "bie-paper": (0.1, 10, 2.0),
            "synthetic": (0.25, 4, 2.0),
        }
    )
    fem_level0: int = 0
    fem_dt0: float = 0.08
    fem_dt_level: int | None = None
    fem_level_dt: float | None = None
    together: bool = True
    fem_together: bool = True

    def __post_init__(self):
        if self.n_levels < 3:
            raise ValueError(f"n_levels must be >= 3 (>= 4 recommended), got {self.n_levels}")
        if self.ratio <= 1:
            raise ValueError(f"ratio must be > 1, got {self.ratio}")


def _grid_multiple(times: Sequence[float], t_end: float) -> int:
    """Smallest m such that every time in ``times`` is a node of any grid of m*j steps."""
    from fractions import Fraction

    m = 1
    for tq in times:
        den = Fraction(float(tq) / float(t_end)).limit_denominator(1000).denominator
        m = m * den // math.gcd(m, den)
    return m


def _dt_levels(
    dt0: float, plan: LadderPlan, t_end: float, times: Sequence[float] = ()
) -> list[float]:
    """dt of each level: t_end an integer number of steps, the chosen times on the grid
    (no interpolation error in ``a(t=X)``), refined by ``plan.ratio`` per level."""
    m = _grid_multiple(times, t_end)
    n0 = m * max(1, math.ceil(t_end / dt0 / m - 1e-9))
    out = []
    for k in range(plan.n_levels):
        n = n0 * plan.ratio**k
        n = int(round(n)) if abs(n - round(n)) < 1e-9 else int(math.ceil(n / m) * m)
        out.append(t_end / n)
    return out


def build_ladders(
    a0: float,
    t_end: float,
    solvers: Sequence[str],
    plan: LadderPlan,
    *,
    times: Sequence[float] = (),
    pressure_times: Sequence[float] = (),
    temperature: bool = True,
) -> list[Ladder]:
    """Ladders for each solver: each resolution parameter alone, then all together."""
    base = {
        "a0": float(a0),
        "t_end": float(t_end),
        "times": [float(x) for x in times],
        "pressure_times": [float(x) for x in pressure_times],
        "temperature": temperature,
    }
    r, n = plan.ratio, plan.n_levels
    ladders: list[Ladder] = []
    for solver in solvers:
        if solver == "fem":
            if r != 2:
                raise ValueError("the FE level ladder refines by 2 per level: use ratio = 2")
            dts = _dt_levels(plan.fem_dt0, plan, t_end, times)
            levels = [plan.fem_level0 + k for k in range(n)]
            lv_fix = levels[-1] if plan.fem_dt_level is None else plan.fem_dt_level
            dt_fix = dts[-1] if plan.fem_level_dt is None else plan.fem_level_dt
            mk = lambda dt, lv: dict(base, solver="fem", dt=dt, level=lv)  # noqa: E731
            ladders.append(Ladder("fem", "dt", [mk(d, lv_fix) for d in dts], dts))
            ladders.append(
                Ladder(
                    "fem", "level", [mk(dt_fix, lv) for lv in levels], [2.0**-lv for lv in levels]
                )
            )
            if plan.together and plan.fem_together:
                ladders.append(
                    Ladder("fem", "dt+level", [mk(d, lv) for d, lv in zip(dts, levels)], dts)
                )
        else:
            if solver not in plan.bie:
                raise ValueError(f"no ladder settings for solver {solver!r}")
            dt0, rings0, rr = plan.bie[solver]
            dts = _dt_levels(dt0, plan, t_end, times)
            rings = [int(round(rings0 * rr**k)) for k in range(n)]
            if len(set(rings)) < n:
                raise ValueError(
                    f"{solver}: rings ladder {rings} repeats a level; "
                    f"use a larger rings0 or rings ratio"
                )
            mk = lambda dt, nr: dict(base, solver=solver, dt=dt, rings=nr)  # noqa: B023 - used at once
            ladders.append(Ladder(solver, "dt", [mk(d, rings[-1]) for d in dts], dts))
            ladders.append(
                Ladder(
                    solver, "rings", [mk(dts[-1], nr) for nr in rings], [1.0 / nr for nr in rings]
                )
            )
            if plan.together:
                ladders.append(
                    Ladder(solver, "dt+rings", [mk(d, nr) for d, nr in zip(dts, rings)], dts)
                )
    return ladders
