"""``crosscheck converge SCENE [--out DIR] [--quick]``: refinement ladders, orders, GCI.

For each solver of the scene (the BIE method it names, or ``--solvers``; the FE model if
the scene has one) four or more levels of each resolution parameter alone (BIE dt, rings;
FE dt, mesh level) and all together; for each quantity (a at the scene's pressure times
and t_end, max_t a, T(0,t_end), pressure peaks) the least-squares order on the finest
levels, the Richardson value and the Celik et al. (2008) GCI; CSV + Markdown tables,
log-log plots, and whether BIE and FE agree within their GCIs. Runs are stored under
``DIR/store`` and a rerun resumes (only missing runs are computed).

Exit status: 0 done (and BIE, FE agree within GCI where both exist), 1 they disagree,
2 bad input, 3 some runs failed (listed in the report; rerun to retry them).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from comparison import convergence
from comparison.errors import SceneError
from comparison.executor import add_executor_arguments, executor_from_args
from comparison.io import check_output_dir
from comparison.scenes import resolve_scene
from comparison.sweep import Store, canonical

from .argtypes import float_in, int_in

#: --quick: coarse but still 4 levels per ladder; the FE dt ladder on level 1, the level
#: ladder at the coarsest dt and no FE together ladder (its finest run, level 3 at the
#: finest dt, costs minutes): a smoke test of the whole chain in a few minutes
QUICK = {
    "bie": {
        "bie-fast": (0.2, 6, math.sqrt(2.0)),
        "bie-paper": (0.2, 5, 2.0),
        "synthetic": (0.25, 4, 2.0),
    },
    "fem_dt0": 0.2,
    "fem_level0": 0,
    "fem_dt_level": 1,
    "fem_level_dt": 0.25,
    "fem_together": False,
}
#: default ladders: coarsest settings; the FE dt ladder runs on level 2 (a level-3 run
#: costs about 1 s per step), the level ladder at the finest dt
DEFAULT = {"fem_dt0": 0.08, "fem_level0": 0, "fem_dt_level": 2}


def add_parser(sub):
    p = sub.add_parser(
        "converge",
        help="refinement ladders, observed orders and GCI",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("scene", metavar="SCENE", help="a .toml path or a shipped scene name")
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="output folder (default ./crosscheck-out/<scene>/converge)",
    )
    p.add_argument("--quick", action="store_true", help="coarse ladders (smoke test)")
    p.add_argument(
        "--levels", type=int_in(4, 12), default=4, help="levels per ladder (4..12; default 4)"
    )
    p.add_argument(
        "--solvers",
        default=None,
        help="comma list from bie-fast, bie-paper, fem, synthetic (default: the scene's solvers)",
    )
    p.add_argument(
        "--bie-dt0", type=float_in(0.0, 10.0), default=None, help="coarsest BIE dt, in (0, 10]"
    )
    p.add_argument(
        "--bie-rings0",
        type=int_in(2, 400),
        default=None,
        help="coarsest BIE ring count, 2..400 (fast: basis functions, at most 40)",
    )
    p.add_argument(
        "--fem-dt0",
        type=float_in(0.0, 10.0),
        default=None,
        help="coarsest FE dt in k t/a_cr^2, in (0, 10]",
    )
    p.add_argument(
        "--fem-level0", type=int_in(0, 6), default=None, help="coarsest FE mesh level, 0..6"
    )
    p.add_argument("--no-plots", action="store_true", help="tables only")
    p.add_argument(
        "--stored-code",
        action="store_true",
        help="reanalyse with the code version of the newest stored runs instead of "
        "the current one (nothing is recomputed for an unchanged ladder)",
    )
    add_executor_arguments(p)
    return p


def _solvers(args, scene) -> list[str]:
    if args.solvers:
        names = [s.strip() for s in args.solvers.split(",") if s.strip()]
        bad = [s for s in names if s not in convergence.CASE_RUNNERS]
        if bad:
            raise SceneError(
                f"--solvers: unknown {', '.join(bad)} "
                f"(allowed: {', '.join(sorted(convergence.CASE_RUNNERS))})"
            )
        return names
    names = []
    if scene.solvers.bie is not None:
        names.append(f"bie-{scene.solvers.bie.method}")
    if scene.solvers.fem is not None:
        names.append("fem")
    if not names:
        raise SceneError(f"{scene.source}: [solvers] names no solver to study")
    return names


def run(args) -> int:
    scene = resolve_scene(args.scene)
    if args.levels < 4:
        raise SceneError(
            f"--levels must be >= 4 (a fit on the finest levels needs them), got {args.levels}"
        )
    base = dict(QUICK if args.quick else DEFAULT)
    bie = dict(base.pop("bie", convergence.LadderPlan().bie))
    for k in ("bie_dt0", "bie_rings0", "fem_dt0", "fem_level0"):
        v = getattr(args, k)
        if v is None:
            continue
        if (k == "fem_level0" and v < 0) or (k != "fem_level0" and v <= 0):
            raise SceneError(
                f"--{k.replace('_', '-')} must be {'>= 0' if k == 'fem_level0' else '> 0'}, got {v}"
            )
        if k.startswith("bie"):
            i = 0 if k == "bie_dt0" else 1
            bie = {s: tuple(v if j == i else x for j, x in enumerate(t)) for s, t in bie.items()}
        else:
            base[k] = v
    base["bie"] = bie
    solvers = _solvers(args, scene)
    plan = convergence.LadderPlan(n_levels=args.levels, **base)
    t_end = scene.t_end
    times = sorted({float(t) for t in scene.outputs.pressure_times if t > 0} | {t_end})
    ladders = convergence.build_ladders(
        scene.physics.a0,
        t_end,
        solvers,
        plan,
        times=times,
        pressure_times=scene.outputs.pressure_times,
        temperature=True,
    )
    out = check_output_dir(
        Path(args.out) if args.out else Path("crosscheck-out") / scene.name / "converge", "--out"
    )
    n_runs = len({canonical(s) for lad in ladders for s in lad.specs})
    executor = executor_from_args(args)
    print(
        f"converge {scene.name}: {len(ladders)} ladders, {n_runs} runs, "
        f"{executor.describe()} -> {out}",
        file=sys.stderr,
    )

    def progress(done, total, msg):
        print(f"  [{done}/{total}] {msg}", file=sys.stderr)

    code = None
    if args.stored_code:
        versions = Store(out / "store").code_versions()
        if not versions:
            raise SceneError(f"--stored-code: no stored runs in {out / 'store'}")
        code = versions[0]
        print(f"  using stored code version {code}", file=sys.stderr)
    study = convergence.run_study(ladders, out / "store", executor, code=code, progress=progress)
    paths = convergence.write_outputs(
        study, out, title=f"Convergence study: {scene.name}", plots=not args.no_plots
    )
    print(study.sweep_summary)
    for r in study.rows:
        print(
            f"  {r['solver']:>9} {r['vary']:>9} {r['quantity']:<14} p_ls={r['p_ls']:.3g} "
            f"p_celik={r['p_celik']:.3g} ({r['behaviour']}) ext={r['phi_ext21']:.7g} "
            f"GCI={100 * r['gci21']:.3g}%"
        )
    print(convergence.agreement_text(study.agreement))
    print(f"tables: {paths['csv']}  {paths['md']}")
    if study.failures:
        for v in study.failures.values():
            print(f"  failed: {v}", file=sys.stderr)
        return 3
    return 0 if all(a["agree"] for a in study.agreement) else 1
