"""``crosscheck bench [--out DIR] [--quick]``: work-precision study of both solvers.

Run time against the max relative error of a(t) on [0, t_end] for the BIE paper scheme, the
BIE fast scheme and the FE model at several levels, on a0 = 5 (t_end = 3) and a0 = 2
(t_end = 2), all against one reference: the BIE fast solution on three levels,
Richardson-extrapolated (documented in the output). Prints the table, the ratios (fast vs
paper at equal error; FE at 1% vs BIE at 1%), the accuracy targets and the scaling
exponents; writes ``bench.md``, ``bench.csv``, ``bench.json`` and
``figures/work_precision.png``. Runs go one after the other in this process (timings
must not share the cores); ``--resume`` reuses stored runs of an interrupted bench.
"""

from __future__ import annotations

import cProfile
import io
import json
import pstats
import shutil
import sys
from pathlib import Path

import numpy as np

from comparison import workprecision
from comparison.convergence import run_case
from comparison.errors import SceneError
from comparison.executor import make_executor
from comparison.io import check_output_dir
from comparison.sweep import Store


def add_parser(sub):
    p = sub.add_parser(
        "bench",
        help="work-precision study (run time against error)",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument(
        "--out",
        default="crosscheck-out/bench",
        metavar="DIR",
        help="output folder (default ./crosscheck-out/bench)",
    )
    p.add_argument("--quick", action="store_true", help="few, coarse runs (smoke test)")
    p.add_argument("--cases", default=None, help="comma list of cases (default: all: a0=5,a0=2)")
    p.add_argument("--no-fem", action="store_true", help="BIE only")
    p.add_argument(
        "--resume",
        action="store_true",
        help="reuse runs stored by an earlier (interrupted) bench in DIR/store",
    )
    p.add_argument(
        "--stored-code",
        action="store_true",
        help="with --resume: reuse the stored runs even if the solver code changed "
        "since (reanalysis of one earlier invocation)",
    )
    p.add_argument(
        "--profile",
        action="store_true",
        help="profile the finest BIE fast run of the first case (DIR/profile.txt)",
    )
    return p


def profile_case(spec: dict, path: Path, top: int = 30) -> str:
    """cProfile one case; the top functions by cumulative time go to ``path``."""
    prof = cProfile.Profile()
    prof.enable()
    run_case(spec)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("cumulative").print_stats(top)
    path.write_text(buf.getvalue(), encoding="utf-8")
    return buf.getvalue()


def independent_check(case: dict) -> dict | None:
    """Compare the bench reference with the BIE package's stored reference, if one exists
    for this case (``tests/data/bie_reference_a0_<a0>.json``, built by a different
    Richardson procedure): max relative difference on the common time levels."""
    root = Path(__file__).resolve().parents[2]
    f = root / "tests" / "data" / f"bie_reference_a0_{case['a0']:g}.json"
    if not f.is_file():
        return None
    d = json.loads(f.read_text(encoding="utf-8"))
    if abs(float(d.get("t_end", -1)) - case["t_end"]) > 1e-12:
        return None
    t2, a2 = np.asarray(d["t"], float), np.asarray(d["a"], float)
    t1, a1 = np.asarray(case["reference"]["t"], float), np.asarray(case["reference"]["a"], float)
    i1 = np.searchsorted(t1, t2).clip(0, t1.size - 1)
    common = np.abs(t1[i1] - t2) < 1e-9
    if not common.any():
        return None
    diff = np.abs(a1[i1][common] - a2[common]) / np.abs(a2[common])
    return {
        "file": str(f.relative_to(root)),
        "nodes": int(common.sum()),
        "max_rel_diff": float(diff.max()),
    }


def run(args) -> int:
    plans = workprecision.QUICK_PLANS if args.quick else workprecision.PLANS
    names = list(plans) if not args.cases else [c.strip() for c in args.cases.split(",")]
    bad = [n for n in names if n not in plans]
    if bad:
        raise SceneError(f"--cases: unknown {', '.join(bad)} (allowed: {', '.join(plans)})")
    out = check_output_dir(args.out, "--out")
    if args.stored_code and not args.resume:
        raise SceneError("--stored-code needs --resume")
    store = out / "store"
    if store.exists() and not args.resume:
        shutil.rmtree(store)  # fresh timings: every run measured in this invocation
    cases = []
    for name in names:
        code = None
        if args.stored_code:
            versions = Store(store / name).code_versions()
            code = versions[0] if versions else None
        print(f"bench {name}: running serially ...", file=sys.stderr)
        cases.append(
            workprecision.run_workprecision(
                plans[name],
                store / name,
                make_executor("serial"),
                with_fem=not args.no_fem,
                code=code,
                progress=lambda d, t, m: print(f"  [{d}/{t}] {m}", file=sys.stderr),
            )
        )
    for c in cases:
        c["reference"]["independent_check"] = independent_check(c)
    paths = workprecision.write_bench(cases, out)
    print(workprecision.bench_markdown(cases))
    for c in cases:
        chk = c["reference"]["independent_check"]
        if chk:
            print(
                f"reference a0={c['a0']:g} vs {chk['file']}: "
                f"max rel diff {chk['max_rel_diff']:.2g} "
                f"on {chk['nodes']} common time levels"
            )
    if args.profile:
        plan = plans[names[0]]
        dt, rings = plan.fast[-1]
        spec = {
            "solver": "bie-fast",
            "a0": plan.a0,
            "t_end": plan.t_end,
            "dt": dt,
            "rings": rings,
            "times": [],
            "pressure_times": [],
            "temperature": False,
        }
        text = profile_case(spec, out / "profile.txt")
        print("\n".join(text.splitlines()[:45]))
    print(f"written: {', '.join(str(p) for p in paths.values())}")
    failures = [f for c in cases for f in c["failures"]]
    for f in failures:
        print(f"  failed: {f}", file=sys.stderr)
    return 3 if failures else 0
