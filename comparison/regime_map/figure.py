"""The figure: topology over (a0, t) with the event curves and settle times; steady and
final radius against a0.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .study import MapStudy
from .topology import EVENT_KINDS

#: fixed colours of the common topologies (others get the next colour of tab10)
COLOURS = {
    "disk": "#a6cee3",
    "annulus": "#fdbf6f",
    "disk+1 ring": "#b2df8a",
    "disk+2 rings": "#33a02c",
    "2 annuli": "#fb9a99",
    "3 annuli": "#e31a1c",
    "no contact": "#ffffff",
}
MARKERS = dict(zip(EVENT_KINDS, ("v", "^", "D", "o", "x", "s")))


def _column_edges(x: np.ndarray) -> np.ndarray:
    """Edges halfway (in log a0) between the sorted map points."""
    lx = np.log(x)
    half = np.diff(lx) / 2 if x.size > 1 else np.array([0.1])
    mid = np.concatenate([[lx[0] - half[0]], lx[:-1] + half, [lx[-1] + half[-1]]])
    return np.exp(mid)


def _draw_columns(ax, pts: list[dict], t_top: float, colour) -> None:
    from matplotlib.patches import Rectangle

    edges = _column_edges(np.array([p["a0"] for p in pts]))
    for p, lo, hi in zip(pts, edges[:-1], edges[1:]):
        if p["result"] is None:
            ax.add_patch(
                Rectangle(
                    (lo, 0.0), hi - lo, t_top, facecolor="0.85", hatch="//", edgecolor="0.5", lw=0
                )
            )
            continue
        for s in p["result"]["segments"]:
            ax.add_patch(
                Rectangle(
                    (lo, s["t_start"]),
                    hi - lo,
                    s["t_stop"] - s["t_start"],
                    facecolor=colour(s["topology"]),
                    lw=0,
                )
            )


def _failure_time(error: str) -> float | None:
    """The time a SolverError names (``... at t = 6.35 ...``), if it names one."""

    m = re.search(r"at t = ([0-9.]+(?:e[-+]?\d+)?)", error or "")
    return float(m.group(1)) if m else None


def _draw_events(ax, pts: list[dict]) -> list:
    """Markers at every event; a line through each kind's first time per a0, broken where a
    point lacks it (so no curve bridges a failed or event-free a0)."""
    handles = []
    x = [p["a0"] for p in pts]
    for kind in EVENT_KINDS:
        times = [
            [e[0] for e in p["result"]["events"] if e[1] == kind] if p["result"] else []
            for p in pts
        ]
        if not any(times):
            continue
        ax.plot(x, [t[0] if t else np.nan for t in times], "-", color="k", lw=0.7, alpha=0.6)
        xs = [(a0, te) for a0, ts in zip(x, times) for te in ts]
        handles.append(
            ax.plot(
                *zip(*xs),
                MARKERS[kind],
                color="k",
                mfc="none",
                ms=6,
                ls="none",
                label=f"event: {kind}",
            )[0]
        )
    settle = [
        (p["a0"], p["result"]["settle_t"])
        for p in pts
        if p["result"] and p["result"]["settle_t"] is not None
    ]
    if settle:
        handles.append(
            ax.plot(
                *zip(*settle),
                "_",
                color="#6a3d9a",
                ms=12,
                mew=2,
                ls="none",
                label="settled: disk within tol of a_s",
            )[0]
        )
    fails = [(p["a0"], _failure_time(p["error"])) for p in pts if p["result"] is None]
    fails = [f for f in fails if f[1] is not None]
    if fails:
        handles.append(
            ax.plot(
                *zip(*fails),
                "X",
                color="#d62728",
                ms=8,
                ls="none",
                label="solver stopped (SolverError) at t",
            )[0]
        )
    return handles


def _draw_radii(ax, ax2, pts: list[dict], tol: float) -> None:
    """Radii on the steady curve's scale; a run that has not settled (an annulus of radius
    10 at a0 = 40) is drawn at the top edge with its value, not allowed to flatten the
    curve. The relative difference is linear within +-1% and logarithmic beyond."""
    x = [p["a0"] for p in pts]
    top = 1.15 * max(p["a_steady"] for p in pts)
    ax.plot(
        x,
        [p["a_steady"] for p in pts],
        "-",
        color="k",
        lw=1.2,
        label="steady radius (bie_solver.steady_radius)",
    )
    for settled, style in ((True, "o"), (False, "s")):
        sel = [p for p in pts if p["result"] and (p["result"]["settle_t"] is not None) == settled]
        if not sel:
            continue
        a0s, af = [p["a0"] for p in sel], [p["result"]["a_final"] for p in sel]
        kw = {"mfc": "C0" if settled else "none", "color": "C0", "ms": 5, "clip_on": False}
        ax.plot(
            a0s,
            np.minimum(af, top),
            style,
            **kw,
            label="final a, settled" if settled else "final a at t_max, not settled",
        )
        for xv, av, p in zip(a0s, af, sel):
            if av > top:
                last = p["result"]["segments"][-1]["topology"]
                ax.annotate(
                    f"a = {av:.3g} ({last})",
                    (xv, top),
                    xytext=(-4, -12),
                    textcoords="offset points",
                    ha="right",
                    fontsize=7,
                )
        ax2.plot(a0s, [100 * p["result"]["rel_final"] for p in sel], style, **kw)
    for y in (-100 * tol, 100 * tol):
        ax2.axhline(y, color="0.5", ls="--", lw=0.8)
    ax.set_ylim(0.0, top)
    ax.set_ylabel("radius [a_cr]")
    ax.legend(fontsize=8, loc="lower right")
    ax2.set_yscale("symlog", linthresh=1.0)
    from matplotlib.ticker import FuncFormatter

    ax2.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax2.set_ylabel("a_final / a_s - 1 [%]")
    ax2.set_xlabel("a0 = a(0)/a_cr")
    for a in (ax, ax2):
        a.set_xscale("log")
        a.grid(True, which="both", alpha=0.3)


def _plain_ticks(ax, which: str) -> None:
    """Decimal labels at 1-2-5 steps on log axes (the default 3x10^-1 labels overlap)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    for name in which:
        axis = ax.xaxis if name == "x" else ax.yaxis
        lo, hi = sorted(ax.get_xlim() if name == "x" else ax.get_ylim())
        steps = [m * 10.0**e for e in range(-3, 4) for m in (1, 2, 5)]
        ticks = [v for v in steps if lo <= v <= hi]
        axis.set_major_locator(FixedLocator(ticks))
        axis.set_major_formatter(fmt)
        axis.set_minor_formatter(NullFormatter())


