"""Markdown report: the same tables as the HTML one, figures linked from ``figures/``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from comparison.report.tables import Table, all_tables, notes


def _table(t: Table) -> str:
    title, head, rows = t
    esc = [[c.replace("|", "\\|") for c in r] for r in rows] or [["none"] + [""] * (len(head) - 1)]
    lines = [f"## {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + [
        "| " + " | ".join(r) + " |" for r in esc
    ]
    return "\n".join(lines) + "\n"


def render_markdown(
    res: dict[str, Any], figures: list[tuple[str, str, Path]], out_dir: Path
) -> str:
    """The report as Markdown; image links are relative to ``out_dir``."""
    sc, v = res["scene"], res["verdict"]
    parts = [
        f"# Verification report: {sc['name']}",
        "",
        sc["description"],
        "",
        (
            f"Overall verdict: **{v['overall'].upper()}** (failed: "
            f"{', '.join(v['failed']) or 'none'}). "
            f"Units: time {res['units']['time']}, length a_cr, pressure P/a_cr^2, temperature T0."
        ),
        "",
    ]
    tables = all_tables(res)
    parts += [_table(t) for t in tables[:3]]
    parts.append("## Figures\n")
    for _, cap, p in figures:
        rel = Path(p).resolve().relative_to(Path(out_dir).resolve()).as_posix()
        parts.append(f"![{Path(p).stem}]({rel})\n\n*{cap}*\n")
    parts += [_table(t) for t in tables[3:]]
    parts.append("## Units and rules\n\n" + "\n".join(f"- {n}" for n in notes(res)) + "\n")
    parts.append(
        "## Versions\n\n" + "\n".join(f"- {k}: {val}" for k, val in res["versions"].items())
    )
    return "\n".join(parts) + "\n"
