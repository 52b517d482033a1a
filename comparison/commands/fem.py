"""``crosscheck fem``: run the finite-element reference for one ``a0`` and summarise.

    crosscheck fem --a0 5 --t-end 3 [--level L] [--dt X] [--scheme S] [--json FILE]
                   [--vtk DIR] [--threads N] [--revolve N]

``--a0`` picks the documented steel-like material of ``comparison.mapping`` (``STEEL``,
V = 0.1 m/s, R = 1 m) and the load giving that a0.  ``--t-end`` and ``--dt`` are in
k t / a_cr^2.  The run goes through :func:`comparison.adapters.run_fem`; the JSON holds the
dimensionless series ("t", "a", "b", "delta0", "T_center", "regions" per level as
``[[r_in, r_out], ...]`` in a_cr, "events" as ``[t, kind, r]``, pressures at t = 0.5, 1,
2 when inside the run), computed by ``comparison.mapping.fem_to_dimensionless`` (scales
recomputed independently of fem_reference), the physical ones under "physical" (SI), the
SI inputs and the stats.  ``--vtk DIR`` also keeps the fields at five times and writes
them with ``res.write_vtk`` (times in s there; the files state both units); with
``--revolve N`` also the section revolved into the 3-D solid in N angular segments,
``DIR/fields_revolved.pvd`` (docs/fields.md).  Invalid
values, and ``--json``/``--vtk`` paths that cannot be written, exit with status 2 and one
line naming the option before the solver runs.
"""

from __future__ import annotations

import numpy as np

from comparison.adapters import FemRun, run_fem
from comparison.io import check_output_dir, check_output_file, jsonable, write_json
from comparison.revolve import SEGMENTS_RANGE
from comparison.scenes import A0_RANGE
from comparison.vtk_outputs import check_revolve, field_times, write_fem
from fem_reference.heat import DEFAULT_SCHEME, TIME_SCHEMES
from fem_reference.inputs import SCHEME_DT_LEVEL2
from fem_reference.threads import max_threads

from .argtypes import add_threads_option, float_in, int_in, positive_float

PRESSURE_TIMES = (0.5, 1.0, 2.0)

_a0 = float_in(*A0_RANGE)
_level = int_in(0, 6)
_segments = int_in(*SEGMENTS_RANGE)


