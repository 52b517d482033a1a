"""The report: ``map.md``, ``map.html`` (self-contained), ``map.json``, the event table
(``events.csv``, ``events.md``) and the figure, written by :func:`write_map`.
"""

from __future__ import annotations

import base64
import csv
import html
import json
from pathlib import Path

from comparison.io import jsonable

from .figure import plot_map
from .study import MapStudy
from .table import EVENT_COLUMNS, _fem_rows, event_rows, threshold_rows
from .text import _f
from .thresholds import FEATURES


def _definitions(study: MapStudy) -> list[str]:
    st = study.settings
    return [
        "Units: time k t / a_cr^2, lengths a_cr; a0 = a(0)/a_cr (the Hertz radius).",
        (
            "Topology of a time level, from the solver's region (sorted intervals (r_in, r_out), "
            "r_in = 0 for a central disk): disk, annulus, disk+k ring(s), k annuli."
        ),
        (
            f"Settled: from that level on, every level of the run is a disk within "
            f"{100 * st['tol']:g}% of bie_solver.steady_radius(a0)."
        ),
        (
            f"Strategy ({st['strategy']}): first t_end 1.15 x (+0.25) the settle time measured "
            f"once near that a0 (SETTLE_GUESS); if not settled, a power-law fit of |a - a_s| on "
            f"the tail predicts the settle time and the run is redone to 1.2 times that "
            f"(>= 1.5 x the last t_end); then to t_max = {st['t_max']:g}. The attempts column "
            "lists the t_end used."
        ),
        (
            "Thresholds: 'centre opens' = some level is an annulus or annuli; 'separated ring' = "
            "some level has two or more intervals; 'two annuli' = two or more intervals with the "
            "centre open. Bracketed between neighbouring map points (assuming every larger a0 "
            "shows the feature; exceptions are listed)."
        ),
        "FE spot-checks: the map points nearest to a0 = "
        + ", ".join(f"{x:g}" for x in st["fem_targets"])
        + " and the first point showing each "
        f"feature (with --refine, possibly a bisection probe), on mesh level {st['fem_level']}, "
        "through the BIE's last event plus 1 (at least t = 2). Events of one kind are paired "
        "by the nearest time and agree within one step of the coarser solver. A topology one "
        "solver holds for less than that step is left out of its sequence and its unpaired "
        "events within one step of it are excused (the coarser solver cannot see it); any "
        "other event only one solver has is a disagreement.",
    ]


def _cost_text(study: MapStudy) -> str:
    walls = [p["wall_s"] for p in study.points if p["wall_s"]]
    how = study.settings.get("executor", "")
    return (
        f"Wall time of this invocation {study.wall_s:.1f} s ({how}); "
        f"BIE map: {study.summary}; sum of the run times {sum(walls):.1f} s, longest "
        f"{max(walls, default=0.0):.1f} s. Stored runs are reused when the solver code is "
        f"unchanged ({study.settings['code']})."
    )


def _blocks(study: MapStudy, figure: str) -> list[tuple]:
    st = study.settings
    failed = [f"a0 = {_f(p['a0'])}: {p['error']}" for p in study.points if p["result"] is None]
    blocks = [
        ("h1", "Regime map of the contact topology"),
        (
            "p",
            (
                f"BIE fast scheme (defaults) at {len(st['a0'])} log-spaced a0 in "
                f"[{_f(min(st['a0']))}, {_f(max(st['a0']))}], until settled or t = "
                f"{st['t_max']:g}."
            ),
        ),
        ("p", _cost_text(study)),
        ("h2", "Thresholds (smallest a0 showing the feature)"),
        ("table", ["feature", "bracket", "notes"], threshold_rows(study)),
        (
            "img",
            figure,
            (
                "Left: topology over a0 and t (log axes), event times, settle "
                "time. Right: steady radius against a0 with the final radius of "
                "each run, and their relative difference."
            ),
        ),
        ("h2", "Event times per a0 (k t / a_cr^2)"),
        (
            "table",
            EVENT_COLUMNS,
            [[r.get(c, "") for c in EVENT_COLUMNS] for r in event_rows(study)],
        ),
        ("h2", "Failed runs"),
        ("ul", failed or ["none"]),
    ]
    if study.refined:
        blocks += [
            ("h2", "Bisection probes"),
            (
                "table",
                ["threshold", "a0", "shows it", "error"],
                [
                    [
                        p["threshold"],
                        _f(p["a0"]),
                        "-"
                        if p["result"] is None
                        else ("yes" if FEATURES[p["threshold"]](p["result"]["segments"]) else "no"),
                        p["error"] or "-",
                    ]
                    for p in study.refined
                ],
            ),
        ]
    if st["fem"]:
        blocks += [
            ("h2", "FE spot-checks"),
            (
                "table",
                [
                    "a0",
                    "level",
                    "t_end",
                    "FE regions",
                    "BIE topologies",
                    "FE topologies",
                    "events kind t_bie / t_fe",
                    "agree",
                ],
                _fem_rows(study),
            ),
        ]
    return blocks + [("h2", "Definitions"), ("ul", _definitions(study))]


