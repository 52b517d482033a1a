"""``crosscheck map [--out DIR] [--points N] ...``: regime map of the contact topology over a0.

The BIE fast scheme runs at ``--points`` log-spaced a0 in ``[--a0-min, --a0-max]`` until the
contact is a disk again within 1% of the steady radius, or until ``--t-max`` (time
k t / a_cr^2); the topology over time, the events and the settle time of every a0 go into
a figure, an event table (CSV, Markdown) and a report page (HTML, Markdown) with the
thresholds of the centre opening, a separated ring and two annuli, and FE spot-checks
(mesh level 1; ``--no-fem`` skips them) at the map points nearest to a0 = 1 and 3 and at
the first point showing each feature. Runs are stored under ``DIR/store`` and a rerun
resumes (only missing or failed runs are computed).

Exit status: 0 done (and every FE spot-check agrees with the BIE), 1 a spot-check
disagrees, 2 bad input, 3 some runs failed (listed in the report; rerun to retry them).
"""

from __future__ import annotations

import sys
from pathlib import Path

from .. import regime_map as rm
from ..errors import SceneError
from ..executor import add_executor_arguments, executor_from_args
from ..regime_map import threshold_rows
from ..scenes import A0_RANGE
from .argtypes import float_in, int_in

#: bounds of the options (a0 as for the scenes; t beyond 200 costs hours per a0)
T_MAX_RANGE = (0.0, 200.0)
POINTS_RANGE = (2, 200)
REFINE_RANGE = (0, 8)


def add_parser(sub):

    p = sub.add_parser(
        "map",
        help="regime map of the contact topology over a0",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument(
        "--out",
        default="crosscheck-out/map",
        metavar="DIR",
        help="output folder (default ./crosscheck-out/map)",
    )
    p.add_argument(
        "--points",
        metavar="N",
        type=int_in(*POINTS_RANGE),
        default=rm.POINTS,
        help=f"number of log-spaced a0, {POINTS_RANGE[0]}..{POINTS_RANGE[1]} (default {rm.POINTS})",
    )
    p.add_argument(
        "--a0-min",
        metavar="X",
        dest="a0_min",
        type=float_in(*A0_RANGE),
        default=rm.A0_MIN,
        help=f"smallest a0, in ({A0_RANGE[0]:g}, {A0_RANGE[1]:g}] (default {rm.A0_MIN:g})",
    )
    p.add_argument(
        "--a0-max",
        metavar="Y",
        dest="a0_max",
        type=float_in(*A0_RANGE),
        default=rm.A0_MAX,
        help=f"largest a0, in ({A0_RANGE[0]:g}, {A0_RANGE[1]:g}] (default {rm.A0_MAX:g})",
    )
    p.add_argument(
        "--t-max",
        metavar="T",
        dest="t_max",
        type=float_in(*T_MAX_RANGE),
        default=rm.T_MAX,
        help=f"last time in k t / a_cr^2, in ({T_MAX_RANGE[0]:g}, "
        f"{T_MAX_RANGE[1]:g}] (default {rm.T_MAX:g})",
    )
    p.add_argument("--no-fem", action="store_true", help="no FE spot-checks")
    p.add_argument(
        "--refine",
        metavar="N",
        type=int_in(*REFINE_RANGE),
        default=0,
        help=f"bisection rounds per threshold, {REFINE_RANGE[0]}..{REFINE_RANGE[1]} "
        "(default 0: brackets between map points)",
    )
    add_executor_arguments(p)
    return p


def _check(args) -> None:
    """Cross-option checks argparse cannot do (one line, exit 2, before any run)."""

    if not args.a0_min < args.a0_max:
        raise SceneError(f"--a0-min ({args.a0_min:g}) must be below --a0-max ({args.a0_max:g})")
    if args.dask_local is not None and args.dask_local < 1:
        raise SceneError(f"--dask-local must be >= 1, got {args.dask_local}")


def _print_summary(study, paths) -> None:

    print(f"map: {study.summary}; wall time {study.wall_s:.1f} s")
    for name, where, notes in threshold_rows(study):
        print(f"  {name}: {where}" + ("" if notes == "-" else f" ({notes})"))
    for c in study.fem:
        k = c["check"]
        verdict = (
            f"FE failed: {c['error']}"
            if k is None
            else ("agrees" if k["agree"] else "DISAGREES")
            + f" with the BIE to t = {k['t_end']:.3g}"
        )
        print(f"  FE spot-check a0 = {c['a0']:.4g}: {verdict}")
    print(f"written: {', '.join(str(p) for p in paths.values())}")


def run(args) -> int:

    _check(args)
    executor = executor_from_args(args)
    out = Path(args.out)
    a0s = rm.default_a0s(args.points, args.a0_min, args.a0_max)
    print(
        f"map: {len(a0s)} a0 in [{a0s[0]:g}, {a0s[-1]:g}], t <= {args.t_max:g}, "
        f"{executor.describe()} -> {out}",
        file=sys.stderr,
    )

    def progress(done, total, msg):
        print(f"  [{done}/{total}] {msg}", file=sys.stderr)

    with executor:
        study = rm.run_map(
            a0s,
            out / "store",
            executor,
            t_max=args.t_max,
            fem=not args.no_fem,
            refine=args.refine,
            progress=progress,
        )
    study.settings["executor"] = executor.describe()
    paths = rm.write_map(study, out)
    _print_summary(study, paths)
    failed = [p for p in study.points + study.refined if p["result"] is None]
    failed += [c for c in study.fem if c["result"] is None]
    for p in failed:
        print(f"  failed: a0 = {p['a0']:.4g}: {p['error']}", file=sys.stderr)
    if failed:
        return 3
    return 0 if all(c["check"]["agree"] for c in study.fem) else 1
