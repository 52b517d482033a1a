"""The contact map: where the surface is in contact, r/a_cr against k t/a_cr^2.

The BIE's region is shaded, the FE's region edges are dashed on top of it, and the
topology events of each solver are marked (filled BIE, open FE). The legend sits outside
the axes so that it hides no part of the region.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from comparison.report.numbers import fmt
from comparison.report.style import LEGEND_RIGHT, T_LABEL, plt, save, style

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
        kw, name = style(lab)
        c = kw["color"]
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
                # the FE's open marker larger, ringing the BIE's filled one at the same event
                ms=7 if filled else 11,
                clip_on=False,
                mfc=c if filled else "none",
                mec="k" if filled else c,
                mew=1.2,
                zorder=6 if filled else 7,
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
    fig, ax = plt().subplots(figsize=(9.0, 4.6))
    if "bie" in have:
        _shade_regions(ax, have["bie"], style("bie")[0]["color"], "BIE contact region (shaded)")
    if "fem" in have:
        _outline_regions(ax, have["fem"], style("fem")[0]["color"], "FE region edges (dashed)")
    _event_markers(ax, have)
    rmax = max(max(iv[1] for reg in s["regions"] for iv in reg) for s in have.values())
    ax.set_xlim(0, res["parameters"]["t_end"])
    ax.set_ylim(0, 1.05 * rmax)
    ax.set_xlabel(T_LABEL)
    ax.set_ylabel(r"radius  $r/a_{cr}$")
    derived = [
        f"{style(lab)[1]}: {s['provenance']['regions']}"
        for lab, s in have.items()
        if s.get("provenance", {}).get("regions", "solver") != "solver"
    ]
    ax.set_title(
        f"Contact map, a0 = {fmt(res['parameters']['a0'], 'given')}"
        + ("\n(regions " + "; ".join(derived) + ")" if derived else ""),
        fontsize=10,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, **LEGEND_RIGHT)
    return save(fig, path)
