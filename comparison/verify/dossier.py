"""The verification dossier: ``index.html`` / ``index.md`` and one page per case.

Layout of a dossier folder::

    index.html, index.md        one row per case, each linking to its page
    cases/<key>.html, .md       the case page (code_aster validation-manual shape)
    cases/<key>/figure<n>.png   its figures; cases/<key>/case.json its full-precision result
    scenes/<name>/              a scene's own run (report.html, results.json, figures/)
    store/                      the stored case results a rerun reuses

Every number is printed by :mod:`comparison.verify.numbers` (one rounding rule).
"""

from __future__ import annotations

import html
import time
from collections.abc import Sequence
from pathlib import Path

from comparison.io import atomic_write, jsonable, write_json
from comparison.verify import numbers as fmt
from comparison.verify.case import CaseRun
from comparison.verify.figures import case_figures
from comparison.verify.quantity import Quantity

__all__ = ["write_dossier"]

#: a table cell: text, and the link it carries (or None)
Cell = tuple[str, str | None]

CSS = """body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;color:#222;
padding:0 1em}table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;
padding:3px 7px;font-size:88%;text-align:left;vertical-align:top}th{background:#f0f0f0}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
.pass{color:#060;font-weight:bold}.fail{color:#b00;font-weight:bold}
.not-judged{color:#555;font-style:italic}figure{margin:1em 0}figcaption{font-size:90%;
color:#444}img{max-width:100%}dt{font-weight:bold;margin-top:.6em}dd{margin-left:1.5em}
.small{font-size:85%;color:#555}"""

INDEX_HEAD = [
    "case",
    "what it verifies",
    "reference (source)",
    "quantity",
    "reference value",
    "computed value",
    "error",
    "tolerance",
    "verdict",
]
RESULT_HEAD = [
    "quantity",
    "reference value",
    "computed value",
    "error",
    "tolerance",
    "where",
    "verdict",
]
_NUMERIC = {"reference value", "computed value", "error", "tolerance"}


def _verdict_label(v: str) -> str:
    return {"pass": "PASS", "fail": "FAIL"}.get(v, v)


def _q_cells(q: Quantity) -> list[Cell]:
    err = fmt.value(None) if q.error is None else fmt.error(q.error)
    kind = {"rel": " (rel.)", "abs": " (abs.)"}.get(q.kind, "")
    return [
        (q.name, None),
        ((fmt.given if q.given else fmt.value)(q.reference), None),
        (fmt.value(q.computed), None),
        (err + (kind if q.error is not None else ""), None),
        (fmt.tolerance(q.tolerance), None),
        (q.where or "", None),
        ("PASS" if q.passed else "FAIL", None),
    ]


def _index_row(run: CaseRun, href: str) -> list[Cell]:
    c, q = run.case, run.governing
    more = len(run.quantities) - 1
    if q is None:
        qcells = [("(no quantity: " + (run.error or "nothing compared") + ")", None)] + [
            (fmt.value(None), None)
        ] * 4
    else:
        name = q.name + (f" (+{more} more on the page)" if more > 0 else "")
        cells = _q_cells(q)
        qcells = [(name, None)] + cells[1:5]
    return [
        (c.key, href),
        (c.title, None),
        (c.short or f"{c.reference} ({c.source})", None),
        *qcells,
        (_verdict_label(run.verdict), None),
    ]


# ---------------------------------------------------------------------------- renderers
def _html_cell(cell: Cell, head: str) -> str:
    text, href = cell
    body = html.escape(text)
    if href:
        body = f'<a href="{html.escape(href)}">{body}</a>'
    cls = []
    if head in _NUMERIC:
        cls.append("num")
    if text in ("PASS", "FAIL", "not judged"):
        cls.append(text.lower().replace(" ", "-"))
    attr = f' class="{" ".join(cls)}"' if cls else ""
    return f"<td{attr}>{body}</td>"


