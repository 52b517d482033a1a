"""Reference benchmark tables of the BIE fast scheme (``benchmarks/tables/``).

For each ``a0`` in {2, 5, 10, 15, 20} the study runs ``bie_solver.solve(a0, t_end,
method="fast", ...)`` on two ladders through the base resolution ``(DT_BASE, M1)``:

* **time step**: ``dt = 0.0125, 0.025, 0.05, 0.1`` at the default basis ``M1``
  (``rings``: the number of Legendre functions of a disk, ``2 M`` Chebyshev functions per
  annulus; ``bie_solver.fast.default_rings``).  The finest three make the Richardson
  triple; the coarsest gives the apparent order one level further out;
* **basis**: ``rings = M1, 1.4 M1, 2 M1`` (:func:`rings_ladder`) at ``dt = 0.05``;
* **far grid**: one run at ``dt = 0.05, M1`` with ``xi_far = 640`` (twice the default end
  of the current-interval xi grid), whose difference is added to the band unextrapolated;
* **cross run**: the finest dt with the finest rings.  The basis error depends on the step
  (the history grid ends at ``6.5 / sqrt(dt)``), so the basis correction up to the finest
  rings is taken at the finest dt, and its difference from the same correction at
  ``dt = 0.05`` is added to the band.

At every table time each quantity gets Celik's three-grid GCI (``comparison.gci``) on
each ladder.  The table value is ``phi_dt_ext + [phi(dt1, M3) - phi(dt1, M1)] +
[phi_M_ext - phi(0.05, M3)]``; its band is ``GCI_dt + GCI_M + |xi difference| + |cross
difference|`` plus the rounding of the printed value.  The dt ladder counts as asymptotic
only where the apparent order of the coarser triple agrees with the finest triple's within
:data:`ORDER_AGREEMENT` (where the error changes sign between levels the order means
nothing and the GCI is far too small).  Such a ladder, and one whose apparent order is not
in the plausible range (dt: 0.5-4, basis: 0.5-30) or whose behaviour is not monotone,
falls back to the finest value with the band ``3 max(|eps21|, |eps32| / r^p_f) / (r^p_f -
1)`` (Roache's safety factor 3, formal order ``p_f`` = 2 in dt, 4 in 1/M).  Quantities are
not smooth across topology events, so table times are at least :data:`EVENT_MARGIN` away
from every event of every run and have the same topology in every run.

    python benchmarks/make_tables.py [--a0 2 5 ...] [--jobs 2] [--cache DIR] [--out DIR]
                                     [--runs-only | --from-cache]

Runs are cached as JSON under ``--cache`` (default ``bench-out/tables-cache``, gitignored)
so the tables can be rebuilt without rerunning; the script prints the convergence evidence
(orders, GCI, asymptotic ratios, bands) and writes ``a0-<a0>.csv``,
``regions-a0-<a0>.csv``, ``events-a0-<a0>.csv`` and ``convergence-a0-<a0>.csv``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

import bie_solver
from bie_solver.fast import default_rings
from bie_solver.regions import topology
from comparison import gci
from comparison import reference_tables as rt

ROOT = Path(__file__).resolve().parent.parent

#: a0 -> t_end [a_cr^2/k] (long enough to see every topology of the scene)
T_END = {2.0: 3.0, 5.0: 4.0, 10.0: 6.0, 15.0: 10.0, 20.0: 8.4}
#: the time-step ladder, finest first; the Richardson triple is the finest three that ran,
#: the coarsest level checks the observed order one level further out
DTS = (0.0125, 0.025, 0.05, 0.1)
#: step of the basis ladder and of the far-grid check (a level of the dt ladder)
DT_BASE = 0.05
RING_FACTORS = (1.0, 1.4, 2.0)
XI_FAR_CHECK = 640.0
#: table times are multiples of this (a level of every dt of the ladder)
T_GRID = 0.2
#: minimum distance of a table time from any event [a_cr^2/k]
EVENT_MARGIN = 0.2
N_TIMES = 12
#: largest difference of the apparent dt orders of the finest and the coarser triple for
#: which the dt ladder counts as asymptotic (the error changing sign between the levels
#: makes either order meaningless)
ORDER_AGREEMENT = 0.5


#: basis ladders other than ``M1, 1.4 M1, 2 M1``.  The shipped a0 = 20 tables were built with
#: 20, 24, 28 because, before commit b51a0ec (the far grid of a separated region), the run at
#: dt = 0.05 cycled at the ring separation (t = 6.35) with 32, 34, 36 and 40 functions; with
#: that commit 32 and 40 functions run clean to t = 15 (measured), so the standard ladder
#: 20, 28, 40 is possible on the next rebuild of the tables
RINGS_OVERRIDE = {20.0: (20, 24, 28)}


def rings_ladder(a0: float) -> tuple[int, ...]:
    """``M1, 1.4 M1, 2 M1`` (at most 40) from the default basis of ``a0``, unless
    :data:`RINGS_OVERRIDE` says otherwise."""
    if a0 in RINGS_OVERRIDE:
        return RINGS_OVERRIDE[a0]
    m1 = default_rings(a0)
    return tuple(min(40, int(round(m1 * f))) for f in RING_FACTORS)


def jobs_for(a0: float) -> list[dict]:
    """The runs of one a0: the dt ladder at M1, the basis ladder at DT_BASE, the far grid,
    and the cross run (finest dt, finest basis) that measures how the basis error depends
    on the step (the history grid ends at ``6.5 / sqrt(dt)``, so it does)."""
    m = rings_ladder(a0)
    out = [dict(a0=a0, dt=dt, rings=m[0], xi_far=None) for dt in DTS]
    out += [dict(a0=a0, dt=DT_BASE, rings=mm, xi_far=None) for mm in m[1:]]
    out.append(dict(a0=a0, dt=DT_BASE, rings=m[0], xi_far=XI_FAR_CHECK))
    out.append(dict(a0=a0, dt=min(DTS), rings=m[-1], xi_far=None))
    return out


def job_name(job: dict) -> str:
    xf = "default" if job["xi_far"] is None else f"{job['xi_far']:g}"
    return f"a0-{job['a0']:g}_dt-{job['dt']:g}_M-{job['rings']}_xf-{xf}.json"


def call_of(job: dict) -> str:
    """The exact solver call of a job (printed with failures)."""
    t_end = T_END[job["a0"]]
    extra = "" if job["xi_far"] is None else f", xi_far={job['xi_far']:g}"
    return (
        f"bie_solver.solve({job['a0']:g}, {t_end:g}, method='fast', dt={job['dt']:g}, "
        f"rings={job['rings']}, pressure_times=..., temperature_radii=(0.0,){extra})"
    )


def run_job(job: dict) -> dict:
    """One run reduced to the levels at multiples of the coarsest dt (plain JSON)."""
    a0, dt, t_end = job["a0"], job["dt"], T_END[job["a0"]]
    grid = max(DTS)
    n_out = int(round(t_end / grid))
    t_out = [grid * k for k in range(n_out + 1)]
    opts = {} if job["xi_far"] is None else {"xi_far": job["xi_far"]}
    t0 = time.perf_counter()
    try:
        with threadpool_limits(1):
            res = bie_solver.solve(
                a0,
                t_end,
                method="fast",
                dt=dt,
                rings=job["rings"],
                pressure_times=t_out[1:],
                temperature_radii=(0.0,),
                **opts,
            )
    except bie_solver.SolverError as exc:
        return {**job, "ok": False, "error": str(exc), "call": call_of(job)}
    idx = [int(round(t / res.stats["dt"])) for t in t_out]
    p0 = [float(res.pressure[tp][1][0]) for tp in t_out[1:]]
    return {
        **job,
        "ok": True,
        "call": call_of(job),
        "wall_s": time.perf_counter() - t0,
        "t": [float(res.t[i]) for i in idx],
        "a": [float(res.a[i]) for i in idx],
        "b": [float(res.b[i]) for i in idx],
        "delta0": [float(res.delta0[i]) for i in idx],
        "T_center": [float(res.temperature[0.0][i]) for i in idx],
        # p(0, 0) is the Hertz value 3 / (2 pi a0^2) exactly; the snapshots start at t_out[1]
        "p_center": [3.0 / (2.0 * math.pi * a0 * a0)] + p0,
        "regions": [[list(iv) for iv in res.regions[i]] for i in idx],
        "events": [list(e) for e in res.stats["events"]],
    }


def run_all(a0s: list[float], cache: Path, jobs: int, run: bool = True) -> dict[str, dict]:
    """Run (or read from ``cache``) every job of every ``a0``: the single longest run first
    (it sets the wall time), then by ``a0`` so that the small cases finish early."""
    cache.mkdir(parents=True, exist_ok=True)
    todo, done = [], {}
    for a0 in a0s:
        for job in jobs_for(a0):
            path = cache / job_name(job)
            if path.is_file():
                done[job_name(job)] = json.loads(path.read_text())
            else:
                todo.append(job)
    # cost grows with a0, t_end, 1/dt and rings
    todo.sort(key=lambda j: (j["a0"], -T_END[j["a0"]] * j["rings"] / j["dt"] ** 1.5))
    if not run:
        return done
    longest = max(todo, key=lambda j: j["a0"] * T_END[j["a0"]] / j["dt"] ** 1.5, default=None)
    if longest is not None:
        todo.remove(longest)
        todo.insert(0, longest)
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futs = {pool.submit(run_job, j): j for j in todo}
        for fut in as_completed(futs):
            out = fut.result()
            name = job_name(futs[fut])
            (cache / name).write_text(json.dumps(out))
            done[name] = out
            state = f"{out['wall_s']:.0f} s" if out["ok"] else f"FAILED: {out['error']}"
            print(f"  run {name}: {state}", flush=True)
    return done


def source_note() -> str:
    """Commit of the solver source the runs used (and whether its tree was modified)."""
    src = Path(bie_solver.__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "-C", str(src), "rev-parse", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(src), "status", "--porcelain", "."], capture_output=True, text=True
        ).stdout.strip()
        return f"{head}{' (modified)' if dirty else ''}"
    except (subprocess.CalledProcessError, FileNotFoundError):
        marker = src / "SOURCE_COMMIT"
        return marker.read_text().strip() if marker.is_file() else "unknown"


# ------------------------------------------------------------------ convergence analysis
def fallback_band(h, phi, p_formal: float) -> dict:
    """The finest value with Roache's safety factor 3 at the formal order ``p_formal``:
    ``3 max(|eps21|, |eps32| / r32^p_f) / (r21^p_f - 1)`` (for a ladder that is not in its
    asymptotic range)."""
    r21, r32 = h[1] / h[0], h[2] / h[1]
    eps21, eps32 = phi[1] - phi[0], phi[2] - phi[1]
    band = 3.0 * max(abs(eps21), abs(eps32) / r32**p_formal) / (r21**p_formal - 1.0)
    return dict(value=float(phi[0]), band=band)


def ladder_estimate(h, phi, p_range: tuple[float, float], p_formal: float) -> dict:
    """Richardson value and band of one quantity on a three-level ladder.

    Parameters
    ----------
    h : sequence of 3 float
        Sizes, finest first (``dt`` or ``1 / rings``).
    phi : sequence of 3 float
        Values, aligned with ``h``.
    p_range : (float, float)
        Plausible apparent orders; outside them the GCI is not trusted.
    p_formal : float
        Order used by the fallback band.

    Returns
    -------
    dict
        ``value`` (extrapolated, or the finest on a fallback), ``band`` (absolute),
        ``p``, ``behaviour``, ``asym`` (Celik's asymptotic ratio), ``fallback``.
    """
    phi1, phi2, phi3 = (float(x) for x in phi)
    r21 = h[1] / h[0]
    eps21, eps32 = phi2 - phi1, phi3 - phi2
    if eps21 == 0.0 and eps32 == 0.0:
        return dict(
            value=phi1, band=0.0, p=math.nan, behaviour="unchanged", asym=math.nan, fallback=False
        )
    res = None
    if eps21 != 0.0 and eps32 != 0.0:
        res = gci.celik_gci(h, phi)
    ok = res is not None and res.behaviour == "monotone" and p_range[0] <= res.p <= p_range[1]
    if ok:
        band = gci.SAFETY_FACTOR * abs(eps21) / (r21**res.p - 1.0)
        return dict(
            value=res.phi_ext21,
            band=band,
            p=res.p,
            behaviour=res.behaviour,
            asym=res.asymptotic_ratio,
            fallback=False,
        )
    band = fallback_band(h, phi, p_formal)["band"]
    return dict(
        value=phi1,
        band=band,
        p=math.nan if res is None else res.p,
        behaviour="zero-difference" if res is None else res.behaviour,
        asym=math.nan,
        fallback=True,
    )


def estimate(dts, dt_vals, m_vals, xi_val, rings, cross_val=None) -> dict:
    """Table value and band of one quantity from its ladders (see the module docstring).

    ``dts``, ``dt_vals``: the time steps that ran (finest first, at least three) and the
    values there (rings M1); ``m_vals``: values at ``rings`` (dt = DT_BASE); ``xi_val``:
    the far-grid check at (DT_BASE, M1); ``cross_val``: the value at (finest dt, finest
    rings) or None.  A fourth dt level gives ``p_coarse``, the apparent order one level
    further out: when it differs from the finest triple's by more than
    :data:`ORDER_AGREEMENT` the dt ladder is not asymptotic there and falls back.  With
    the cross run the basis correction up to the finest rings is taken at the finest dt,
    and the difference from the one at DT_BASE joins the band."""
    e_dt = ladder_estimate(dts[:3], dt_vals[:3], (0.5, 4.0), 2.0)
    e_dt["p_coarse"] = math.nan
    if len(dts) > 3:
        e_dt["p_coarse"] = ladder_estimate(dts[1:4], dt_vals[1:4], (0.0, math.inf), 2.0)["p"]
        if not e_dt["fallback"] and not abs(e_dt["p"] - e_dt["p_coarse"]) <= ORDER_AGREEMENT:
            e_dt.update(fallback_band(dts[:3], dt_vals[:3], 2.0), fallback=True)
    e_m = ladder_estimate([1.0 / m for m in rings[::-1]], m_vals[::-1], (0.5, 30.0), 4.0)
    base = m_vals[0]
    xi = abs(xi_val - base)
    corr_m = e_m["value"] - base
    cross = 0.0
    if cross_val is not None:
        at_fine = cross_val - dt_vals[0]  # rings M1 -> finest, at the finest dt
        at_base = m_vals[-1] - base  # the same at DT_BASE
        cross = abs(at_fine - at_base)
        corr_m = at_fine + (e_m["value"] - m_vals[-1])
    return dict(
        value=e_dt["value"] + corr_m,
        band=e_dt["band"] + e_m["band"] + xi + cross,
        dt=e_dt,
        rings=e_m,
        xi=xi,
        cross=cross,
    )


# ------------------------------------------------------------------ tables
def _signature(region) -> tuple:
    """Topology of a region: (central disk?, number of intervals)."""
    return (region[0][0] == 0.0, len(region))


def choose_times(runs: list[dict], t_end: float) -> list[int]:
    """Indices (on the ``max(DTS)`` output grid) of the table times: multiples of
    ``T_GRID``, ``EVENT_MARGIN`` away from every event of every run, with one topology in
    every run; ``N_TIMES`` of them spread evenly over ``(0, t_end]``."""
    grid = max(DTS)
    events = [e[0] for r in runs for e in r["events"]]
    step = int(round(T_GRID / grid))
    allowed = []
    for k in range(step, int(round(t_end / grid)) + 1, step):
        t = k * grid
        if any(abs(t - te) < EVENT_MARGIN for te in events):
            continue
        if len({_signature(r["regions"][k]) for r in runs}) == 1:
            allowed.append(k)
    chosen: list[int] = []
    for target in np.linspace(t_end / N_TIMES, t_end, N_TIMES):
        free = [k for k in allowed if k not in chosen]
        if free:
            chosen.append(min(free, key=lambda k: abs(k * grid - target)))
    return sorted(chosen)


def _split(runs: list[dict], a0: float) -> dict:
    """The ladders of one a0: ``dt`` (runs in DTS order), ``m`` (rings order), ``xi`` (the
    far-grid run) and ``cross`` (finest dt and rings, or None when it did not run)."""
    m = rings_ladder(a0)
    key = {(r["dt"], r["rings"], r["xi_far"]): r for r in runs}
    return dict(
        dt=[key[(dt, m[0], None)] for dt in DTS if (dt, m[0], None) in key],
        m=[key[(DT_BASE, mm, None)] for mm in m],
        xi=key[(DT_BASE, m[0], XI_FAR_CHECK)],
        cross=key.get((min(DTS), m[-1], None)),
    )


def _quantity(lad: dict, rings, get) -> dict:
    if lad["dt"][0]["dt"] != min(DTS):
        lad = {**lad, "cross": None}  # the cross run pairs with the finest dt only
    return estimate(
        [r["dt"] for r in lad["dt"]],
        [get(r) for r in lad["dt"]],
        [get(r) for r in lad["m"]],
        get(lad["xi"]),
        rings,
        None if lad["cross"] is None else get(lad["cross"]),
    )


def tabulate(a0: float, runs: list[dict]) -> dict:
    """Every estimate of one a0: rows (per time and quantity), regions and events."""
    lad = _split(runs, a0)
    rings = rings_ladder(a0)
    every = lad["dt"] + lad["m"] + [lad["xi"]] + ([lad["cross"]] if lad["cross"] else [])
    ks = choose_times(every, T_END[a0])
    base = lad["m"][0]
    rows, regions = [], []
    for k in ks:
        est = {
            q: _quantity(lad, rings, lambda r, q=q, k=k: r[q][k])
            for q in ("a", "b", "delta0", "p_center", "T_center")
        }
        rows.append((base["t"][k], topology(tuple(map(tuple, base["regions"][k]))), est))
        for j in range(len(base["regions"][k])):
            edges = [
                _quantity(lad, rings, lambda r, j=j, e=e, k=k: r["regions"][k][j][e])
                for e in (0, 1)
            ]
            regions.append((base["t"][k], j, edges))
    kinds = {tuple(e[1] for e in r["events"]) for r in every}
    events = []
    if len(kinds) == 1:
        for i, kind in enumerate(next(iter(kinds))):
            t_e = _quantity(lad, rings, lambda r, i=i: r["events"][i][0])
            r_e = _quantity(lad, rings, lambda r, i=i: r["events"][i][2])
            events.append((kind, t_e, r_e))
    else:
        print(f"  a0 = {a0:g}: the runs disagree on the event sequence, no event table:")
        for r in every:
            print(
                f"    dt={r['dt']:g} M={r['rings']} xi_far={r['xi_far']}: "
                f"{[e[1] for e in r['events']]}"
            )
    return dict(rows=rows, regions=regions, events=events, ks=ks)


def _write(path: Path, header: list[str], lines: list[list[str]]) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        w.writerows(lines)


def write_tables(a0: float, tab: dict, out: Path) -> dict:
    """Write the four CSV files of one a0; returns the printed digits per quantity."""
    out.mkdir(parents=True, exist_ok=True)
    name = f"{a0:g}"
    head = [rt.TIME_COLUMN, rt.TOPOLOGY_COLUMN]
    for q in rt.QUANTITIES:
        head += [rt.COLUMNS[q], rt.BAND_COLUMNS[q]]
    lines, conv, digits = [], [], {q: [] for q in rt.QUANTITIES}
    for t, topo, est in tab["rows"]:
        line = [f"{t:.6g}", topo]
        for q in rt.QUANTITIES:
            e = est[q]
            vs, bs, _ = rt.format_value(e["value"], e["band"])
            line += [vs, bs]
            if vs != "0":
                digits[q].append(rt.significant_digits(vs))
            conv.append(
                [f"{t:.6g}", q, vs, bs]
                + [
                    f"{e['dt'][k]:.4g}" if isinstance(e["dt"][k], float) else e["dt"][k]
                    for k in ("p", "p_coarse", "behaviour", "band", "asym")
                ]
                + [
                    f"{e['rings'][k]:.4g}" if isinstance(e["rings"][k], float) else e["rings"][k]
                    for k in ("p", "behaviour", "band")
                ]
                + [f"{e['xi']:.2g}", f"{e['cross']:.2g}"]
            )
        lines.append(line)
    _write(out / f"a0-{name}.csv", head, lines)
    _write(
        out / f"convergence-a0-{name}.csv",
        [
            rt.TIME_COLUMN,
            "quantity",
            "value",
            "band",
            "p_dt",
            "p_dt_coarser",
            "behaviour_dt",
            "band_dt",
            "asymptotic_ratio_dt",
            "p_rings",
            "behaviour_rings",
            "band_rings",
            "xi_far_diff",
            "cross_diff",
        ],
        conv,
    )
    reg = []
    for t, j, (lo, hi) in tab["regions"]:
        lv, lb, _ = rt.format_value(lo["value"], lo["band"])
        hv, hb, _ = rt.format_value(hi["value"], hi["band"])
        reg.append([f"{t:.6g}", str(j), lv, lb, hv, hb])
    _write(out / f"regions-a0-{name}.csv", list(rt.REGION_COLUMNS), reg)
    ev = []
    for kind, te, re_ in tab["events"]:
        tv, tb, _ = rt.format_value(te["value"], te["band"])
        rv, rb, _ = rt.format_value(re_["value"], re_["band"])
        ev.append([kind, tv, tb, rv, rb])
    _write(
        out / f"events-a0-{name}.csv",
        ["kind", rt.TIME_COLUMN, "t_band", "r/a_cr", "r_band/a_cr"],
        ev,
    )
    return digits


def _orders(live: list[dict], ladder: str, key: str = "p") -> str:
    p = [
        e[ladder][key] for e in live if not e[ladder]["fallback"] and math.isfinite(e[ladder][key])
    ]
    return f"{np.median(p):.2f} [{min(p):.2f},{max(p):.2f}]" if p else "-"


def report(a0: float, tab: dict, digits: dict, runs: list[dict]) -> None:
    """Print the convergence evidence of one a0: per quantity the apparent orders (median
    [range]) in dt (finest triple, and the coarser triple), in 1/M, the fallbacks of each
    ladder, the relative band (median / max where |value| > 100 band), each contribution's
    share of the bands and the printed significant digits."""
    m = rings_ladder(a0)
    print(
        f"\n=== a0 = {a0:g}: t_end = {T_END[a0]:g}, dt ladder at rings = {m[0]}, "
        f"rings ladder {m} at dt = {DT_BASE}"
    )
    for r in sorted(runs, key=lambda r: (r["dt"], r["rings"])):
        ev = [(round(e[0], 4), e[1]) for e in r["events"]]
        print(
            f"  run dt={r['dt']:g} rings={r['rings']} xi_far={r['xi_far']}: "
            f"{r['wall_s']:.0f} s, events {ev}"
        )
    print(f"  table times: {[round(float(t), 4) for t, _, _ in tab['rows']]}")
    print(
        f"  {'quantity':9s} {'p_dt':>19s} {'p_dt coarser':>19s} {'p_M':>19s} {'fb dt/M':>8s}"
        f" {'rel band med/max':>17s} {'share dt/M/xi/x':>19s} {'digits':>6s}"
    )
    for q in rt.QUANTITIES:
        live = [est[q] for _, _, est in tab["rows"] if est[q]["band"] > 0]
        if not live:
            print(f"  {q:9s} exactly 0 at every table time")
            continue
        fb = f"{sum(e['dt']['fallback'] for e in live)}/{sum(e['rings']['fallback'] for e in live)}"
        rel = [e["band"] / abs(e["value"]) for e in live if abs(e["value"]) > 100 * e["band"]]
        rel_s = f"{np.median(rel):.1e}/{max(rel):.1e}" if rel else "-"
        tot = sum(e["band"] for e in live)
        share = "/".join(f"{sum(e[k]['band'] for e in live) / tot:.2f}" for k in ("dt", "rings"))
        share += "".join(f"/{sum(e[k] for e in live) / tot:.2f}" for k in ("xi", "cross"))
        dg = f"{min(digits[q])}-{max(digits[q])}" if digits[q] else "-"
        print(
            f"  {q:9s} {_orders(live, 'dt'):>19s} {_orders(live, 'dt', 'p_coarse'):>19s} "
            f"{_orders(live, 'rings'):>19s} {fb:>8s} {rel_s:>17s} {share:>19s} {dg:>6s}"
        )
    for kind, te, re_ in tab["events"]:
        tv, tb, _ = rt.format_value(te["value"], te["band"])
        rv, rb, _ = rt.format_value(re_["value"], re_["band"])
        print(
            f"  event {kind:18s} t = {tv} +- {tb} (p_dt {te['dt']['p']:.2f}, "
            f"{te['dt']['behaviour']}), r = {rv} +- {rb}"
        )


def build(a0: float, runs: list[dict], out: Path, note: str) -> None:
    """Tabulate, write and report one a0 from the runs that succeeded: failures are
    printed with their exact call, and the table needs three dt levels and the basis
    ladder and far-grid runs."""
    for r in runs:
        if not r["ok"]:
            print(f"a0 = {a0:g}: SolverError in {r['call']}: {r['error']}")
    ok = [r for r in runs if r["ok"]]
    try:
        dt_runs = _split(ok, a0)["dt"]
    except KeyError as exc:
        print(f"a0 = {a0:g}: no table, the run {exc} is missing")
        return
    if len(dt_runs) < 3:
        print(f"a0 = {a0:g}: no table, only {len(dt_runs)} dt levels ran")
        return
    tab = tabulate(a0, ok)
    digits = write_tables(a0, tab, out)
    report(a0, tab, digits, ok)
    print(f"  solver source: {note}")
    meta_path = out / "ladders.json"
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    meta[f"{a0:g}"] = {
        "t_end": T_END[a0],
        "dts": [r["dt"] for r in dt_runs],
        "rings": list(rings_ladder(a0)),
        "dt_base": DT_BASE,
        "xi_far_check": XI_FAR_CHECK,
        "event_margin": EVENT_MARGIN,
        "solver_source": note,
        "wall_s": round(sum(r["wall_s"] for r in ok), 1),
    }
    meta_path.write_text(
        json.dumps(dict(sorted(meta.items(), key=lambda kv: float(kv[0]))), indent=1) + "\n"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a0", type=float, nargs="*", default=sorted(T_END))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--cache", type=Path, default=ROOT / "bench-out" / "tables-cache")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "tables")
    ap.add_argument("--runs-only", action="store_true", help="run and cache, write nothing")
    ap.add_argument(
        "--from-cache", action="store_true", help="no new runs: tabulate the cached ones"
    )
    args = ap.parse_args(argv)
    bad = [a for a in args.a0 if a not in T_END]
    if bad:
        print(f"--a0 must be among {sorted(T_END)}, got {bad}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    runs = run_all(args.a0, args.cache, args.jobs, run=not args.from_cache)
    print(f"runs ready in {time.perf_counter() - t0:.0f} s (cache {args.cache})")
    if args.runs_only:
        return 0
    note = source_note()
    for a0 in args.a0:
        build(a0, [runs[job_name(j)] for j in jobs_for(a0) if job_name(j) in runs], args.out, note)
    return 0


if __name__ == "__main__":
    sys.exit(main())
