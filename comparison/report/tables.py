"""Report tables as ``(title, headers, rows)`` of strings, built from a results dict.

Both the HTML and the Markdown writer render these, so the two reports show the same
numbers, formatted from ``results.json`` by the one rounding rule of
:mod:`comparison.report.numbers`.
"""

from __future__ import annotations

from typing import Any

from comparison.metrics import B_EPS, N_R, T_TINY
from comparison.report.claims import CLAIM_RULE, claims_table
from comparison.report.numbers import ROUNDING_RULE, fmt, pct
from comparison.scenes import TOLERANCE_KEYS

Table = tuple[str, list[str], list[list[str]]]

__all__ = ["Table", "all_tables", "fmt", "notes", "pct", "verdict_table"]


def parameters_table(res: dict[str, Any]) -> Table:
    p = res["parameters"]
    rows = [
        ["a0 = a(0)/a_cr", fmt(p["a0"], "given"), "–"],
        ["t_end", fmt(p["t_end"], "given"), "k t / a_cr^2"],
    ]
    units = {
        "E": "Pa",
        "nu": "–",
        "alpha": "1/K",
        "conductivity": "W/(m K)",
        "diffusivity": "m^2/s",
        "friction": "–",
        "speed": "m/s",
        "load": "N",
        "radius": "m",
    }
    for k, v in (p.get("si") or {}).items():
        rows.append([k, fmt(v, "given"), units.get(k, "")])
    sc = p.get("scales") or {}
    for k, unit in (
        ("a_cr", "m"),
        ("a_hertz", "m"),
        ("delta_hertz", "m"),
        ("T0", "K"),
        ("time_scale", "s (a_cr^2/k)"),
        ("pressure_scale", "Pa (P/a_cr^2)"),
    ):
        if k in sc:
            rows.append([k, fmt(sc[k]), unit])
    for k, v in (p.get("fem_scales") or {}).items():  # the FE package's own derivation
        rows.append([f"{k} (fem_reference)", fmt(v), "recomputed independently by the FE model"])
    if not sc:
        rows.append(["SI parameters", "not needed", "no FE run: dimensionless only"])
    return "Scene and physical parameters", ["quantity", "value", "unit"], rows


EXTRA_CHECKS = {
    "annulus_timing": "annulus open/close times",
    "a0_consistency": "|a0 of fem_reference.Parameters / scene a0 - 1| (scales agree)",
}


def by_how_much(c: dict[str, Any]) -> str:
    """How far a check's value lies from its tolerance, on a pass as on a fail.

    Pass: the share of the tolerance used; fail: how far above it (or, where no ratio
    means anything, the solver's own words); empty only for a check that was not run.
    """
    if c["pass"] is None:
        return ""
    where = f" (worst at {c['where']})" if c.get("where") else ""
    value, tol = c["value"], c["tolerance"]
    numeric = isinstance(value, (int, float)) and isinstance(tol, (int, float))
    if c["pass"]:
        if not numeric:  # e.g. annulus_timing: the tolerance is a rule in words
            return f"within: {tol}"
        if tol > 0:
            return f"{pct(value / tol)} of the tolerance used" + where
        return "exact, as required" + where
    if isinstance(c.get("excess"), float):
        return f"{pct(c['excess'])} above the tolerance" + where
    return c.get("note") or f"not within: {tol}"


def verdict_table(res: dict[str, Any]) -> Table:
    rows = []
    for key, c in res["verdict"]["checks"].items():
        state = {True: "PASS", False: "FAIL", None: "not measured"}[c["pass"]]
        if c["pass"] is None and c.get("note"):
            state = c["note"]  # "not measured (no ... output from both solvers)"
        rows.append(
            [
                key,
                TOLERANCE_KEYS.get(key, EXTRA_CHECKS.get(key, key)),
                fmt(c["value"], "error"),
                fmt(c["tolerance"], "given"),
                state,
                by_how_much(c),
            ]
        )
    return (
        f"Verdict: {res['verdict']['overall'].upper()}",
        ["check", "quantity", "measured", "tolerance", "result", "by how much"],
        rows,
    )


