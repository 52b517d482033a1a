"""Rows of the event table, the threshold table and the FE spot-check table."""

from __future__ import annotations

from .study import MapStudy
from .text import _f, _short
from .topology import EVENT_KINDS


def event_rows(study: MapStudy) -> list[dict]:
    """One row per map point: topology sequence, event times per kind, settling, cost."""
    rows = []
    for p in sorted(study.points, key=lambda p: p["a0"]):
        r, row = p["result"], {"a0": _f(p["a0"])}
        if r is None:
            rows.append(dict(row, status=f"failed: {_short(p['error'])}"))
            continue
        row.update(
            status="settled" if r["settle_t"] is not None else "not settled",
            topologies=" > ".join(s["topology"] for s in r["segments"]),
        )
        for kind in EVENT_KINDS:
            row[kind] = "; ".join(_f(e[0], ".3f") for e in r["events"] if e[1] == kind)
        row.update(
            settle_t=_f(r["settle_t"], ".3g"),
            t_end=_f(r["t_end"], ".3g"),
            a_final=_f(r["a_final"], ".5f"),
            a_steady=_f(r["a_steady"], ".5f"),
            rel_final_pct=_f(100 * r["rel_final"], ".3f"),
            attempts=" > ".join(_f(x["t_end"], ".3g") for x in r["attempts"]),
            wall_s=_f(r["wall_s"], ".3g"),
        )
        rows.append(row)
    return rows


EVENT_COLUMNS = [
    "a0",
    "status",
    "topologies",
    *EVENT_KINDS,
    "settle_t",
    "t_end",
    "a_final",
    "a_steady",
    "rel_final_pct",
    "attempts",
    "wall_s",
]


def threshold_rows(study: MapStudy) -> list[list[str]]:
    a_max = max((p["a0"] for p in study.points if p["result"]), default=None)
    rows = []
    for name, b in study.thresholds.items():
        if b["hi"] is None:
            where = f"not seen up to a0 = {_f(a_max)}"
        elif b["lo"] is None:
            where = f"at or below a0 = {_f(b['hi'])} (the first point already shows it)"
        else:
            where = f"{_f(b['lo'])} < a0* <= {_f(b['hi'])}"
        notes = [
            f"bisection rounds {b['refined']}" if b.get("refined") else "",
            b.get("refine_stop", ""),
            "failed runs inside: " + ", ".join(map(_f, b["failed_between"]))
            if b["failed_between"]
            else "",
            "absent again at a0 = " + ", ".join(map(_f, b["absent_above"]))
            if b["absent_above"]
            else "",
        ]
        rows.append([name, where, "; ".join(n for n in notes if n) or "-"])
    return rows


def _fem_rows(study: MapStudy) -> list[list[str]]:
    rows = []
    for c in study.fem:
        if c["check"] is None:
            rows.append(
                [
                    _f(c["a0"]),
                    str(c["spec"]["level"]),
                    _f(c["spec"]["t_end"]),
                    "-",
                    "-",
                    "-",
                    f"FE failed: {c['error']}",
                    "-",
                ]
            )
            continue
        k = c["check"]
        ev = (
            "; ".join(
                f"{e['kind']} {_f(e['t_bie'], '.3f')} / {_f(e['t_fem'], '.3f')}"
                + (f" ({e['unresolved']} shorter than a step)" if e.get("unresolved") else "")
                for e in k["events"]
            )
            or "none"
        )
        rows.append(
            [
                _f(c["a0"]),
                str(c["spec"]["level"]),
                _f(k["t_end"], ".3g"),
                c["result"]["regions_source"],
                " > ".join(k["sequence_bie"]),
                " > ".join(k["sequence_fem"]),
                f"{ev} (step {k['step']:.3g})",
                "yes" if k["agree"] else "NO",
            ]
        )
    return rows
