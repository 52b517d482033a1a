"""``crosscheck bie``: run the integral-equation solver for one ``a0`` and summarise.

    crosscheck bie --a0 5 --t-end 3 [--method fast|paper] [--dt X] [--rings N] [--json FILE]
                   [--threads N] [--vtk DIR [--revolve N]]

Writes ``Result.to_json()`` (with ``T_center``: the temperature at r = 0 is always
requested) and prints a short human summary: a(t) and b(t) at a few times, T(0, t), the
events with the region after each, the run time, steps and rings.  Invalid values exit
with status 2 and one line naming the option, before the solver runs: ``--a0`` has the
range of the scenes and of ``crosscheck fem``, and a ``--json`` path that cannot be
written (a directory, a file on the way, a folder without write permission) is rejected.

``--vtk DIR`` (fast scheme) also writes the surface fields p, T, u_z and the gap over
``r in [0, 1.5 a0]`` at five times from 0 to t_end as ``DIR/surface.pvd``
(:mod:`bie_solver.vtk`), in the units of the ``crosscheck fem --vtk`` files of the same
``--a0`` (seconds and metres of its steel-like material; both time units in the field
data); ``--revolve N`` adds ``DIR/surface_revolved.pvd``, the fields on the disk, in N
angular segments (docs/fields.md).
"""

from __future__ import annotations

import numpy as np

import bie_solver
from bie_solver.fields import solve_with_fields
from bie_solver.threads import max_threads
from comparison.errors import SceneError
from comparison.io import check_output_dir, check_output_file, write_json
from comparison.revolve import SEGMENTS_RANGE
from comparison.scenes import A0_RANGE
from comparison.vtk_outputs import check_revolve, field_times, si_scales, write_bie

from .argtypes import add_threads_option, float_in, int_in, positive_float

_a0 = float_in(*A0_RANGE)
_rings = int_in(2)
_segments = int_in(*SEGMENTS_RANGE)


def add_parser(sub):
    p = sub.add_parser(
        "bie",
        help="run the integral-equation solver for one a0",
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
        "--method", choices=sorted(bie_solver.METHODS), default="fast", help="scheme (default fast)"
    )
    p.add_argument(
        "--dt", type=positive_float, default=None, help="time step (> 0; default: the scheme's own)"
    )
    p.add_argument(
        "--rings",
        type=_rings,
        default=None,
        help="number of rings (>= 2; default: the scheme's own)",
    )
    p.add_argument(
        "--json",
        dest="json_file",
        default=None,
        metavar="FILE",
        help="write the result as JSON to FILE",
    )
    add_threads_option(p, max_threads())
    p.add_argument(
        "--vtk",
        dest="vtk_dir",
        default=None,
        metavar="DIR",
        help="also write the surface fields (p, T, u_z, gap) as a .pvd/.vtu series to DIR "
        "(method fast; SI units of crosscheck fem --a0)",
    )
    p.add_argument(
        "--revolve",
        type=_segments,
        default=None,
        metavar="N",
        help=f"with --vtk: also write the fields revolved onto the disk, N angular segments "
        f"in [{SEGMENTS_RANGE[0]}, {SEGMENTS_RANGE[1]}]",
    )
    return p


def _summary(res, args) -> str:
    t, a, b = res.t, res.a, res.b
    st = res.stats
    lines = [
        f"bie:{res.method}  a0 = {res.a0:g}  t_end = {t[-1]:g} (time unit k t / a_cr^2, "
        f"length a_cr)"
    ]
    lines.append("      t        a(t)      b(t)    T(0,t)/T0")
    tc = res.temperature.get(0.0)
    for tq in np.linspace(0.0, t[-1], 5):
        i = int(np.argmin(np.abs(t - tq)))
        tv = f"{tc[i]:10.5f}" if tc is not None else "       n/a"
        lines.append(f"  {t[i]:7.3f}  {a[i]:9.5f}  {b[i]:8.5f}  {tv}")
    if np.any(b > 0):
        on = t[b > 0]
        lines.append(
            f"  centre open (b > 0) for t in [{on[0]:.3g}, {on[-1]:.3g}], max b = {b.max():.4g}"
        )
    for te, kind, r in st.get("events", []):
        i = int(np.argmin(np.abs(t - te)))
        region = " U ".join(
            f"[{lo:.4g}, {hi:.4g}]" for lo, hi in res.regions[min(i + 1, t.size - 1)]
        )
        lines.append(f"  event t = {te:.4f}: {kind} at r = {r:.4g} -> {region}")
    for te, m in st.get("ring_increases", []):
        lines.append(f"  basis enlarged to {m} functions at t = {te:.4f} (region not resolved)")
    lines.append(
        f"  run time {st.get('wall_s', float('nan')):.2f} s, steps {st.get('steps')}, "
        f"rings {st.get('rings')}"
    )
    if args.json_file:
        lines.append(f"  wrote {args.json_file}")
    return "\n".join(lines)


def run(args) -> int:
    path = None if args.json_file is None else check_output_file(args.json_file, "--json")
    vtk_dir = None if args.vtk_dir is None else check_output_dir(args.vtk_dir, "--vtk")
    check_revolve(vtk_dir, args.revolve)
    if vtk_dir is not None and args.method != "fast":
        raise SceneError(f"--vtk needs --method fast (the surface fields), got {args.method!r}")
    kw = dict(
        a0=args.a0,
        t_end=args.t_end,
        dt=args.dt,
        rings=args.rings,
        temperature_radii=(0.0,),
        threads=args.threads,
    )
    written = []
    if vtk_dir is None:
        res = bie_solver.solve(method=args.method, **kw)
    else:
        res, fields = solve_with_fields(times=field_times(args.t_end), **kw)
        written = write_bie(fields, vtk_dir, si_scales(args.a0), args.revolve or 0)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json(path, res.to_json())
    print(_summary(res, args))
    for pvd in written:
        print(f"  wrote {pvd}")
    return 0
