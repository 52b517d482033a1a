"""Report figures (matplotlib, Agg), drawn from a ``results.json`` dict only.

Every axis states its unit; time is ``k t / a_cr^2`` throughout (docs/errata.md, erratum 5:
the paper's law ``a0 - 0.425 t`` holds in ``4 k t / a_cr^2``, so it is drawn as
``a0 - 1.7 t`` here).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

#: the paper's linear law converted to k t / a_cr^2 (0.425 per 4 k t / a_cr^2)
PAPER_SLOPE = -0.425 * 4.0
STYLE = {
    "bie": ("C0", "-", "BIE"),
    "fem": ("C3", "--", "FE"),
    "hertz_shape": ("C2", "-.", "Hertz-shape model"),
}
T_LABEL = r"time  $k\,t/a_{cr}^2$"


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    _plt().close(fig)
    return path


def hertz_pressure(r, a):
    """Hertz profile of the unit load on radius ``a`` (p in P/a_cr^2)."""
    r = np.asarray(r, float)
    return np.where(r < a, 1.5 / (np.pi * a * a) * np.sqrt(np.clip(1 - (r / a) ** 2, 0, None)), 0.0)


def radius_figure(res: dict[str, Any], path: Path) -> Path:
    """a(t) and b(t) of every solver, the paper's linear law, the steady radius."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.4))
    a0, t_end = res["parameters"]["a0"], res["parameters"]["t_end"]
    for lab, s in res["series"].items():
        c, ls, name = STYLE.get(lab, ("k", ":", lab))
        ax.plot(s["t"], s["a"], color=c, ls=ls, lw=1.6, label=f"{name}: a(t)")
        if s.get("b") is not None and np.max(s["b"]) > 0:
            ax.plot(
                s["t"], s["b"], color=c, ls=ls, lw=1.0, alpha=0.8, label=f"{name}: b(t) (inner)"
            )
    _annulus_inset(ax, res)
    tl = np.linspace(0, t_end, 200)
    law = a0 + PAPER_SLOPE * tl
    keep = law > 0
    ax.plot(
        tl[keep],
        law[keep],
        color="0.3",
        ls=":",
        lw=1.2,
        label=r"paper's law $a_0 - 0.425\,(4kt/a_{cr}^2) = a_0 - 1.7\,t$",
    )
    a_inf = next(
        (c["measured"] for c in res.get("claims", []) if c["source"] == "bie_solver.steady_radius"),
        None,
    )
    if a_inf is not None:
        ax.axhline(a_inf, color="0.5", lw=0.8, ls="--", label=f"steady radius {a_inf:.4f}")
    amax = max(max(s["a"]) for s in res["series"].values())
    ax.set_ylim(0, 1.08 * amax)
    ax.set_xlim(0, t_end)
    ax.set_xlabel(T_LABEL)
    ax.set_ylabel(r"contact radius  $a/a_{cr}$,  inner radius $b/a_{cr}$")
    ax.set_title(f"Contact radius, a0 = {a0:g}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return _save(fig, path)


def _annulus_inset(ax, res: dict[str, Any]) -> None:
    """Zoom on b(t) in the annulus window (lower left, where a(t) is still large)."""
    open_t = [
        np.asarray(s["t"])[np.asarray(s["b"]) > 0]
        for s in res["series"].values()
        if s.get("b") is not None
    ]
    open_t = [x for x in open_t if len(x)]
    if not open_t:
        return
    lo, hi = min(x[0] for x in open_t), max(x[-1] for x in open_t)
    pad = 0.15 * (hi - lo) + 1e-3
    ins = ax.inset_axes([0.08, 0.08, 0.32, 0.3], zorder=5)
    ins.set_facecolor("white")
    for lab, s in res["series"].items():
        if s.get("b") is not None and np.max(s["b"]) > 0:
            c, ls, _ = STYLE.get(lab, ("k", ":", lab))
            ins.plot(s["t"], s["b"], color=c, ls=ls, lw=1.3)
    ins.set_xlim(lo - pad, hi + pad)
    ins.set_title("inner radius b(t)", fontsize=7)
    ins.tick_params(labelsize=7)
    ins.grid(alpha=0.3)


def pressure_figure(res: dict[str, Any], path: Path) -> Path | None:
    """p(r) at the requested times from both solvers, with the Hertz profile of the same load.

    Left: p a_cr^2/P over r/a_cr. Right: the shapes, p over the mean pressure P/(pi a^2)
    against r/a with each solver's own a(t), where Hertz is 1.5 sqrt(1 - x^2).
    """
    times = res["plan"]["pressure_times"]
    snaps = {lab: s["pressure"] for lab, s in res["series"].items() if s["pressure"]}
    if not times or not snaps:
        return None
    plt = _plt()
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11.5, 4.6), gridspec_kw={"width_ratios": [1.4, 1]})
    colors = plt.get_cmap("viridis")(np.linspace(0, 0.9, len(times)))
    rmax = 0.0
    for tq, col in zip(times, colors):
        support = None
        for lab, snap in snaps.items():
            key = min(snap, key=lambda k: abs(float(k) - tq))
            r, p = np.asarray(snap[key]["r"]), np.asarray(snap[key]["p"])
            _, ls, name = STYLE.get(lab, ("k", ":", lab))
            ax.plot(r, p, color=col, ls=ls, lw=1.5, label=f"{name}, t = {float(key):.3g}")
            a_own = _radius_at(res["series"][lab], float(key))
            ax2.plot(r / a_own, p * np.pi * a_own**2, color=col, ls=ls, lw=1.5)
            nz = np.nonzero(p > 0)[0]
            if len(nz):
                rmax = max(rmax, r[nz[-1]])
                support = support or float(r[nz[-1]])
        # the Hertz profile of the same load on the current (BIE) contact radius
        a_ref = _radius_at(res["series"]["bie"], tq) if "bie" in res["series"] else support
        if a_ref:
            rr = np.linspace(0, a_ref, 200)
            ax.plot(
                rr,
                hertz_pressure(rr, a_ref),
                color=col,
                ls=":",
                lw=1.0,
                label=f"Hertz, same load, a = {a_ref:.3f}",
            )
    a0 = res["parameters"]["a0"]
    rr = np.linspace(0, a0, 200)
    ax.plot(rr, hertz_pressure(rr, a0), color="0.6", lw=0.8, label=f"Hertz at t = 0 (a = {a0:g})")
    x = np.linspace(0, 1, 200)
    ax2.plot(x, 1.5 * np.sqrt(1 - x * x), color="0.4", ls=":", lw=1.2, label="Hertz shape")
    ax.set_xlim(0, 1.05 * max(rmax, a0))
    ax.set_xlabel(r"radius  $r/a_{cr}$")
    ax.set_ylabel(r"contact pressure  $p\,a_{cr}^2/P$")
    ax.set_title("Contact pressure at the requested times (paper's Fig. 3 analogue)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax2.set_xlim(0, 1.1)
    ax2.set_xlabel(r"$r/a(t)$")
    ax2.set_ylabel(r"$p\,\pi a(t)^2/P$  (pressure over its mean)")
    ax2.set_title("Shape: solid BIE, dashed FE, dotted Hertz", fontsize=10)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, path)


