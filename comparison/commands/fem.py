"""``crosscheck fem``: run the finite-element reference for one ``a0`` and summarise.

    crosscheck fem --a0 5 --t-end 3 [--level L] [--dt X] --json FILE [--vtk DIR]

``--a0`` picks the documented steel-like material of ``comparison.mapping`` (``STEEL``,
V = 0.1 m/s, R = 1 m) and the load giving that a0.  ``--t-end`` and ``--dt`` are in
k t / a_cr^2.  The JSON holds the dimensionless series ("t", "a", "b", "delta0",
"T_center", pressures at t = 0.5, 1, 2 when inside the run) computed by
``comparison.mapping.fem_to_dimensionless`` (scales recomputed independently of
fem_reference), the physical ones under "physical" (SI), the SI inputs and the stats.
``--vtk DIR`` also keeps the fields at five times and writes them with ``res.write_vtk``.
Invalid values exit with status 2 and one line naming the option.
"""
from __future__ import annotations

import json
from pathlib import Path

from ..scenes import A0_RANGE
from .argtypes import float_in, int_in, positive_float

PRESSURE_TIMES = (0.5, 1.0, 2.0)


_a0 = float_in(*A0_RANGE)
_level = int_in(0, 6)


def add_parser(sub):
    p = sub.add_parser("fem", help="run the finite-element reference for one a0",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--a0", type=_a0, default=5.0,
                   help="Hertz radius a(0)/a_cr, in (0.05, 100] (default 5)")
    p.add_argument("--t-end", dest="t_end", type=positive_float, default=3.0,
                   help="final time in k t / a_cr^2 (> 0; default 3)")
    p.add_argument("--level", type=_level, default=2,
                   help="mesh level 0..6, each halves every element (default 2)")
    p.add_argument("--dt", type=positive_float, default=None,
                   help="time step in k t / a_cr^2 (> 0; default 0.02 at level 2, halved per level)")
    p.add_argument("--json", dest="json_file", default=None, metavar="FILE",
                   help="write the series as JSON to FILE")
    p.add_argument("--vtk", dest="vtk_dir", default=None, metavar="DIR",
                   help="also write the fields (T, u, stresses) as a .pvd/.vtu series to DIR")
    return p


def _series(x):
    import numpy as np
    return [float(v) for v in np.asarray(x, float)]


def to_json(res, prm_kwargs: dict, a0: float) -> dict:
    """JSON document: dimensionless series (docs/index.md, "Results") plus the physical ones."""
    from comparison.mapping import fem_to_dimensionless
    d = fem_to_dimensionless(res, prm_kwargs)
    stats = {k: (v.item() if hasattr(v, "item") else v) for k, v in res.stats.items()}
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
        "pressure": {f"{t:g}": {"r": _series(r), "p": _series(p)}
                     for t, (r, p) in d["pressure"].items()},
        "pressure_unit": "P / a_cr^2",
        "temperature_unit": "T0",
        "scales": {k: float(v) for k, v in d["scales"].items()},
        "parameters_si": {k: float(v) for k, v in prm_kwargs.items()},
        "physical": {
            "t_s": _series(res.t),
            "a_m": _series(res.a),
            "b_m": _series(res.b),
            "approach_m": _series(res.approach),
            "T_center_K": _series(res.temperature[0.0]) if 0.0 in res.temperature else None,
            "pressure_Pa": {f"{t:g}": {"r_m": _series(r), "p_Pa": _series(p)}
                            for t, (r, p) in res.pressure.items()},
        },
        "stats": stats,
    }


def run(args) -> int:
    import numpy as np

    import fem_reference
    from comparison.mapping import parameters_for_a0, scales

    kw = parameters_for_a0(args.a0)
    prm = fem_reference.Parameters(**kw)
    ts = scales(kw)["time_scale"]
    t_end = args.t_end * ts
    p_times = [t * ts for t in PRESSURE_TIMES if t <= args.t_end]
    f_times = list(np.linspace(0.0, t_end, 5)) if args.vtk_dir else []
    res = fem_reference.solve(prm, t_end, level=args.level,
                              dt=None if args.dt is None else args.dt * ts,
                              temperature_radii=[0.0], pressure_times=p_times,
                              fields_at=f_times)
    doc = to_json(res, kw, args.a0)
    if args.json_file:
        path = Path(args.json_file)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(doc, indent=1))
    if args.vtk_dir and hasattr(res, "write_vtk"):
        try:
            res.write_vtk(args.vtk_dir)
        except ModuleNotFoundError as exc:   # fem_reference.vtk not built yet
            print(f"crosscheck fem: VTK not written ({exc})")
    t, a, b, T = doc["t"], doc["a"], doc["b"], doc["T_center"]
    print(f"fem: a0 = {args.a0:g}  level {args.level}  t_end = {t[-1]:g} "
          f"(time unit k t / a_cr^2, length a_cr)")
    print("      t        a(t)      b(t)    T(0,t)/T0")
    for tq in np.linspace(0.0, t[-1], 5):
        i = int(np.argmin(np.abs(np.asarray(t) - tq)))
        print(f"  {t[i]:7.3f}  {a[i]:9.5f}  {b[i]:8.5f}  {T[i]:10.5f}")
    st = res.stats
    print(f"  run time {st['wall_s']:.2f} s, steps {st['steps']}, dofs {st['dofs']}, "
          f"contact nodes {st['contact_nodes']}, factorisations {st['factorisations']}")
    if args.json_file:
        print(f"  wrote {args.json_file}")
    return 0
