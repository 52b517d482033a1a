"""The pressure figure: one panel per requested time, each on its own scale, and the shapes.

A common axis let the largest snapshot flatten the others (a0 = 10: the t = 6 peak 0.37
against 0.007 at t = 1), so every snapshot gets its own panel with its own radius and
pressure range; the right-hand panel compares the shapes, p over its mean pressure
P/(pi a^2) against r/a with each solver's own a(t), where Hertz is 1.5 sqrt(1 - x^2).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from comparison.report.numbers import fmt
from comparison.report.style import plt, save, series_colour, style


def hertz_pressure(r, a: float) -> np.ndarray:
    """Hertz profile of the unit load on radius ``a`` (p in P/a_cr^2, r and a in a_cr)."""
    r = np.asarray(r, float)
    return np.where(r < a, 1.5 / (np.pi * a * a) * np.sqrt(np.clip(1 - (r / a) ** 2, 0, None)), 0.0)


def radius_at(s: dict, t: float) -> float:
    """A series' outer contact radius at time ``t`` (linear between levels) [a_cr]."""
    return float(np.interp(t, s["t"], s["a"]))


def _nearest(snap: dict, t: float) -> tuple[np.ndarray, np.ndarray]:
    key = min(snap, key=lambda k: abs(float(k) - t))
    return np.asarray(snap[key]["r"], float), np.asarray(snap[key]["p"], float)


def _snapshot_panel(ax, res: dict[str, Any], snaps: dict, t: float) -> None:
    """p(r) of every solver at ``t`` and the Hertz profile of the same load, own scales."""
    top, edge, peaks = 0.0, 0.0, []
    for lab, snap in snaps.items():
        r, p = _nearest(snap, t)
        kw, name = style(lab)
        ax.plot(r, p, label=name, **kw)
        top = max(top, float(p.max()))
        nz = np.nonzero(p > 0)[0]
        edge = max(edge, float(r[nz[-1]]) if len(nz) else 0.0)
        peaks.append(f"{name} {fmt(float(p.max()))}")
    ref = res["series"].get("bie") or res["series"][next(iter(snaps))]
    a_ref = radius_at(ref, t)
    if a_ref > 0:
        rr = np.linspace(0, a_ref, 200)
        hz = hertz_pressure(rr, a_ref)
        ax.plot(rr, hz, color="k", ls=":", lw=1.3, zorder=4, label="Hertz, same load on a(t)")
        top, edge = max(top, float(hz.max())), max(edge, a_ref)
    ax.set_xlim(0, 1.1 * edge if edge > 0 else 1.0)
    ax.set_ylim(0, 1.12 * top if top > 0 else 1.0)
    ax.set_title(f"t = {fmt(t, 'given')}: peak " + ", ".join(peaks), fontsize=9)
    ax.grid(alpha=0.3)


def _shape_lines(ax, res: dict[str, Any], snaps: dict, t: float, colour: str) -> None:
    for lab, snap in snaps.items():
        r, p = _nearest(snap, t)
        a_own = radius_at(res["series"][lab], t)
        if a_own <= 0:
            continue
        kw, _ = style(lab, colour)
        ax.plot(r / a_own, p * np.pi * a_own**2, **kw)


def pressure_figure(res: dict[str, Any], path: Path) -> Path | None:
    """The pressure figure (:func:`draw_pressure`) written to ``path``, if any."""
    fig = draw_pressure(res)
    return None if fig is None else save(fig, path)


def draw_pressure(res: dict[str, Any]):
    """p(r) at the requested times, one panel each, and the pressure shapes beside them.

    None without requested times or snapshots. The snapshot panels are ``fig.axes[1:]``
    in the order of the times, the shape panel ``fig.axes[0]``.
    """
    times = res["plan"]["pressure_times"]
    snaps = {lab: s["pressure"] for lab, s in res["series"].items() if s.get("pressure")}
    if not times or not snaps:
        return None
    pyplot = plt()
    cols = 1 if len(times) == 1 else 2
    rows = math.ceil(len(times) / cols)
    fig = pyplot.figure(figsize=(4.3 * cols + 4.6, 3.1 * rows + 1.2))
    gs = fig.add_gridspec(rows, cols + 1, width_ratios=[1.0] * cols + [1.25], wspace=0.28)
    shape = fig.add_subplot(gs[:, cols])
    for i, t in enumerate(times):
        ax = fig.add_subplot(gs[i // cols, i % cols])
        _snapshot_panel(ax, res, snaps, t)
        _shape_lines(shape, res, snaps, t, series_colour(i))
        if i // cols == rows - 1 or i + cols >= len(times):
            ax.set_xlabel(r"radius  $r/a_{cr}$")
        if i % cols == 0:
            ax.set_ylabel(r"pressure  $p\,a_{cr}^2/P$")
    x = np.linspace(0, 1, 200)
    shape.plot(x, 1.5 * np.sqrt(1 - x * x), color="k", ls=":", lw=1.3, zorder=4)
    shape.set_xlim(0, 1.1)
    shape.set_ylim(bottom=0)
    shape.set_xlabel(r"$r/a(t)$  (each solver's own a)")
    shape.set_ylabel(r"$p\,\pi a(t)^2/P$  (pressure over its mean)")
    shape.set_title("Shapes: colour = time; solid BIE, dashed FE, dotted Hertz", fontsize=9)
    shape.grid(alpha=0.3)
    handles = [
        pyplot.Line2D([], [], color=series_colour(i), lw=2, label=f"t = {fmt(t, 'given')}")
        for i, t in enumerate(times)
    ]
    shape.legend(
        handles=handles,
        fontsize=8,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.13),
        ncol=min(len(handles), 4),
    )
    first = fig.axes[1]  # the first snapshot panel: its lines name the solvers
    fig.legend(
        *first.get_legend_handles_labels(),
        loc="upper center",
        bbox_to_anchor=(0.36, 0.02),
        ncol=3,
        fontsize=8,
        title="snapshot panels (each on its own scale)",
        title_fontsize=8,
    )
    fig.suptitle("Contact pressure at the requested times (paper's Fig. 3 analogue)", fontsize=11)
    return fig
