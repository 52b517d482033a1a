"""Verification reports: figures (matplotlib Agg), tables, self-contained HTML, Markdown.

Everything is drawn from the results dict that the runner writes to ``results.json``, so
the report cannot show a number the results file does not hold.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from comparison.io import atomic_write
from comparison.report.figures import make_figures
from comparison.report.html import render_html
from comparison.report.markdown import render_markdown

__all__ = ["write_report"]

#: captions of renderings produced by fem_reference.render (file stem -> caption)
RENDER_CAPTIONS = {
    "T": (
        "FE temperature field in the r-z section near the contact (last requested time), "
        "three contact radii wide; lengths in a_cr (bottom, left) and in metres (top, right); "
        "the bar just above the surface marks the contact."
    ),
    "von_mises": (
        "FE von Mises stress in the r-z section near the contact (last requested time), "
        "three contact radii wide; lengths in a_cr (bottom, left) and in metres (top, right); "
        "the bar just above the surface marks the contact."
    ),
}


def write_report(
    res: dict[str, Any], out_dir: str | os.PathLike, extra_images: list[Path] = ()
) -> list[Path]:
    """Write ``figures/*.png``, ``report.html`` and ``report.md`` into ``out_dir``.

    ``extra_images`` (e.g. the FE renderings) are embedded after the figures.

    Returns
    -------
    list of Path
        Every file written.
    """
    out_dir = Path(out_dir)
    figs = make_figures(res, out_dir / "figures")
    for p in extra_images:
        stem = Path(p).stem
        field = stem.rsplit("_t", 1)[0]  # render_views names files "<field>_t<time>"
        cap = RENDER_CAPTIONS.get(field, f"FE rendering {stem}.")
        figs.append((stem, cap, Path(p)))
    res.setdefault("report", {})["figures"] = [
        {
            "key": k,
            "caption": c,
            "file": Path(p).resolve().relative_to(out_dir.resolve()).as_posix(),
        }
        for k, c, p in figs
    ]
    html_path, md_path = out_dir / "report.html", out_dir / "report.md"
    atomic_write(html_path, render_html(res, figs))
    atomic_write(md_path, render_markdown(res, figs, out_dir))
    return [p for _, _, p in figs] + [html_path, md_path]
