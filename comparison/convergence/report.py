"""Output of a convergence study: CSV and Markdown tables, JSON and log-log plots.

Part of :mod:`comparison.convergence`. :func:`write_outputs` writes everything of a
:class:`~comparison.convergence.study.Study`.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np

from comparison.convergence.study import Study
from comparison.io import write_json

__all__ = ["COLUMNS", "agreement_text", "markdown_table", "plot_ladders", "write_outputs"]


# ------------------------------------------------------------------------------ output
COLUMNS = [
    "solver",
    "vary",
    "quantity",
    "levels",
    "h_fine",
    "phi_fine",
    "n_fit",
    "p_ls",
    "phi_ext_ls",
    "rms_ls",
    "p_celik",
    "behaviour",
    "phi_ext21",
    "e_a21",
    "e_ext21",
    "gci21",
    "asymptotic",
    "value",
    "band",
    "band_rule",
    "wall_s_fine",
    "note",
]


def _fmt(v) -> str:
    if isinstance(v, float):
        if not math.isfinite(v):
            return "-"
        return f"{v:.6g}"
    return str(v)


def markdown_table(rows: list[dict], columns: Sequence[str] = COLUMNS) -> str:
    head = "| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n"
    return head + "".join(
        "| " + " | ".join(_fmt(r.get(c, "")) for c in columns) + " |\n" for r in rows
    )


def agreement_text(agree: list[dict]) -> str:
    if not agree:
        return "No quantity has finite GCI bands from both solvers: no agreement statement."
    lines = []
    for a in agree:
        verdict = "agree" if a["agree"] else "DISAGREE"
        lines.append(
            f"- {a['quantity']}: BIE {a['bie']:.7g} ± {a['bie_band']:.2g} "
            f"({a['bie_ladder']}, {a['bie_rule']}), FE {a['fem']:.7g} ± "
            f"{a['fem_band']:.2g} ({a['fem_ladder']}, {a['fem_rule']}): "
            f"|diff| = {a['difference']:.2g} vs allowed "
            f"{a['allowed']:.2g} -> {verdict}"
        )
    n_ok = sum(a["agree"] for a in agree)
    lines.append(
        f"\n{n_ok} of {len(agree)} quantities agree within the sum of their bands "
        "(GCI: Richardson value ± Celik GCI on a monotone ladder; GCI-Roy: finest value "
        "± 3 e_a21 / (r^q - 1), q the observed order bounded by the formal one, when the "
        "observed order is more than 10% from the formal one (Roy 2010); range: finest "
        "value ± 1.25 x the spread of the three finest levels otherwise)."
    )
    return "\n".join(lines)


def plot_ladders(rows: list[dict], folder: Path) -> list[Path]:
    """One log-log figure per quantity: |phi - phi_ext| against h with the fitted slope."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for q in dict.fromkeys(r["quantity"] for r in rows):
        fig, ax = plt.subplots(figsize=(6, 4.5))
        drawn = False
        for r in (r for r in rows if r["quantity"] == q):
            h, phi = np.asarray(r["h"]), np.asarray(r["phi"])
            ext, p, C = r.get("phi_ext_ls"), r.get("p_ls"), r.get("C_ls")
            if not all(math.isfinite(x) for x in (ext, p, C)):
                continue
            err = np.abs(phi - ext)
            ok = err > 0
            if ok.sum() < 2:
                continue
            # the fitted line is drawn only where the analysis took the ladder for a power
            # law: an order on its search bound or a non-monotone ladder (band rule
            # "range", analysis.analyse) has none, and a line through it plunges off the
            # data; where Roy's rule applied the observed order is far from the formal one
            # (not asymptotic), so the line is dashed, a description and not a rate
            bound = str(r.get("note", "")).startswith("p_ls on its search bound")
            rule = r.get("band_rule")
            if bound:
                tag, style = "no power law (p on its search bound)", None
            elif rule == "range":
                tag, style = f"p={p:.2f}, {r.get('behaviour', 'non-monotone')}: no line", None
            elif rule == "GCI-Roy":  # decided on Celik's three-finest order, named here
                formal, celik = r.get("p_formal", math.nan), r.get("p_celik", math.nan)
                tag = f"p={p:.2f}, not asymptotic (Celik {celik:.2f}, formal {formal:g})"
                style = "--"
            else:
                tag, style = f"p={p:.2f}", "-"
            (line,) = ax.loglog(h[ok], err[ok], "o", label=f"{r['solver']}:{r['vary']} {tag}")
            if style is not None:
                # over the levels the order was fitted to (the finest n_fit), not beyond
                fitted = np.sort(h)[: max(2, int(r.get("n_fit") or h.size))]
                hh = np.geomspace(fitted.min(), fitted.max(), 20)
                ax.loglog(hh, abs(C) * hh**p, style, color=line.get_color(), lw=0.8)
            drawn = True
        if not drawn:
            plt.close(fig)
            continue
        ax.set_xlabel("h (dt, 1/rings or 2^-level; dimensionless)")
        ax.set_ylabel(f"|{q} - extrapolated|")
        ax.set_title(f"{q}: observed orders (least-squares fit on finest levels)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        name = "".join(ch if ch.isalnum() else "_" for ch in q).strip("_")
        path = folder / f"convergence_{name}.png"
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def write_outputs(
    study: Study, out: Path, *, title: str = "Convergence study", plots: bool = True
) -> dict[str, Path]:
    """convergence.csv, convergence.md, convergence.json and figures/convergence_*.png."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "csv": out / "convergence.csv",
        "md": out / "convergence.md",
        "json": out / "convergence.json",
    }
    with open(paths["csv"], "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in study.rows:
            w.writerow({c: r.get(c, "") for c in COLUMNS})
    figs = plot_ladders(study.rows, out / "figures") if plots else []
    ladder_lines = "\n".join(
        f"- `{lad.label}`: h = {', '.join(f'{x:.4g}' for x in lad.h)}; "
        + "; ".join(
            ", ".join(
                f"{k}={s[k]:.4g}" if isinstance(s[k], float) else f"{k}={s[k]}"
                for k in ("dt", "rings", "level")
                if s.get(k) is not None
            )
            for s in lad.specs
        )
        for lad in study.ladders
    )
    md = (
        f"# {title}\n\n{study.sweep_summary}\n\n## Ladders (coarse to fine)\n\n{ladder_lines}\n\n"
        "## Observed orders and GCI\n\n"
        "p_ls: least-squares fit phi = phi_ext + C h^p on the finest levels (n_fit); "
        "p_celik, phi_ext21, e_a21, e_ext21, gci21, asymptotic: Celik et al. (2008) on the "
        "three finest levels (asymptotic ~ 1 in the asymptotic range).\n\n"
        + markdown_table(study.rows)
        + "\n## BIE vs FE within GCI\n\n"
        + agreement_text(study.agreement)
        + "\n"
    )
    if study.failures:
        md += "\n## Failed runs\n\n" + "\n".join(f"- {v}" for v in study.failures.values()) + "\n"
    if figs:
        md += "\n## Figures\n\n" + "\n".join(f"![{p.stem}](figures/{p.name})" for p in figs) + "\n"
    paths["md"].write_text(md, encoding="utf-8")
    write_json(
        paths["json"],
        {
            "rows": study.rows,
            "agreement": study.agreement,
            "summary": study.sweep_summary,
            "failures": study.failures,
            "ladders": [asdict(lad) for lad in study.ladders],
        },
        nonfinite="text",
    )
    for i, p in enumerate(figs):
        paths[f"figure{i}"] = p
    return paths