def _radius_at(s: dict, t: float) -> float:
    return float(np.interp(t, s["t"], s["a"]))


def temperature_figure(res: dict[str, Any], path: Path) -> Path | None:
    """T(r,t)/T0 at every requested radius from every solver that computed it."""
    have = {lab: s["temperature"] for lab, s in res["series"].items() if s["temperature"]}
    if not have:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.0))
    for lab, temps in have.items():
        c, ls, name = STYLE.get(lab, ("k", ":", lab))
        for i, (r, T) in enumerate(sorted(temps.items(), key=lambda kv: float(kv[0]))):
            ax.plot(
                res["series"][lab]["t"],
                T,
                color=c,
                ls=ls,
                lw=1.5,
                alpha=1 - 0.25 * i,
                label=f"{name}, r = {float(r):g}",
            )
    ax.set_xlabel(T_LABEL)
    ax.set_ylabel(r"surface temperature  $T/T_0$")
    ax.set_title("Surface temperature (centre: T(0,t)/T0)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def radius_error_figure(res: dict[str, Any], path: Path) -> Path | None:
    """Signed relative differences over time, FE vs BIE: a(t), and T(r,t) where judged."""
    m = res.get("metrics", {}).get("radius")
    if not m:
        return None
    temps = (res["metrics"].get("temperature") or {}).get("radii", {})
    plt = _plt()
    n = 2 if temps else 1
    fig, axes = plt.subplots(n, 1, figsize=(7.0, 3.0 * n + 0.4), sharex=True, squeeze=False)
    ax = axes[0, 0]
    ax.plot(
        m["grid_t"],
        100 * np.asarray(m["signed_rel_diff"]),
        color="C3",
        lw=1.4,
        label="(a_FE - a_BIE) / a_BIE",
    )
    _tolerance_band(ax, res["tolerances"].get("radius_rel"), m["grid_t"][0])
    ax.set_ylabel("a(t) difference  [%]")
    ax.set_title(
        f"Radius difference: max {100 * m['max_rel']:.3g}%, RMS {100 * m['rms_rel']:.3g}%",
        fontsize=10,
    )
    ax.legend(fontsize=8)
    if temps:
        ax2 = axes[1, 0]
        for r, e in temps.items():
            ax2.plot(
                e["judged_t"],
                100 * np.asarray(e["judged_signed_rel"]),
                lw=1.4,
                marker=".",
                ms=3,
                label=f"(T_FE - T_BIE) / T_BIE, r = {r}",
            )
        _tolerance_band(ax2, res["tolerances"].get("temperature_rel"), m["grid_t"][0])
        worst = max(e["max_rel"] for e in temps.values())
        ax2.set_ylabel("T difference  [%]")
        ax2.set_title(
            f"Temperature difference where T is not tiny: max {100 * worst:.3g}%", fontsize=10
        )
        ax2.legend(fontsize=8)
    for a in axes[:, 0]:
        a.axhline(0, color="k", lw=0.5)
        a.grid(alpha=0.3)
    axes[-1, 0].set_xlabel(T_LABEL)
    fig.tight_layout()
    return _save(fig, path)


def _tolerance_band(ax, tol: float | None, t0: float) -> None:
    if tol is None:
        return
    for sgn in (1, -1):
        ax.axhline(100 * sgn * tol, color="0.4", ls="--", lw=0.8)
    ax.text(t0, 100 * tol, f" tolerance ±{100 * tol:g}%", va="bottom", fontsize=8)


#: marker per event kind on the contact map (filled: BIE, open: FE)
EVENT_MARKERS = {
    "centre-opens": "^",
    "centre-closes": "v",
    "ring-separates": "D",
    "contact-appears": "P",
    "interval-vanishes": "X",
    "merge": "s",
}


def _runs(regions: list) -> list[tuple[int, int]]:
    """(first, last) level indices of the runs of levels with the same interval count."""
    runs, i0 = [], 0
    for i in range(1, len(regions) + 1):
        if i == len(regions) or len(regions[i]) != len(regions[i0]):
            runs.append((i0, i - 1))
            i0 = i
    return runs


def _run_tracks(t: np.ndarray, regions: list, i0: int, i1: int):
    """Times and per-edge radii of one run, extended by half a step at each end so that
    neighbouring runs meet halfway between their levels (each level's region is drawn
    over the times nearer to it than to another level, as the metrics sample it)."""
    lo = t[i0] - 0.5 * (t[i0] - t[i0 - 1]) if i0 > 0 else t[i0]
    hi = t[i1] + 0.5 * (t[i1 + 1] - t[i1]) if i1 + 1 < len(t) else t[i1]
    tt = np.concatenate([[lo], t[i0 : i1 + 1], [hi]])
    e = np.array([[x for iv in regions[i] for x in iv] for i in range(i0, i1 + 1)])
    return tt, np.vstack([e[:1], e, e[-1:]])


def _shade_regions(ax, s: dict, color: str, label: str) -> None:
    t = np.asarray(s["t"], float)
    for i0, i1 in _runs(s["regions"]):
        tt, e = _run_tracks(t, s["regions"], i0, i1)
        for k in range(0, e.shape[1], 2):
            ax.fill_between(tt, e[:, k], e[:, k + 1], color=color, alpha=0.35, lw=0, label=label)
            label = None


def _outline_regions(ax, s: dict, color: str, label: str) -> None:
    t = np.asarray(s["t"], float)
    for i0, i1 in _runs(s["regions"]):
        tt, e = _run_tracks(t, s["regions"], i0, i1)
        for k in range(e.shape[1]):
            # an r_in on the axis is no edge: draw an edge only off the axis, plus one
            # level either side so that it visibly leaves or meets the axis
            off = e[:, k] > 0
            off[1:] |= off[:-1].copy()
            off[:-1] |= e[1:, k] > 0
            if off.any():
                ax.plot(
                    tt, np.where(off, e[:, k], np.nan), color=color, ls="--", lw=1.3, label=label
                )
                label = None


def _event_markers(ax, series: dict) -> None:
    for lab, s in series.items():
        c, _, name = STYLE.get(lab, ("k", ":", lab))
        for kind, marker in EVENT_MARKERS.items():
            ev = [(e[0], e[2]) for e in s.get("events") or () if e[1] == kind]
            if not ev:
                continue
            te, re_ = zip(*ev)
            filled = lab == "bie"
            ax.plot(
                te,
                re_,
                ls="none",
                marker=marker,
                ms=7,
                clip_on=False,
                mfc=c if filled else "none",
                mec="k" if filled else c,
                mew=1.2,
                zorder=6,
                label=f"{name} event: {kind}",
            )


def contact_map_figure(res: dict[str, Any], path: Path) -> Path | None:
    """The contact region in the (t, r) plane: BIE shaded, FE edges dashed, events marked.

    r in a_cr against t in k t/a_cr^2; each interval of each level is drawn. The legend
    sits outside the axes so that it hides no part of the region.
    """
    have = {
        lab: s for lab, s in res["series"].items() if lab in ("bie", "fem") and s.get("regions")
    }
    if not have:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9.0, 4.6))
    if "bie" in have:
        _shade_regions(ax, have["bie"], STYLE["bie"][0], "BIE contact region (shaded)")
    if "fem" in have:
        _outline_regions(ax, have["fem"], STYLE["fem"][0], "FE region edges (dashed)")
    _event_markers(ax, have)
    rmax = max(max(iv[1] for reg in s["regions"] for iv in reg) for s in have.values())
    ax.set_xlim(0, res["parameters"]["t_end"])
    ax.set_ylim(0, 1.05 * rmax)
    ax.set_xlabel(T_LABEL)
    ax.set_ylabel(r"radius  $r/a_{cr}$")
    derived = [
        f"{STYLE[lab][2]}: {s['provenance']['regions']}"
        for lab, s in have.items()
        if s.get("provenance", {}).get("regions", "solver") != "solver"
    ]
    ax.set_title(
        f"Contact map, a0 = {res['parameters']['a0']:g}"
        + ("\n(regions " + "; ".join(derived) + ")" if derived else ""),
        fontsize=10,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return _save(fig, path)


#: figure key -> (function, file name, caption)
FIGURES = {
    "radius": (
        radius_figure,
        "radius.png",
        (
            "Contact radius a(t) and inner radius b(t) from both solvers, the Hertz-shape "
            "model and the paper's linear law in k t/a_cr^2."
        ),
    ),
    "pressure": (
        pressure_figure,
        "pressure.png",
        (
            "Contact pressure p(r) at the requested times (solid BIE, dashed FE), with the "
            "Hertz profile of the same load on the BIE radius (dotted)."
        ),
    ),
    "temperature": (
        temperature_figure,
        "temperature.png",
        "Surface temperature T/T0 at the requested radii.",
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