def add_parser(sub):
    p = sub.add_parser(
        "fem",
        help="run the finite-element reference for one a0",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument(
        "--a0",
        type=_a0,
        default=5.0,
        help=f"Hertz radius a(0)/a_cr, in ({A0_RANGE[0]:g}, {A0_RANGE[1]:g}] (default 5)",
    )
    p.add_argument(
        "--t-end",
        dest="t_end",
        type=positive_float,
        default=3.0,
        help="final time in k t / a_cr^2 (> 0; default 3)",
    )
    p.add_argument(
        "--level",
        type=_level,
        default=2,
        help="mesh level 0..6, each halves every element (default 2)",
    )
    p.add_argument(
        "--dt",
        type=positive_float,
        default=None,
        help="time step in k t / a_cr^2 (> 0; default at level 2 "
        + ", ".join(f"{v:g} for {k}" for k, v in SCHEME_DT_LEVEL2.items())
        + ", halved per level)",
    )
    p.add_argument(
        "--scheme",
        choices=sorted(TIME_SCHEMES),
        default=DEFAULT_SCHEME,
        help=f"heat time integrator (default {DEFAULT_SCHEME}; "
        "docs/fem-mesh.md, 'Time scheme and default step')",
    )
    p.add_argument(
        "--json",
        dest="json_file",
        default=None,
        metavar="FILE",
        help="write the series as JSON to FILE",
    )
    p.add_argument(
        "--vtk",
        dest="vtk_dir",
        default=None,
        metavar="DIR",
        help="also write the fields (T, u, stresses) as a .pvd/.vtu series to DIR",
    )
    add_threads_option(p, max_threads())
    p.add_argument(
        "--revolve",
        type=_segments,
        default=None,
        metavar="N",
        help=f"with --vtk: also write the section revolved into 3-D, N angular segments "
        f"in [{SEGMENTS_RANGE[0]}, {SEGMENTS_RANGE[1]}]",
    )
    return p


def _series(x) -> list[float]:
    return [float(v) for v in np.asarray(x, float)]


def to_json(run: FemRun, a0: float) -> dict:
    """JSON document: dimensionless series (docs/index.md, "Results") plus the physical ones.

    Parameters
    ----------
    run : FemRun
        From :func:`comparison.adapters.run_fem`.
    a0 : float
        The asked a(0)/a_cr.
    """
    d, res = run.data, run.result
    return {
        "solver": "fem",
        "a0": float(a0),
        "time_unit": "k t / a_cr^2",
        "length_unit": "a_cr",
        "t": _series(d["t"]),
        "a": _series(d["a"]),
        "b": _series(d["b"]),
        "delta0": _series(d["delta0"]),
        "T_center": _series(d["T_center"]) if d["T_center"] is not None else None,
        "regions": [[[lo, hi] for lo, hi in reg] for reg in d.get("regions", [])],
        "events": [[t, kind, r] for t, kind, r in d.get("events", [])],
        "pressure": {
            f"{t:g}": {"r": _series(r), "p": _series(p)} for t, (r, p) in d["pressure"].items()
        },
        "pressure_unit": "P / a_cr^2",
        "temperature_unit": "T0",
        "scales": {k: float(v) for k, v in d["scales"].items()},
        "parameters_si": {k: float(v) for k, v in run.si.items()},
        "physical": {
            "t_s": _series(res.t),
            "a_m": _series(res.a),
            "b_m": _series(res.b),
            "approach_m": _series(res.approach),
            "T_center_K": _series(res.temperature[0.0]) if 0.0 in res.temperature else None,
            "pressure_Pa": {
                f"{t:g}": {"r_m": _series(r), "p_Pa": _series(p)}
                for t, (r, p) in res.pressure.items()
            },
            "regions_m": [
                [[float(lo), float(hi)] for lo, hi in reg] for reg in getattr(res, "regions", [])
            ],
            "events_s_m": [
                [float(t), kind, float(r)] for t, kind, r in res.stats.get("events", [])
            ],
        },
        "stats": jsonable(d["stats"]),
    }


def _summary(doc: dict, args) -> str:
    t, a, b, T = (np.asarray(doc[k], float) for k in ("t", "a", "b", "T_center"))
    lines = [
        (
            f"fem: a0 = {args.a0:g}  level {args.level}  {args.scheme}  t_end = {t[-1]:g} "
            "(time unit k t / a_cr^2, length a_cr)"
        ),
        "      t        a(t)      b(t)    T(0,t)/T0",
    ]
    for tq in np.linspace(0.0, t[-1], 5):
        i = int(np.argmin(np.abs(t - tq)))
        lines.append(f"  {t[i]:7.3f}  {a[i]:9.5f}  {b[i]:8.5f}  {T[i]:10.5f}")
    for te, kind, r in doc["events"]:
        lines.append(f"  event t = {te:.4f}: {kind} at r = {r:.4g}")
    st = doc["stats"]
    lines.append(
        f"  run time {st['wall_s']:.2f} s, steps {st['steps']}, unknowns "
        f"{st['unknowns']}, contact nodes {st['contact_nodes']}, factorisations "
        f"{st['factorisations']}"
    )
    return "\n".join(lines)


def run(args) -> int:
    json_path = None if args.json_file is None else check_output_file(args.json_file, "--json")
    vtk_dir = None if args.vtk_dir is None else check_output_dir(args.vtk_dir, "--vtk")
    check_revolve(vtk_dir, args.revolve)
    fem = run_fem(
        args.t_end,
        a0=args.a0,
        level=args.level,
        dt=args.dt,
        scheme=args.scheme,
        temperature_radii=[0.0],
        pressure_times=[t for t in PRESSURE_TIMES if t <= args.t_end],
        fields_at=field_times(args.t_end) if vtk_dir else [],
        threads=args.threads,
    )
    doc = to_json(fem, args.a0)
    if json_path is not None:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        write_json(json_path, doc)
    written = [] if vtk_dir is None else write_fem(fem.result, vtk_dir, args.revolve or 0)
    print(_summary(doc, args))
    for what, where in (("wrote", json_path), ("wrote VTK series to", vtk_dir)):
        if where is not None:
            print(f"  {what} {where}")
    for pvd in written[1:]:
        print(f"  wrote {pvd}")
    return 0