def metrics_table(res: dict[str, Any]) -> Table:
    m = res.get("metrics") or {}
    rows = []
    if "radius" in m:
        r = m["radius"]
        rows += [
            [
                "a(t)",
                "max relative difference",
                fmt(r["max_rel"], "error"),
                f"at t = {fmt(r['t_at_max'], 'given')}",
            ],
            [
                "a(t)",
                "RMS relative difference",
                fmt(r["rms_rel"], "error"),
                f"{r['grid_points']} common time levels",
            ],
        ]
    if "inner_radius" in m:
        b = m["inner_radius"]
        rows.append(
            [
                "b(t)",
                "max absolute difference [a_cr]",
                fmt(b["max_abs"], "error"),
                f"largest b: BIE {fmt(b['b_max_ref'])}, FE {fmt(b['b_max_test'])}",
            ]
        )
        ev = (
            "; ".join(
                f"{e['kind']} {fmt(e['t_ref'], 'given')} vs {fmt(e['t_test'], 'given')}"
                for e in b["event_pairs"]
            )
            or "no annulus in either solver"
        )
        rows.append(["b(t)", "annulus open/close times (BIE vs FE)", fmt(b["timing_ok"]), ev])
    if "regions" in m:
        rows += region_rows(m["regions"])
    if "temperature" in m:
        for r, e in m["temperature"]["radii"].items():
            rows.append(
                [
                    f"T(r={r})",
                    "max relative difference (T not tiny)",
                    fmt(e["max_rel"], "error"),
                    (
                        f"at t = {fmt(e.get('t_at_max'), 'given')}; "
                        f"{e['points_judged']} levels judged; "
                        f"max |dT|/peak {fmt(e['max_abs_over_peak'], 'error')}"
                    ),
                ]
            )
    if "pressure" in m:
        for t, e in m["pressure"]["times"].items():
            rows.append(
                [
                    f"p(r, t={t})",
                    "relative L2 difference",
                    fmt(e["rel_l2"], "error"),
                    (
                        f"peak BIE {fmt(e['peak_ref'])} at r = {fmt(e['r_peak_ref'])}, "
                        f"FE {fmt(e['peak_test'])} at r = {fmt(e['r_peak_test'])}"
                    ),
                ]
            )
            rows.append(
                [f"p(r, t={t})", "relative peak difference", fmt(e["peak_rel"], "error"), ""]
            )
    if "approach" in m:
        rows.append(
            [
                "Delta0",
                "max |increment difference|",
                fmt(m["approach"]["max_abs_increment"], "error"),
                "",
            ]
        )
    return (
        "Agreement metrics (BIE is the reference)",
        ["quantity", "metric", "value", "detail"],
        rows,
    )


SOLVER_NAMES = {"bie": "BIE", "fem": "FE"}


def region_rows(g: dict[str, Any]) -> list[list[str]]:
    """Rows of the contact-region metrics: counts, every edge, events, data source."""
    first = g["first_mismatch"]
    rows = [
        [
            "regions",
            "interval-count mismatches (levels)",
            fmt(g["count_mismatch"]),
            f"{g['levels_judged']} levels judged, {g['levels_near_events']} within one step "
            "of an event not judged"
            + (
                ""
                if first is None
                else f"; first at t = {fmt(first['t'], 'given')}: BIE "
                f"{first['count_ref']}, FE {first['count_test']}"
            ),
        ]
    ]
    for name, e in g["edges"].items():
        rows.append(
            [
                "regions",
                f"{name}: max |difference| [a_cr]",
                fmt(e["max_abs"], "error"),
                f"at t = {fmt(e['t_at_max'], 'given')}"
                + (" (within one step of an event)" if e["near_event"] else "")
                + f"; away from events {fmt(e['max_abs_away'], 'error')}; {e['levels']} levels "
                "with equal counts",
            ]
        )
    pairs = "; ".join(
        f"{p['kind_ref']} {fmt(p['t_ref'], 'given')} vs "
        f"{'' if p['kind_test'] == p['kind_ref'] else p['kind_test'] + ' '}"
        f"{fmt(p['t_test'], 'given')} ({fmt(p['steps'], 'error')} steps)"
        for p in g["event_pairs"]
    )
    rows.append(
        [
            "regions",
            "events: max time difference [steps]",
            fmt(g["event_max_steps"], "error"),
            (pairs or "no events in either solver")
            + ("" if g["sequence_ok"] else f"; {g['where']['event_max_steps']}"),
        ]
    )
    src = "; ".join(
        f"{SOLVER_NAMES.get(lab, lab)}: regions {p['regions']}, events {p['events']}"
        for lab, p in g["provenance"].items()
    )
    rows.append(["regions", "where the regions come from", "–", src])
    return rows