def _html_table(head: list[str], rows: list[list[Cell]]) -> str:
    out = ["<table>", "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"]
    for r in rows:
        out.append("<tr>" + "".join(_html_cell(c, h) for c, h in zip(r, head)) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _md_text(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _md_table(head: list[str], rows: list[list[Cell]]) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [f"[{_md_text(t)}]({h})" if h else _md_text(t) for t, h in r]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def _html_page(title: str, body: list[str]) -> str:
    return (
        f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>"
        f"{html.escape(title)}</title><style>{CSS}</style></head><body>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )


# ------------------------------------------------------------------------------ the pages
def _summary(runs: Sequence[CaseRun]) -> str:
    verdicts = [r.verdict for r in runs]
    n_pass, n_fail = verdicts.count("pass"), verdicts.count("fail")
    n_nj = verdicts.count("not judged")
    overall = "FAIL" if n_fail else "PASS"
    reused = sum(r.reused for r in runs)
    return (
        f"Overall: {overall}. {len(runs)} cases: {n_pass} pass, {n_fail} fail"
        + (f", {n_nj} not judged (nothing to compare)" if n_nj else "")
        + f"; {len(runs) - reused} run now, {reused} reused from the store."
    )


def _case_body(run: CaseRun, figs: list[tuple[str, str]]) -> tuple[list[str], list[str]]:
    """(HTML parts, Markdown parts) of one case page; ``figs``: (caption, relative src)."""
    c = run.case
    v = _verdict_label(run.verdict)
    rows = [_q_cells(q) for q in run.quantities]
    sections = [
        ("Purpose", c.title),
        ("Reference solution", c.reference),
        ("Source", c.source),
        ("Uncertainty of the reference", c.uncertainty),
        ("Method", c.method),
    ]
    h = [
        '<p class="small"><a href="../index.html">← dossier index</a></p>',
        f"<h1>{html.escape(c.key)}: {html.escape(c.title)}</h1>",
        f'<p>Verdict: <span class="{run.verdict.replace(" ", "-")}">{html.escape(v)}</span> '
        f"({html.escape(c.group)})</p>",
    ]
    m = [
        "[← dossier index](../index.md)",
        "",
        f"# {c.key}: {c.title}",
        "",
        f"Verdict: **{v}** ({c.group})",
        "",
    ]
    for i, (head, text) in enumerate(sections, start=1):
        h.append(f"<h2>{i}. {html.escape(head)}</h2><p>{html.escape(text)}</p>")
        m += [f"## {i}. {head}", "", text, ""]
    h.append(f"<h2>{len(sections) + 1}. Results</h2>")
    m += [f"## {len(sections) + 1}. Results", ""]
    if run.error:
        h.append(f'<p class="fail">The case did not run: {html.escape(run.error)}</p>')
        m += [f"**The case did not run:** {run.error}", ""]
    if rows:
        h.append(_html_table(RESULT_HEAD, rows))
        m += [_md_table(RESULT_HEAD, rows), ""]
    h.append(
        f'<p class="small">{html.escape(fmt.RULE)} Full precision: '
        f'<a href="{html.escape(c.key)}/case.json">case.json</a>.</p>'
    )
    m += [f"{fmt.RULE} Full precision: [case.json]({c.key}/case.json).", ""]
    links = list(c.links)
    scene = (run.result or {}).get("scene")
    if scene and scene.get("report"):
        links.append(("the scene's own verification report", f"../{scene['folder']}/report.html"))
    if links:
        h.append(
            "<ul>"
            + "".join(f'<li><a href="{html.escape(u)}">{html.escape(t)}</a></li>' for t, u in links)
            + "</ul>"
        )
        m += [f"- [{t}]({u.replace('.html', '.md')})" for t, u in links] + [""]
    h.append(f"<h2>{len(sections) + 2}. Figures</h2>")
    m += [f"## {len(sections) + 2}. Figures", ""]
    if not figs:
        h.append("<p>No figure: the quantities above are point values.</p>")
        m += ["No figure: the quantities above are point values.", ""]
    for cap, src in figs:
        h.append(
            f'<figure><img src="{html.escape(src)}" alt="{html.escape(cap)}">'
            f"<figcaption>{html.escape(cap)}</figcaption></figure>"
        )
        m += [f"![{cap}]({src})", "", f"*{cap}*", ""]
    how = "reused from the store" if run.reused else "run now"
    wall = "" if run.wall_s is None else f", {fmt.value(run.wall_s)} s when it ran"
    h.append(f'<p class="small">Result {how}{html.escape(wall)}.</p>')
    m += [f"Result {how}{wall}.", ""]
    return h, m


def _scene_figures(run: CaseRun) -> list[tuple[str, str]]:
    scene = (run.result or {}).get("scene") or {}
    keep = ("radius.png", "radius_error.png", "contact_map.png")
    return [
        (f"From the scene's report: {Path(f).name}", f"../{scene['folder']}/{f}")
        for f in scene.get("figures", [])
        if Path(f).name in keep
    ]


def _write_case(run: CaseRun, cases_dir: Path) -> None:
    key = run.case.key
    own = cases_dir / key
    own.mkdir(parents=True, exist_ok=True)
    write_json(
        own / "case.json",
        jsonable(
            {"case": key, "verdict": run.verdict, "error": run.error, "result": run.result},
            nonfinite="text",
        ),
    )
    drawn = case_figures(key, (run.result or {}).get("series", {}), own)
    figs = [(cap, f"{key}/{p.name}") for cap, p in drawn] + _scene_figures(run)
    h, m = _case_body(run, figs)
    atomic_write(cases_dir / f"{key}.html", _html_page(f"crosscheck verify: {key}", h))
    atomic_write(cases_dir / f"{key}.md", "\n".join(m))


def write_dossier(runs: Sequence[CaseRun], root: Path, wall_s: float | None = None) -> Path:
    """Write the index and every case page into ``root``; returns ``index.html``."""
    root = Path(root)
    cases_dir = root / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    for run in runs:
        _write_case(run, cases_dir)
    rows_h = [_index_row(r, f"cases/{r.case.key}.html") for r in runs]
    rows_m = [_index_row(r, f"cases/{r.case.key}.md") for r in runs]
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    took = (
        "" if wall_s is None else f" The cases took {fmt.value(wall_s)} s of wall time in this run."
    )
    intro = (
        "Everything this framework verifies, and how it came out: the closed-form and "
        "published-number cases, then the shipped scenes (the FE against the BIE). Each row "
        "shows the case's governing quantity (the one nearest to, or furthest past, its "
        "tolerance); the case page lists them all."
    )
    h = [
        "<h1>crosscheck verification dossier</h1>",
        f"<p><b>{html.escape(_summary(runs))}</b>{html.escape(took)}</p>",
        f"<p>{html.escape(intro)}</p>",
        _html_table(INDEX_HEAD, rows_h),
        f'<p class="small">{html.escape(fmt.RULE)} Written {stamp}.</p>',
    ]
    m = [
        "# crosscheck verification dossier",
        "",
        f"**{_summary(runs)}**{took}",
        "",
        intro,
        "",
        _md_table(INDEX_HEAD, rows_m),
        "",
        f"{fmt.RULE} Written {stamp}.",
        "",
    ]
    index = root / "index.html"
    atomic_write(index, _html_page("crosscheck verification dossier", h))
    atomic_write(root / "index.md", "\n".join(m))
    return index