def _md_cell(text) -> str:
    return str(text).replace("|", "/").replace("\n", " ")


def render_markdown(blocks: list[tuple]) -> str:
    out = []
    for b in blocks:
        if b[0] in ("h1", "h2"):
            out += [("# " if b[0] == "h1" else "## ") + b[1], ""]
        elif b[0] == "p":
            out += [b[1], ""]
        elif b[0] == "ul":
            out += [f"- {x}" for x in b[1]] + [""]
        elif b[0] == "img":
            out += [f"![regime map]({b[1]})", "", f"*{b[2]}*", ""]
        else:
            out += ["| " + " | ".join(b[1]) + " |", "|" + "---|" * len(b[1])]
            out += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in b[2]] + [""]
    return "\n".join(out)


def render_html(blocks: list[tuple], folder) -> str:
    """One self-contained page (the figure embedded as base64 PNG)."""

    e = html.escape
    out = [
        (
            "<!DOCTYPE html><html><head><meta charset='utf-8'><title>crosscheck map</title>"
            "<style>body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto}"
            "table{border-collapse:collapse;font-size:85%}td,th{border:1px solid #ccc;"
            "padding:2px 6px;text-align:left}th{background:#f0f0f0}img{max-width:100%}"
            "</style></head><body>"
        )
    ]
    for b in blocks:
        if b[0] in ("h1", "h2", "p"):
            out.append(f"<{b[0]}>{e(b[1])}</{b[0]}>")
        elif b[0] == "ul":
            out.append("<ul>" + "".join(f"<li>{e(x)}</li>" for x in b[1]) + "</ul>")
        elif b[0] == "img":
            data = base64.b64encode((Path(folder) / b[1]).read_bytes()).decode("ascii")
            out.append(
                f"<figure><img alt='regime map' src='data:image/png;base64,{data}'>"
                f"<figcaption>{e(b[2])}</figcaption></figure>"
            )
        else:
            out.append(
                "<table><tr>"
                + "".join(f"<th>{e(h)}</th>" for h in b[1])
                + "</tr>"
                + "".join(
                    "<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in r) + "</tr>" for r in b[2]
                )
                + "</table>"
            )
    return "\n".join(out + ["</body></html>"])


def _json_doc(study: MapStudy) -> dict:
    def strip(r):  # the series stay in the store; the JSON is the summary
        return None if r is None else {k: v for k, v in r.items() if k not in ("t", "a", "b")}

    return jsonable(
        {
            "units": {"time": "k t / a_cr^2", "length": "a_cr"},
            "settings": study.settings,
            "summary": study.summary,
            "wall_s": study.wall_s,
            "thresholds": study.thresholds,
            "points": [dict(p, result=strip(p["result"])) for p in study.points],
            "refined": [dict(p, result=strip(p["result"])) for p in study.refined],
            "fem": [dict(c, result=strip(c["result"])) for c in study.fem],
        },
        nonfinite="text",
    )


def write_map(study: MapStudy, out) -> dict:
    """``regime_map.png``, ``events.csv``, ``events.md``, ``map.md``, ``map.html``,
    ``map.json`` in ``out``; returns their paths by name."""

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "figure": plot_map(study, out / "figures" / "regime_map.png"),
        "csv": out / "events.csv",
        "events_md": out / "events.md",
        "md": out / "map.md",
        "html": out / "map.html",
        "json": out / "map.json",
    }
    rows = event_rows(study)
    with open(paths["csv"], "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=EVENT_COLUMNS)
        w.writeheader()
        w.writerows({c: r.get(c, "") for c in EVENT_COLUMNS} for r in rows)
    table = ("table", EVENT_COLUMNS, [[r.get(c, "") for c in EVENT_COLUMNS] for r in rows])
    paths["events_md"].write_text(
        render_markdown([("h1", ("Event times per a0 (k t / a_cr^2)")), table]), encoding="utf-8"
    )
    blocks = _blocks(study, "figures/regime_map.png")
    paths["md"].write_text(render_markdown(blocks), encoding="utf-8")
    paths["html"].write_text(render_html(blocks, out), encoding="utf-8")
    paths["json"].write_text(json.dumps(_json_doc(study), indent=1), encoding="utf-8")
    return paths
