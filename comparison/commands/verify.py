"""``crosscheck verify [--out DIR] [--cases KEYS] [--jobs N]``: the verification dossier.

Runs every shipped scene and the closed-form verification suite (:mod:`comparison.verify`)
in parallel through the executor, and writes ``DIR/index.html``, ``DIR/index.md`` and one
page per case under ``DIR/cases/``. Results are stored under ``DIR/store``: a rerun
reuses every case whose code has not changed (a scene also needs its folder
``DIR/scenes/<name>/``).

Exit status: 0 every case passes (a case with nothing to compare, the ``bie-only`` scene,
is "not judged" and does not fail), 1 a case fails or does not run, 2 bad input.
"""

from __future__ import annotations

import fnmatch
import sys
import time
from pathlib import Path

from comparison.errors import SceneError
from comparison.executor import add_executor_arguments, executor_from_args
from comparison.io import check_output_dir
from comparison.verify import numbers as fmt
from comparison.verify.catalogue import all_cases
from comparison.verify.dossier import write_dossier
from comparison.verify.engine import run_cases


def add_parser(sub):
    p = sub.add_parser(
        "verify",
        help="the verification dossier: every scene and closed-form case, one page each",
        description="Run every shipped scene, the closed-form cases and the FE against the "
        "reference tables (in parallel), and write the verification dossier DIR/index.html, "
        "DIR/index.md and one page per case under DIR/cases/. Results are stored under "
        "DIR/store; a rerun reuses every case whose code has not changed. Exit status: 0 no "
        "case fails, 1 a case fails or does not run, 2 bad input.",
    )
    p.add_argument(
        "--out",
        default="crosscheck-verify",
        metavar="DIR",
        help="dossier folder (default ./crosscheck-verify)",
    )
    p.add_argument(
        "--cases",
        default=None,
        metavar="KEYS",
        help="comma-separated case keys or shell patterns (e.g. 'gci-celik,scene-quick', "
        "'fe-*'); default: every case. --list shows the keys",
    )
    p.add_argument("--list", action="store_true", help="list the case keys and exit")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    add_executor_arguments(p)
    return p


def select(cases: list, spec: str | None) -> list:
    """The cases ``spec`` names (keys or patterns, comma-separated), in catalogue order."""
    if spec is None:
        return cases
    pats = [s.strip() for s in spec.split(",") if s.strip()]
    keys = [c.key for c in cases]
    bad = [p for p in pats if not fnmatch.filter(keys, p)]
    if not pats or bad:
        raise SceneError(
            f"--cases: no case matches {', '.join(bad) or repr(spec)} (cases: {', '.join(keys)})"
        )
    return [c for c in cases if any(fnmatch.fnmatchcase(c.key, p) for p in pats)]


def run(args) -> int:
    cases = all_cases()
    if args.list:
        for c in cases:
            print(f"{c.key:<26} {c.group:<18} {c.title}")
        return 0
    chosen = select(cases, args.cases)  # before anything runs
    out = check_output_dir(Path(args.out), "--out")
    executor = executor_from_args(args)
    if not args.quiet:
        print(f"verify: {len(chosen)} cases on {executor.describe()} -> {out}", file=sys.stderr)

    def progress(done, total, msg):
        if not args.quiet:
            print(f"  [{done}/{total}] {msg}", file=sys.stderr)

    t0 = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    runs = run_cases(chosen, out, executor, progress=progress)
    wall = time.perf_counter() - t0
    index = write_dossier(runs, out, wall_s=wall)
    for r in runs:
        q = r.governing
        detail = r.error or (
            ""
            if q is None
            else f"{q.name}: {fmt.value(q.computed) if q.error is None else fmt.error(q.error)} "
            f"vs {fmt.tolerance(q.tolerance)}"
        )
        state = r.verdict.upper() + (" (stored)" if r.reused else "")
        print(f"{r.case.key:<26} {state:<16} {detail}")
    failed = [r.case.key for r in runs if r.verdict == "fail"]
    print(f"dossier: {index} ({fmt.value(wall)} s); failed: {', '.join(failed) or 'none'}")
    return 1 if failed else 0
