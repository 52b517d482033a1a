"""Self-contained HTML report: tables and base64-embedded PNG figures, no external files."""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Any

from comparison.report.claims import AGREES, DIFFERS, NOT_MEASURED
from comparison.report.tables import Table, all_tables, notes

#: cells up to this many characters (numbers, short names) are never wrapped
SHORT = 14
#: cells that get a class: the verdict's colours, the claims' neutral marks
CELL_CLASS = {"PASS": "PASS", "FAIL": "FAIL", AGREES: "mark", DIFFERS: "mark", NOT_MEASURED: "mark"}

CSS = """body{font-family:system-ui,sans-serif;max-width:1000px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;padding:3px 8px;
font-size:90%;text-align:left}th{background:#f0f0f0}.PASS{color:#060;font-weight:bold}
.FAIL{color:#b00;font-weight:bold}
.mark{font-style:italic;color:#333;background:#f4f4f4;white-space:nowrap}.n{white-space:nowrap}
figure{margin:1em 0}figcaption{font-size:90%;color:#444}
img{max-width:100%}pre{background:#f6f6f6;padding:.5em;font-size:85%;overflow-x:auto}"""


def _cell(c: str) -> str:
    cls = CELL_CLASS.get(c, "n" if len(c) <= SHORT else "")
    return f'<td class="{cls}">{html.escape(c)}</td>' if cls else f"<td>{html.escape(c)}</td>"


def _table(t: Table) -> str:
    title, head, rows = t
    out = [
        f"<h2>{html.escape(title)}</h2>",
        "<table>",
        "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>",
    ]
    for r in rows:
        out.append("<tr>" + "".join(_cell(c) for c in r) + "</tr>")
    if not rows:
        out.append(f'<tr><td colspan="{len(head)}">none</td></tr>')
    out.append("</table>")
    return "\n".join(out)


def _img(path: Path, caption: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return (
        f'<figure><img alt="{html.escape(Path(path).stem)}" '
        f'src="data:image/png;base64,{data}"><figcaption>{html.escape(caption)}'
        f"</figcaption></figure>"
    )


def render_html(res: dict[str, Any], figures: list[tuple[str, str, Path]]) -> str:
    """The report as one HTML string."""
    sc = res["scene"]
    v = res["verdict"]
    failed = ", ".join(v["failed"]) or "none"
    parts = [
        (
            f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>crosscheck: "
            f"{html.escape(sc['name'])}</title><style>{CSS}</style></head><body>"
        ),
        f"<h1>Verification report: {html.escape(sc['name'])}</h1>",
        f"<p>{html.escape(sc['description'])}</p>",
        (
            f"<p>Overall verdict: <b class='{'FAIL' if v['overall'] == 'fail' else 'PASS'}'>"
            f"{html.escape(v['overall'].upper())}</b> (failed: {html.escape(failed)}). "
            f"Units: time {html.escape(res['units']['time'])}, length a_cr, pressure P/a_cr^2, "
            f"temperature T0.</p>"
        ),
    ]
    tables = all_tables(res)
    parts += [_table(t) for t in tables[:3]]
    parts.append("<h2>Figures</h2>")
    parts += [_img(p, cap) for _, cap, p in figures]
    parts += [_table(t) for t in tables[3:]]
    parts.append(
        "<h2>Units and rules</h2><ul>"
        + "".join(f"<li>{html.escape(n)}</li>" for n in notes(res))
        + "</ul>"
    )
    parts.append("<h2>Scene file</h2><pre>" + html.escape(sc.get("text", "")) + "</pre>")
    parts.append(
        "<h2>Versions</h2><pre>"
        + html.escape("\n".join(f"{k}: {val}" for k, val in res["versions"].items()))
        + "</pre>"
    )
    parts.append("</body></html>")
    return "\n".join(parts)