#: cost counters shown in the report, in the names both solvers share
COST_KEYS = ("wall_s", "steps", "unknowns", "rings", "solves", "factorisations", "iterations")


#: counters that repeat a setting of the scene (printed as given, not as a computed value)
SETTINGS = ("dt",)

_COST_WORDS = ("wall", "dof", "node", "level", "dt", "iter", "factor", "back_sub", "xi_nodes")


def cost_table(res: dict[str, Any]) -> Table:
    labels = list(res["stats"])
    keys = [k for k in COST_KEYS if any(k in res["stats"][lab] for lab in labels)]
    # further scalar counters that explain the cost (times, sizes, steps), not diagnostics
    extra = sorted(
        {
            k
            for lab in labels
            for k, v in res["stats"][lab].items()
            if k not in keys
            and isinstance(v, (int, float))
            and not isinstance(v, bool)
            and any(w in k for w in _COST_WORDS)
        }
    )
    rows = [
        [k]
        + [fmt(res["stats"][lab].get(k), "given" if k in SETTINGS else "value") for lab in labels]
        for k in keys + extra
    ]
    return "Cost counters", ["counter"] + labels, rows


def skipped_table(res: dict[str, Any]) -> Table:
    rows = [[s["what"], s["why"]] for s in res["skipped"]]
    return "What the runner skipped", ["skipped", "why"], rows


def notes(res: dict[str, Any]) -> list[str]:
    """Units and the rules behind the metrics, stated once in every report."""
    a0 = res["parameters"]["a0"]
    return [
        ROUNDING_RULE,
        (
            "By how much: on a pass the share of the tolerance the measured value uses, on a "
            "fail how far above the tolerance it lies; empty only where the check was not run."
        ),
        CLAIM_RULE,
        (
            "Time is k t / a_cr^2 everywhere. The paper's linear law a(t) = a0 - 0.425 t holds in "
            f"the unit 4 k t / a_cr^2 (docs/errata.md, erratum 5); in ours it is a0 - 1.7 t "
            f"(= {fmt(a0, 'given')} - 1.7 t here)."
        ),
        (
            "Common time grid: the time levels both solvers share (when there are enough), so "
            "nothing is interpolated; otherwise the coarser solver's levels with the other solver "
            "interpolated by monotone cubics (PCHIP; linear for b). a(t): |a_FE - a_BIE| / a_BIE."
        ),
        (
            f"T(r,t): relative difference only where |T_ref| >= {fmt(T_TINY, 'given')} max|T_ref| "
            "(T not tiny); "
            "the absolute difference over the peak is shown beside it."
        ),
        (
            f"b(t): annulus open where b > {fmt(B_EPS, 'given')} a_cr; open/close times "
            "agree when each pair differs by at most one (the larger) time step."
        ),
        (
            f"p(r): both profiles on {N_R} uniform radii over [0, max a], zero outside contact; "
            "relative L2 with the area weight r dr; peak difference relative to the BIE peak."
        ),
        (
            "Delta0: compared as increments Delta0(t) - Delta0(0), and only with an approach_abs "
            "tolerance (the half-space approach grows like ln t; the FE body has its own "
            "compliance)."
        ),
        (
            "Contact regions: sorted disjoint intervals (r_in, r_out) per level [a_cr]. The "
            "interval counts must agree at every common level except within one step (the larger "
            "of the two solvers' local steps) of an event of either solver; where they agree, "
            "edges are matched by order (edge 2k-1 inner, 2k outer edge of interval k) and their "
            "max |difference| over those levels is judged, the max away from events shown beside "
            "it (an edge born at an event grows like sqrt(t - t_e)); events (centre-opens, "
            "centre-closes, ring-separates, contact-appears, interval-vanishes, merge) must come "
            "in the same kinds and order, their time difference counted in the larger local step "
            "(inf when the sequences differ)."
        ),
        (
            "A result without regions (stored before the solvers reported them) gets them from a "
            f"and b: a disk where b <= {fmt(B_EPS, 'given')} a_cr, else the annulus (b, a), "
            "split by the gap stats['separated_ring'] where the fast BIE scheme recorded one; "
            "without stats['events'] its events are read off its regions. The region rows say "
            "which series this applies to."
        ),
    ]


def all_tables(res: dict[str, Any]) -> list[Table]:
    return [
        parameters_table(res),
        verdict_table(res),
        metrics_table(res),
        cost_table(res),
        claims_table(res),
        skipped_table(res),
    ]
