"""The work-precision study's outputs: bench.md, bench.csv, bench.json and the figure."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from comparison.io import write_json


def _f(v, fmt=".3g"):
    if v is None:
        return "-"
    if isinstance(v, float):
        return "-" if not math.isfinite(v) else format(v, fmt)
    return str(v)


def bench_markdown(cases: list[dict]) -> str:
    lines = [
        "# Work-precision study",
        "",
        "Error: max over the run's time levels t_i in [0, t_end] of |a(t_i) - a_ref(t_i)| "
        "/ a_ref(t_i) (every dt is a multiple of the reference's). Reference: BIE "
        "fast on three levels (dt halved per level, as listed), Richardson-extrapolated "
        "pointwise in t with the observed sup-norm order. Times: the solver's own wall "
        "seconds (stats.wall_s), runs one after the other in one process; ratios come "
        "from one invocation.",
        "",
    ]
    for c in cases:
        ref = c["reference"]
        lines += [
            f"## a0 = {c['a0']:g}, t_end = {c['t_end']:g}",
            "",
            f"Reference levels {ref['levels']}, observed order p = {_f(ref['p'])}, "
            f"estimated reference error (time) {_f(ref['est_rel_error'])}; "
            f"rings {ref['rings_check']} vs {ref['levels'][0]['rings']} at the "
            f"coarsest reference dt differ by {_f(ref['rings_check_diff'])} "
            "(bound of the spatial error left)."
            + (
                f" Independent check: max rel diff {ref['independent_check']['max_rel_diff']:.2g}"
                f" to {ref['independent_check']['file']} on "
                f"{ref['independent_check']['nodes']} common time levels."
                if ref.get("independent_check")
                else ""
            ),
            "",
            "| solver | dt | rings | level | steps | unknowns | wall_s | max rel error |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in c["rows"]:
            lines.append(
                f"| {r['solver']} | {_f(r['dt'], '.4g')} | {_f(r['rings'])} | "
                f"{_f(r['level'])} | {_f(r['steps'])} | {_f(r['unknowns'])} | "
                f"{_f(r['wall_s'])} | {_f(r['error'])} |"
            )
        lines += ["", "Ratios (interpolated on the lower envelopes):"]
        for k, v in c["ratios"].items():
            if v.get("ratio") is None and v.get("ratio_lower_bound") is not None:
                lines.append(
                    f"- {k}: >= {v['ratio_lower_bound']:.3g} at error "
                    f"{v['target']:.3g} ({v['why']})"
                )
            elif v.get("ratio") is None:
                lines.append(f"- {k}: not available ({v.get('why')}; target {_f(v.get('target'))})")
            else:
                lines.append(
                    f"- {k}: {v['ratio']:.3g} at error {v['target']:.3g} "
                    f"({v['t_slow']:.3g} s vs {v['t_fast']:.3g} s)"
                )
        lines += ["", "Targets (time to reach the error; '-' = not reached):"]
        for k, v in c["targets"].items():
            lines.append(f"- {k}: {_f(v)}")
        if c["scaling"]:
            lines += ["", "Scaling exponents (log-log fit, finest points):"]
            for k, v in c["scaling"].items():
                if not k.endswith("_points"):
                    lines.append(f"- {k}: {v:.3g}")
        lines.append("")
    return "\n".join(lines)


def plot_bench(cases: list[dict], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(cases), figsize=(5.5 * len(cases), 4.5), squeeze=False)
    for ax, c in zip(axes[0], cases):
        for k, style in (("bie-paper", "s-"), ("bie-fast", "o-"), ("fem", "^-")):
            t, e = c["curves"][k]
            if t:
                order = np.argsort(t)
                ax.loglog(np.asarray(t)[order], np.asarray(e)[order], style, label=k)
        for lvl in (1e-2, 3e-3, 1e-3, 1e-4):
            ax.axhline(lvl, color="0.8", lw=0.6)
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("max_t |a - a_ref| / a_ref")
        ax.set_title(f"a0 = {c['a0']:g}, t in [0, {c['t_end']:g}]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_bench(cases: list[dict], out: Path) -> dict[str, Path]:
    """bench.md, bench.csv, bench.json and figures/work_precision.png."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"md": out / "bench.md", "csv": out / "bench.csv", "json": out / "bench.json"}
    paths["md"].write_text(bench_markdown(cases), encoding="utf-8")
    cols = ["a0", "solver", "dt", "rings", "level", "steps", "unknowns", "wall_s", "error"]
    with open(paths["csv"], "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for c in cases:
            for r in c["rows"]:
                w.writerow(r)
    write_json(paths["json"], cases, nonfinite="text")
    paths["figure"] = plot_bench(cases, out / "figures" / "work_precision.png")
    return paths
