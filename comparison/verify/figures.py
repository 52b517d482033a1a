"""Figures of the case pages, drawn from the stored results (so a rerun that reuses a
result still draws them). matplotlib's object API (no pyplot state, no backend switch).

:data:`FIGURES` maps a case key to ``fn(series) -> [(caption, Figure)]``;
:func:`case_figures` saves them as ``<folder>/<n>.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

__all__ = ["FIGURES", "case_figures"]

_REF = {"color": "black", "lw": 1.4}
_COMP = {"color": "tab:red", "marker": "o", "ms": 4, "ls": "none"}


def _axes(xlabel: str, ylabel: str, log: bool = False):
    fig = Figure(figsize=(6.4, 4.0), layout="constrained")
    ax = fig.add_subplot()
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if log:
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both" if log else "major")
    return fig, ax


def _legend(ax) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, fontsize=9)


def _guide(ax, x, y_at_first, order: float, label: str) -> None:
    """A dashed line of slope ``order`` through the first point (log axes)."""
    x = np.asarray(x, float)
    ax.plot(x, y_at_first * (x / x[0]) ** order, "k--", lw=0.9, label=label)


def _hertz(s):
    fig, ax = _axes("r / a_Hertz", "p / p0")
    ax.plot(s["r_over_a"], s["hertz_over_p0"], label="Hertz (closed form)", **_REF)
    ax.plot(s["r_over_a"], s["p_over_p0"], label="FE, level 2 (nodes)", **_COMP)
    ax.set_xlim(0, 1.5)
    _legend(ax)
    return [("Contact pressure: FE nodal values against the Hertz profile.", fig)]


def _hertz_order(s):
    h = [2.0**-lv for lv in s["levels"]]
    fig, ax = _axes("relative element size h (level 0 = 1)", "max |a / a_Hertz - 1|", log=True)
    ax.plot(h, s["max_errors"], label="FE, worst of 11 loads", **_COMP)
    _guide(ax, h, s["max_errors"][0], 1.0, "order 1")
    _legend(ax)
    return [("Worst radius error per mesh level against the element size.", fig)]


def _cj(s):
    fig, ax = _axes("t / t_end", "T(0, t) [K]")
    ax.plot(s["t_exact"], s["T_exact"], label="Carslaw & Jaeger", **_REF)
    ax.plot(s["t_over_tend"][::4], s["T_fe"][::4], label="FE, level 1 (every 4th step)", **_COMP)
    _legend(ax)
    return [("Centre temperature under a uniform disk flux of 1 MW/m^2.", fig)]


def _cj_order(s):
    fig, ax = _axes("steps to t = a^2/(4k)", "|T_FE / T_exact - 1| at the end", log=True)
    # series stored before BDF3 existed carry no scheme: they are BDF2's
    scheme, order = s.get("scheme", "bdf2"), s.get("formal_order", 2)
    ax.plot(s["steps"], s["errors"], label=f"FE, {scheme.upper()}", **_COMP)
    _guide(ax, s["steps"], s["errors"][0], -float(order), f"order {order:g}")
    _legend(ax)
    return [("Time-step convergence of the centre temperature.", fig)]


def _bulge(s):
    fig, ax = _axes("r / a", "bulge u(r) - u(3a) [m]")
    colours = ("tab:blue", "tab:red", "tab:green")
    for (label, d), c in zip(s.items(), colours):
        ax.plot(d["r_over_a"], d["ref"], color=c, lw=1.4, label=f"Kummer integral, {label}")
        ax.plot(d["r_over_a"], d["fe"], color=c, marker="o", ls="none", ms=4, label=f"FE, {label}")
    _legend(ax)
    return [("Surface bulge under the flux: FE against the Kummer-kernel integral.", fig)]


def _similarity(s):
    fig, ax = _axes("k t / a_cr^2", "a / a_cr")
    ax.plot(s["t"], s["a_steel"], label="steel-like, R = 1 m, V = 0.1 m/s", **_REF)
    ax.plot(s["t"][::3], s["a_other"][::3], label="aluminium-like, R = 0.2 m, V = 2 m/s", **_COMP)
    _legend(ax)
    return [("Dimensionless radius of two materials with a0 = 3 (FE level 0).", fig)]


def _eigen(s):
    fig, ax = _axes("basis size N", "|Lambda_1(N) - Lambda_1(N/2)|", log=True)
    n = s["levels"][1:]
    ax.plot(n, s["diffs"], label="successive differences", **_COMP)
    _guide(ax, n, s["diffs"][0], -4.0, "order 4")
    _legend(ax)
    return [("Convergence of the critical eigenvalue with the basis size.", fig)]


def _iso(s):
    fig, ax = _axes("r / a_cr", "p [P / a_cr^2]")
    ax.plot(s["r"], s["hertz"], label="Hertz", **_REF)
    ax.plot(s["r"][::4], s["p"][::4], label="BIE fast, thermal = False, t = 1", **_COMP)
    _legend(ax)
    return [("Pressure of the unheated BIE run against Hertz.", fig)]


def _slope(s):
    fig, ax = _axes("k t / a_cr^2", "a / a_cr")
    t = np.asarray(s["t"])
    ax.plot(t, 5.0 + s["slope"] * t, label="a0 - 8 t / (3 beta)", **_REF)
    ax.plot(t[::10], np.asarray(s["a"])[::10], label="Hertz-shape model, dt = 0.001", **_COMP)
    _legend(ax)
    return [("Early radius of the Hertz-shape model against its initial slope.", fig)]


def _limit(s):
    fig, ax = _axes("a0", "beta/2 - a_inf(a0)", log=True)
    ax.plot(s["a0"], s["gap"], label="steady radius of the model", **_COMP)
    _guide(ax, s["a0"], s["gap"][0], -3.0, "a0^-3")
    _legend(ax)
    return [("Approach of the Hertz-shape steady radius to beta/2.", fig)]


def _celik(s):
    fig, ax = _axes("h (representative cell size)", "phi")
    ax.plot(s["h"], s["phi"], label="Celik et al. Table 1, three grids", **_COMP)
    ax.plot([0.0], [s["phi_ext21"]], "ks", label="extrapolated phi_ext21")
    ax.set_xlim(left=0)
    _legend(ax)
    return [("The three grid values and the extrapolated value.", fig)]


def _tables(s):
    t = np.asarray(s["t"])
    fig = Figure(figsize=(9.0, 3.6), layout="constrained")
    panels = (("a", "a / a_cr"), ("T_center", "T(0, t) / T0"), ("p_center", "p(0, t) a_cr^2 / P"))
    for k, (q, label) in enumerate(panels, start=1):
        ax = fig.add_subplot(1, 3, k)
        ax.plot(t, s["table"][q], label="reference table (BIE)", **_REF)
        fe = np.asarray(s["fe"].get(q) or [np.nan] * len(t), float)
        if len(fe) == len(t):
            ax.plot(t, fe, label="FE, level 1", **_COMP)
        ax.set_xlabel("k t / a_cr^2")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=2, frameon=False)
    return [
        (
            "The FE at the table times against the reference tables (bands are far "
            "below the line width).",
            fig,
        )
    ]


#: case key -> figure function of its stored series
FIGURES = {
    "fe-hertz": _hertz,
    "fe-hertz-order": _hertz_order,
    "fe-carslaw-jaeger": _cj,
    "fe-carslaw-jaeger-order": _cj_order,
    "fe-carslaw-jaeger-order-bdf3": _cj_order,
    "fe-kummer-bulge": _bulge,
    "fe-similarity": _similarity,
    "bie-eigenvalue": _eigen,
    "bie-isothermal-hertz": _iso,
    "hertz-shape-slope": _slope,
    "hertz-shape-limit": _limit,
    "gci-celik": _celik,
}


def case_figures(key: str, series: dict[str, Any], folder: Path) -> list[tuple[str, Path]]:
    """Draw the figures of case ``key`` into ``folder``; ``[(caption, path)]``."""
    fn = FIGURES.get(key) or (_tables if key.startswith("tables-fe-") else None)
    if fn is None or not series:
        return []
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for n, (caption, fig) in enumerate(fn(series), start=1):
        path = folder / f"figure{n}.png"
        fig.savefig(path, dpi=110)
        out.append((caption, path))
    return out
