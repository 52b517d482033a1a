"""Report figures (matplotlib, Agg), drawn from a ``results.json`` dict only.

Every axis states its unit; time is ``k t / a_cr^2`` throughout (docs/errata.md, erratum 5:
the paper's law ``a0 - 0.425 t`` holds in ``4 k t / a_cr^2``, so it is drawn as
``a0 - 1.7 t`` here). Legends sit outside the axes; line styles are in
:mod:`comparison.report.style`, numbers in labels follow :mod:`comparison.report.numbers`.
The pressure figure and the contact map have their own modules.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from comparison.report.contact_map import contact_map_figure
from comparison.report.numbers import fmt, pct
from comparison.report.pressure import hertz_pressure, pressure_figure
from comparison.report.style import (
    LEGEND_RIGHT,
    PAPER_SLOPE,
    T_LABEL,
    layered_width,
    plt,
    save,
    series_colour,
    style,
)

__all__ = ["FIGURES", "contact_map_figure", "hertz_pressure", "make_figures"]


def _steady_radius(res: dict[str, Any]) -> float | None:
    return next(
        (c["measured"] for c in res.get("claims", []) if c["source"] == "bie_solver.steady_radius"),
        None,
    )


def _has_annulus(res: dict[str, Any]) -> bool:
    return any(
        s.get("b") is not None and np.max(s["b"]) > 0 for s in res["series"].values() if s["t"]
    )


def radius_figure(res: dict[str, Any], path: Path) -> Path:
    """The radius figure (:func:`draw_radius`) written to ``path``."""
    return save(draw_radius(res), path)


def draw_radius(res: dict[str, Any]):
    """a(t) of every solver, the paper's linear law, the steady radius; b(t) below.

    The paper's law is drawn last, black with open circles, because it runs on top of
    the Hertz-shape model's curve over the first half of the drop; the inner radius b(t)
    gets its own panel (zoomed on the annulus window) instead of an inset over the data.
    """
    pyplot = plt()
    annulus = _has_annulus(res)
    fig, axes = pyplot.subplots(
        2 if annulus else 1,
        1,
        figsize=(9.6, 6.4 if annulus else 4.4),
        squeeze=False,
        gridspec_kw={"height_ratios": [2.2, 1] if annulus else [1]},
    )
    ax = axes[0, 0]
    a0, t_end = res["parameters"]["a0"], res["parameters"]["t_end"]
    for lab, s in res["series"].items():
        kw, name = style(lab)
        ax.plot(s["t"], s["a"], label=f"{name}: a(t)", **kw)
    tl = np.linspace(0, t_end, 200)
    law = a0 + PAPER_SLOPE * tl
    keep = law > 0
    ax.plot(
        tl[keep],
        law[keep],
        color="k",
        ls=":",
        lw=1.4,
        marker="o",
        mfc="none",
        ms=5,
        markevery=12,
        zorder=5,
        label=r"paper's law $a_0 - 0.425\,(4kt/a_{cr}^2) = a_0 - 1.7\,t$",
    )
    a_inf = _steady_radius(res)
    if a_inf is not None:
        ax.axhline(
            a_inf,
            color="0.45",
            lw=1.0,
            ls=(0, (2, 2)),
            zorder=1,
            label=f"steady radius {fmt(a_inf)}",
        )
    amax = max(max(s["a"]) for s in res["series"].values())
    ax.set_ylim(0, 1.06 * amax)
    ax.set_xlim(0, t_end)
    ax.set_ylabel(r"contact radius  $a/a_{cr}$")
    ax.set_title(f"Contact radius, a0 = {fmt(a0, 'given')}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, **LEGEND_RIGHT)
    if annulus:
        _inner_radius_panel(axes[1, 0], res)
    axes[-1, 0].set_xlabel(T_LABEL)
    fig.tight_layout()
    return fig


def _inner_radius_panel(ax, res: dict[str, Any]) -> None:
    """b(t) of every solver that opens an annulus, zoomed on the annulus window."""
    lo, hi = np.inf, -np.inf
    for lab, s in res["series"].items():
        b = np.asarray(s.get("b") or [0.0], float)
        if np.max(b) <= 0:
            continue
        t = np.asarray(s["t"], float)
        kw, name = style(lab)
        ax.plot(t, b, label=f"{name}: b(t) (inner edge)", **kw)
        lo, hi = min(lo, t[b > 0][0]), max(hi, t[b > 0][-1])
    pad = 0.15 * (hi - lo) + 1e-3
    ax.set_xlim(max(lo - pad, 0.0), min(hi + pad, res["parameters"]["t_end"]))
    ax.set_ylim(bottom=0)
    ax.set_ylabel(r"inner radius  $b/a_{cr}$")
    ax.set_title("Inner radius b(t) while the centre is separated (zoomed in time)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, **LEGEND_RIGHT)


def _radii_text(radii: list[float]) -> str:
    return ", ".join(fmt(r, "given") for r in radii)


def temperature_figure(res: dict[str, Any], path: Path) -> Path | None:
    """The temperature figure (:func:`draw_temperature`) written to ``path``, if any."""
    fig = draw_temperature(res)
    return None if fig is None else save(fig, path)


def draw_temperature(res: dict[str, Any]):
    """T(r,t)/T0 at every requested radius from every solver: colour = radius, dash = solver.

    None when no solver computed a surface temperature.
    """
    have = {lab: s["temperature"] for lab, s in res["series"].items() if s.get("temperature")}
    if not have:
        return None
    radii = sorted({float(r) for temps in have.values() for r in temps})
    fig, ax = plt().subplots(figsize=(8.6, 4.2))
    for lab, temps in have.items():
        for r, T in temps.items():
            i = radii.index(float(r))
            kw, name = style(lab, series_colour(i), layer=i)
            ax.plot(res["series"][lab]["t"], T, label=f"{name}, r = {fmt(float(r), 'given')}", **kw)
    ax.set_xlabel(T_LABEL)
    ax.set_ylabel(r"surface temperature  $T/T_0$")
    ax.set_title(f"Surface temperature T(r, t)/T0 at r = {_radii_text(radii)} a_cr")
    ax.grid(alpha=0.3)
    ax.legend(
        fontsize=8,
        title="colour: radius; solid BIE, dashed FE (darker)",
        title_fontsize=8,
        **LEGEND_RIGHT,
    )
    return fig


def radius_error_figure(res: dict[str, Any], path: Path) -> Path | None:
    """Signed relative differences over time, FE vs BIE: a(t), and T(r,t) where judged."""
    m = res.get("metrics", {}).get("radius")
    if not m:
        return None
    temps = (res["metrics"].get("temperature") or {}).get("radii", {})
    n = 2 if temps else 1
    fig, axes = plt().subplots(n, 1, figsize=(8.8, 3.0 * n + 0.4), sharex=True, squeeze=False)
    ax = axes[0, 0]
    ax.plot(
        m["grid_t"],
        100 * np.asarray(m["signed_rel_diff"]),
        color="C3",
        lw=1.4,
        label="(a_FE - a_BIE) / a_BIE",
    )
    _tolerance_band(ax, res["tolerances"].get("radius_rel"))
    ax.set_ylabel("a(t) difference  [%]")
    ax.set_title(
        f"Radius difference: max {pct(m['max_rel'])}, RMS {pct(m['rms_rel'])}", fontsize=10
    )
    ax.legend(fontsize=8, **LEGEND_RIGHT)
    if temps:
        ax2 = axes[1, 0]
        radii = sorted(float(r) for r in temps)
        for r, e in temps.items():
            i = radii.index(float(r))
            ax2.plot(
                e["judged_t"],
                100 * np.asarray(e["judged_signed_rel"]),
                color=series_colour(i),
                lw=layered_width(2.2, i),
                zorder=2 + 0.1 * i,
                marker=".",
                ms=3,
                label=f"(T_FE - T_BIE) / T_BIE, r = {fmt(float(r), 'given')}",
            )
        _tolerance_band(ax2, res["tolerances"].get("temperature_rel"))
        worst = max(e["max_rel"] for e in temps.values())
        ax2.set_ylabel("T difference  [%]")
        ax2.set_title(f"Temperature difference where T is not tiny: max {pct(worst)}", fontsize=10)
        ax2.legend(fontsize=8, **LEGEND_RIGHT)
    for a in axes[:, 0]:
        a.axhline(0, color="k", lw=0.5)
        a.grid(alpha=0.3)
    axes[-1, 0].set_xlabel(T_LABEL)
    fig.tight_layout()
    return save(fig, path)


def _tolerance_band(ax, tol: float | None) -> None:
    """Dashed lines at +- the tolerance, named in the legend (no text over the data)."""
    if tol is None:
        return
    for i, sgn in enumerate((1, -1)):
        ax.axhline(
            100 * sgn * tol,
            color="0.4",
            ls="--",
            lw=0.8,
            label=f"tolerance ±{fmt(100 * tol, 'given')}%" if i == 0 else None,
        )


#: figure key -> (function, file name, caption)
FIGURES = {
    "radius": (
        radius_figure,
        "radius.png",
        (
            "Contact radius a(t) from both solvers (BIE wide solid, FE dashed on top), the "
            "Hertz-shape model (dash-dotted) and the paper's linear law in k t/a_cr^2 (black "
            "dotted with circles); below it, when the centre separates, the inner radius b(t)."
        ),
    ),
    "pressure": (
        pressure_figure,
        "pressure.png",
        (
            "Contact pressure p(r), one panel per requested time, each on its own scale (BIE "
            "solid, FE dashed, dotted: the Hertz profile of the same load on the BIE radius); "
            "right: the shapes p/(P/pi a^2) over r/a, coloured by time."
        ),
    ),
    "temperature": (
        temperature_figure,
        "temperature.png",
        "Surface temperature T/T0 at the requested radii (colour: radius; solid BIE, dashed FE).",
    ),
    "radius_error": (
        radius_error_figure,
        "radius_error.png",
        (
            "Relative difference of a(t) between the solvers over time (and of T where "
            "it is judged), with the tolerances."
        ),
    ),
    "contact_map": (
        contact_map_figure,
        "contact_map.png",
        (
            "Contact map: where the surface is in contact, radius r/a_cr against time "
            "k t/a_cr^2. Shaded: the BIE's contact region (every interval of every "
            "level); dashed: the FE's region edges; markers: topology events of each "
            "solver (filled BIE, open FE). A white hole at small r is a separated "
            "centre, a white band inside the shading a separated ring."
        ),
    ),
}


def make_figures(res: dict[str, Any], folder: Path) -> list[tuple[str, str, Path]]:
    """Draw every figure the results support: ``[(key, caption, path), ...]``."""
    out = []
    for key, (fn, fname, caption) in FIGURES.items():
        p = fn(res, Path(folder) / fname)
        if p is not None:
            out.append((key, caption, p))
    return out