def plot_map(study: MapStudy, path) -> Path:
    """Left: topology over (a0, t) with the event curves; right: steady and final radius."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    pts = sorted(study.points, key=lambda p: p["a0"])
    # top: the longest run (a failed point's column is drawn to it as well)
    t_top = max((p["result"]["t_end"] for p in pts if p["result"]), default=study.settings["t_max"])
    names = list(
        dict.fromkeys(s["topology"] for p in pts if p["result"] for s in p["result"]["segments"])
    )
    extra = iter(plt.get_cmap("tab10").colors)
    colours = {n: COLOURS.get(n) or next(extra) for n in names}
    fig = plt.figure(figsize=(14, 6), layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=(1.6, 1), height_ratios=(2, 1))
    ax = fig.add_subplot(gs[:, 0])
    _draw_columns(ax, pts, t_top, colours.get)
    handles = [Patch(facecolor=colours[n], edgecolor="0.6", label=n) for n in names]
    if any(p["result"] is None for p in pts):
        handles.append(Patch(facecolor="0.85", hatch="//", edgecolor="0.5", label="run failed"))
    handles += _draw_events(ax, pts)
    edges = _column_edges(np.array([p["a0"] for p in pts]))
    ax.set(
        xscale="log",
        xlim=(edges[0], edges[-1]),
        ylim=(0.0, 1.02 * t_top),
        xlabel="a0 = a(0)/a_cr",
        ylabel="t [k t / a_cr^2]",
        title="contact topology over time (white: after the run's end)",
    )
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncol=min(len(handles), 6),
        fontsize=8,
        title="left panel: topology (colour), events (markers)",
        title_fontsize=8,
    )
    ax_r = fig.add_subplot(gs[0, 1])
    ax_d = fig.add_subplot(gs[1, 1], sharex=ax_r)
    _draw_radii(
        ax_r, ax_d, [p for p in pts if p.get("a_steady") is not None], study.settings["tol"]
    )
    ax_r.set_title("steady radius and final computed radius")
    ax_r.tick_params(labelbottom=False)
    for a, which in ((ax, "x"), (ax_d, "x")):
        _plain_ticks(a, which)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
