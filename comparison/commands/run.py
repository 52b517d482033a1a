"""``crosscheck run [SCENE ...] [--out DIR] [--quiet]``: the project's main job.

SCENE is a ``.toml`` path or a shipped scene's name; with none, the shipped ``quick`` scene
runs into ``./crosscheck-out/quick/``. Each scene writes into ``DIR/<scene name>/``
(default ``DIR`` = ``./crosscheck-out``). Exit status: 0 every tolerance met (or nothing to
compare), 1 a tolerance missed (the summary and the report say which and by how much),
2 bad input, 3 a solver failure (set by :mod:`comparison.cli`).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from comparison import runner
from comparison.errors import SceneError
from comparison.executor import add_executor_arguments, executor_from_args
from comparison.io import check_output_dir
from comparison.scenes import resolve_scene


def add_parser(sub):
    p = sub.add_parser(
        "run",
        help="run scenes: both solvers, metrics, verification report",
        description="Run scenes (a .toml path or a shipped name; none: quick): the solvers "
        "compute only what the outputs need; writes DIR/<name>/results.json, "
        "report.html, report.md, figures/ (and vtk/ when asked). Exit status: 0 "
        "every tolerance met, 1 a tolerance missed (the summary says which and by "
        "how much), 2 bad input, 3 a solver failure.",
    )
    p.add_argument(
        "scenes",
        nargs="*",
        metavar="SCENE",
        help="a .toml path or a shipped scene name (default: quick)",
    )
    p.add_argument(
        "--out",
        default="crosscheck-out",
        metavar="DIR",
        help="output folder; each scene goes to DIR/<name>/ (default ./crosscheck-out)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress display")
    add_executor_arguments(p)
    return p


def _run_one(task: tuple) -> dict:
    """Run one scene (in a worker): ``(scene, out_dir) -> {exit_code, summary}``."""
    scene, out_dir = task
    outcome = runner.run_scene(scene, out_dir, quiet=True)
    return {"exit_code": outcome.exit_code, "summary": _summary(outcome)}


def _summary(outcome) -> str:
    r = outcome.results
    v = r["verdict"]
    lines = [
        f"{r['scene']['name']}: {v['overall'].upper()}  "
        f"({r['timing']['total_wall_s']:.1f} s) -> {outcome.out_dir}"
    ]
    for key, c in v["checks"].items():
        if c["pass"] is None:
            lines.append(f"  {key}: not measured")
            continue
        val = c["value"] if isinstance(c["value"], str) else f"{c['value']:.4g}"
        tol = c["tolerance"] if isinstance(c["tolerance"], str) else f"{c['tolerance']:.4g}"
        state = "ok" if c["pass"] else "FAILED"
        by = (
            f" (exceeds the tolerance by {100 * c['excess']:.3g}%)"
            if c["pass"] is False and isinstance(c.get("excess"), float)
            else ""
        )
        at = f" at {c['where']}" if c.get("where") else ""
        lines.append(f"  {key}: {val}{at} vs tolerance {tol}: {state}{by}")
    return "\n".join(lines)


def run(args) -> int:
    specs = args.scenes or ["quick"]
    scenes = [resolve_scene(s) for s in specs]  # all validated before anything runs
    names = [s.name for s in scenes]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise SceneError(
            f"scene names must be unique in one run (output folders), "
            f"repeated: {', '.join(sorted(dup))}"
        )
    out = Path(args.out)
    for folder in [out] + [out / n for n in names]:  # before any scene runs
        check_output_dir(folder, "--out")
    if len(scenes) == 1 or getattr(args, "serial", False):
        code = 0
        for sc in scenes:
            outcome = runner.run_scene(sc, out / sc.name, quiet=args.quiet)
            print(_summary(outcome), file=sys.stdout)
            code = max(code, outcome.exit_code)
        return code
    # Several scenes: one task each through the executor (process pool by default, Dask
    # with --scheduler/--dask-local); progress bars are off in workers, summaries arrive
    # as scenes finish. A scene whose solver fails is reported and gives exit status 3.
    if getattr(args, "jobs", None) is None and not (args.scheduler or args.dask_local):
        args.jobs = max(1, min(len(scenes), os.cpu_count() or 1))
    code = 0
    with executor_from_args(args) as ex:
        if not args.quiet:
            print(f"run: {len(scenes)} scenes on {ex.describe()}", file=sys.stderr)
        for oc in ex.run(_run_one, [(sc, out / sc.name) for sc in scenes]):
            name = scenes[oc.index].name
            if oc.ok:
                print(oc.value["summary"], file=sys.stdout)
                code = max(code, oc.value["exit_code"])
            else:
                print(
                    f"{name}: FAILED to run: {oc.error.splitlines()[0] if oc.error else '?'}",
                    file=sys.stdout,
                )
                code = max(code, 3)
    return code
