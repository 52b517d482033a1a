"""Run a scene: both solvers (only what the outputs need), metrics, report, results.json.

Data flow: scene -> solver calls (the FE one in SI units through :mod:`comparison.mapping`)
-> dimensionless :class:`~comparison.metrics.Series` -> metrics + verdict -> report ->
``results.json``. ``results.json`` is written last and atomically (temp file +
``os.replace``), after any stale ``results.json`` / ``report.*`` of an earlier run in the
same folder was removed: a run that fails mid-way leaves no results file at all.

What the scene does not need is not computed, and each omission is recorded in
``results["skipped"]`` as ``{"what": ..., "why": ...}``:

* no temperature evaluation (empty ``temperature_radii`` passed to the solvers);
* no pressure snapshots (empty ``pressure_times``);
* no FE run when the scene has no ``[solvers].fem``;
* no field snapshots (``fields_at``), VTK or renderings unless ``outputs.vtk``;
* no figures, report or claims (steady-radius solve) when ``outputs.report = false``.
"""
from __future__ import annotations

import math
import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from comparison.io import jsonable, write_json
from comparison.metrics import Series, compare, linear_slope
from comparison.scenes import Scene

FORMAT = "crosscheck-results/1"
UNITS = {"time": "k t / a_cr^2", "length": "a_cr", "pressure": "P / a_cr^2",
         "temperature": "T0", "approach": "Delta(0)"}
#: the paper's quoted numbers (its section 3; docs/errata.md, erratum 5 for the time unit)
PAPER = {"linear_slope_paper_unit": -0.425, "linear_slope": -0.425 * 4.0,
         "limit_radius": 1.0, "hertz_shape_limit": 0.783, "active_set_iterations": 5}
_STALE = ("results.json", "report.html", "report.md", "figures/radius.png",
          "figures/pressure.png", "figures/temperature.png", "figures/radius_error.png",
          "figures/contact_map.png",
          "figures/T_t*.png", "figures/von_mises_t*.png", "vtk/fields*.vtu", "vtk/fields*.pvd")
#: the FE package's own a0 must equal the scene's (mapping and FE derive the scales apart)
A0_CONSISTENCY = 1e-9


@dataclass
class Backends:
    """The solver entry points the runner calls (tests substitute fakes)."""

    bie: Callable | None = None
    hertz_shape: Callable | None = None
    steady_radius: Callable | None = None
    hertz_shape_steady: Callable | None = None
    fem_parameters: Callable | None = None
    fem_solve: Callable | None = None
    render: Callable | None = None

    @classmethod
    def real(cls) -> Backends:
        import importlib

        import bie_solver
        # importing the submodule bie_solver.hertz_shape rebinds the package attribute of
        # the same name to the module, so take the function from the module itself
        hs_mod = importlib.import_module("bie_solver.hertz_shape")
        b = cls(bie=bie_solver.solve, hertz_shape=hs_mod.hertz_shape,
                steady_radius=bie_solver.steady_radius,
                hertz_shape_steady=getattr(hs_mod, "steady_radius_hertz_shape", None))
        try:
            import fem_reference
            b.fem_parameters = fem_reference.Parameters
            b.fem_solve = getattr(fem_reference, "solve", None)
        except ImportError:  # pragma: no cover
            pass
        try:
            from fem_reference.render import render_views
            b.render = render_views
        except ImportError:
            b.render = None
        return b


@dataclass
class RunOutcome:
    """What :func:`run_scene` produced."""

    scene: Scene
    out_dir: Path
    results: dict[str, Any]
    exit_code: int
    files: list[Path] = field(default_factory=list)


# ------------------------------------------------------------------------------- helpers
def _progress(label: str, total: float, quiet: bool, t_scale: float = 1.0, a_scale: float = 1.0):
    """tqdm bar over simulated time; returns (callback, close).

    The callback accepts ``(step, t, a)`` (bie_solver; t and a divided by ``t_scale`` and
    ``a_scale``) and ``(step, n_steps, t=, a=)`` (fem_reference, SI ``t`` and ``a``; without
    them t is ``total * step / n_steps``).
    """
    if quiet or not sys.stderr.isatty():
        return None, lambda: None
    from tqdm import tqdm
    bar = tqdm(total=round(total, 6), desc=f"{label:>11}", unit="t", leave=True,
               bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.3f}/{total:.3f} "
                          "[{elapsed}<{remaining}{postfix}]")

    def cb(step, *args, t=None, a=None):
        if len(args) == 1:                       # (step, n_steps[, t=, a=]) from fem_reference
            n = max(int(args[0]), 1)
            bar.n = round(total * step / n if t is None else float(t) / t_scale, 6)
            extra = "" if a is None else f" a={float(a) / a_scale:.4f}"
            bar.set_postfix_str(f"step={int(step)}/{n}{extra}", refresh=False)
        else:                                    # (step, t, a, ...)
            bar.n = round(float(args[0]) / t_scale, 6)
            bar.set_postfix_str(f"step={int(step)} a={float(args[1]) / a_scale:.4f}",
                                refresh=False)
        bar.refresh()
    return cb, bar.close


def versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for dist in ("thermocontact-crosscheck", "numpy", "scipy", "matplotlib", "scikit-fem",
                 "meshio", "tqdm", "pyvista"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def _snap_keys(d: dict, wanted, scale: float = 1.0) -> dict:
    """Re-key a dict by the requested values (unit conversion leaves round-off in keys)."""
    out = {}
    for k, v in d.items():
        kk = float(k)
        best = min(wanted, key=lambda w: abs(w - kk), default=None)
        tol = 1e-9 * max(1.0, abs(kk)) + 1e-12 * scale
        out[best if best is not None and abs(best - kk) <= tol else kk] = v
    return out


# ------------------------------------------------------------------------------ the run
def plan(scene: Scene) -> tuple[dict[str, Any], list[dict[str, str]]]:
    """What to compute for ``scene``, and what is skipped (with the reason)."""
    o, s = scene.outputs, scene.solvers
    skipped = []
    if not o.temperature_radii:
        skipped.append({"what": "temperature", "why": "no [outputs].temperature_radii: "
                        "solvers called with temperature_radii=() (T not evaluated)"})
    if not o.pressure_times:
        skipped.append({"what": "pressure snapshots", "why": "no [outputs].pressure_times: "
                        "solvers called with pressure_times=() (no p(r) kept)"})
    if s.bie is None:
        skipped.append({"what": "bie", "why": "no [solvers].bie in the scene"})
    if s.fem is None:
        skipped.append({"what": "fem", "why": "no [solvers].fem in the scene: FE model not run"})
    if not s.hertz_shape:
        skipped.append({"what": "hertz_shape", "why": "[solvers].hertz_shape = false"})
    if s.fem is not None and not o.vtk:
        skipped.append({"what": "fields/vtk", "why": "[outputs].vtk = false: no field "
                        "snapshots (fields_at=()), no VTK, no renderings"})
    if not o.report:
        skipped.append({"what": "report", "why": "[outputs].report = false: no figures, "
                        "no report, no claims (steady-radius solve)"})
    if not o.radius:
        skipped.append({"what": "radius metrics", "why": "[outputs].radius = false"})
    if s.bie is None or s.fem is None:
        skipped.append({"what": "comparison", "why": "only one of bie/fem runs: no metrics"})
    vtk_times = (o.vtk_times or (scene.t_end,)) if o.vtk else ()
    return {"pressure_times": o.pressure_times, "temperature_radii": o.temperature_radii,
            "fields_at": vtk_times, "figures": o.report}, skipped


def _run_bie(scene, be, p, quiet, calls):
    st = scene.solvers.bie
    kw = {"a0": scene.physics.a0, "t_end": scene.t_end, "method": st.method, "dt": st.dt,
          "rings": st.rings, "pressure_times": p["pressure_times"],
          "temperature_radii": p["temperature_radii"]}
    calls["bie"] = dict(kw)
    cb, close = _progress(f"bie:{st.method}", scene.t_end, quiet)
    try:
        res = be.bie(progress=cb, **kw)
    finally:
        close()
    s = Series.from_result("bie", res)
    s.temperature = _snap_keys(s.temperature, p["temperature_radii"])
    s.pressure = _snap_keys(s.pressure, p["pressure_times"])
    return s


def _run_fem(scene, be, p, quiet, calls, out_dir, skipped):
    from comparison import mapping
    st = scene.solvers.fem
    si = scene.physics.si or mapping.parameters_for_a0(scene.physics.a0)
    prm = be.fem_parameters(**si)
    sc = mapping.scales(si)
    ts, acr = sc["time_scale"], sc["a_cr"]
    kw = {"t_end": scene.t_end * ts, "level": st.level,
          "dt": None if st.dt is None else st.dt * ts,
          "pressure_times": [t * ts for t in p["pressure_times"]],
          "temperature_radii": [r * acr for r in p["temperature_radii"]],
          "fields_at": [t * ts for t in p["fields_at"]]}
    calls["fem"] = dict(kw, parameters=si)
    cb, close = _progress(f"fem:L{st.level}", scene.t_end, quiet, t_scale=ts, a_scale=acr)
    try:
        res = be.fem_solve(prm, progress=cb, **kw)
    finally:
        close()
    d = mapping.fem_to_dimensionless(res, prm)
    d["stats"] = dict(getattr(res, "stats", None) or {})
    if "events" in d:   # the series is dimensionless throughout; SI events would mislead
        d["stats"]["events"] = d["events"]
    s = Series.from_result("fem", d)
    s.temperature = _snap_keys(s.temperature, p["temperature_radii"])
    s.pressure = _snap_keys(s.pressure, p["pressure_times"])
    params = {"si": si, "scales": sc,
              "fem_scales": {k: float(getattr(prm, k)) for k in
                             ("hertz_radius", "hertz_approach", "a_cr", "T0", "a0", "time_scale")
                             if hasattr(prm, k)}}
    files = []
    if p["fields_at"]:
        vtk_dir = out_dir / "vtk"
        res.write_vtk(vtk_dir)
        files.append(vtk_dir)
        if be.render is None or not p["figures"]:
            skipped.append({"what": "renderings", "why": "fem_reference.render unavailable"
                            if be.render is None else "[outputs].report = false"})
        else:
            try:
                # near the contact: a few contact radii or diffusion lengths, whichever is larger
                t_last = max(p["fields_at"])
                a_last = float(np.interp(t_last, s.t, s.a))
                window = 3.0 * max(a_last, math.sqrt(t_last)) * acr
                pngs = be.render(res, t_last * ts, out_dir / "figures", window=window)
                files.extend(Path(x) for x in pngs)
            except Exception as exc:  # noqa: BLE001 - a missing picture is reported, not fatal
                skipped.append({"what": "renderings",
                                "why": f"rendering failed: {type(exc).__name__}: {exc}"})
    return s, params, files


def claims(scene: Scene, series: dict[str, Series], be: Backends) -> list[dict[str, Any]]:
    """The paper's quoted claims beside our measured numbers (time unit k t/a_cr^2)."""
    a0 = scene.physics.a0
    a_inf = float(be.steady_radius(a0)) if be.steady_radius else None
    rows = []

    def row(claim, paper, measured, source, note=""):
        rows.append({"claim": claim, "paper": paper, "measured": measured, "source": source,
                     "note": note})
    for lab in ("bie", "fem", "hertz_shape"):
        if lab in series:
            s = series[lab]
            fit = linear_slope(s.t, s.a, a_inf if lab != "hertz_shape" else None)
            row("linear law slope da/dt", PAPER["linear_slope"],
                None if fit is None else fit["slope"], lab,
                "paper: a0 - 0.425 t in 4kt/a_cr^2 (erratum 5); fit over the first half of "
                "the drop" + ("" if fit is None else f", t <= {fit['t_window']:.3g}"))
    if a_inf is not None:
        row("limit radius (t -> inf)", PAPER["limit_radius"], a_inf, "bie_solver.steady_radius",
            "paper: tends to a_cr; finite-a0 steady radius")
    for lab in ("bie", "fem"):
        if lab in series:
            row(f"radius at t_end = {scene.t_end:g}", PAPER["limit_radius"],
                float(series[lab].a[-1]), lab,
                "paper: settles near a_cr" + ("" if a_inf is None else
                                              f"; steady radius for this a0: {a_inf:.4g}"))
    if "hertz_shape" in series:
        if be.hertz_shape_steady is not None:
            row("Hertz-shape steady radius", PAPER["hertz_shape_limit"],
                float(be.hertz_shape_steady(a0)), "hertz_shape",
                "the model's t -> inf root for this a0; paper: -> 0.783 as a0 -> inf "
                "(its '22% error' against a_cr)")
        row(f"Hertz-shape radius at t_end = {scene.t_end:g}", PAPER["hertz_shape_limit"],
            float(series["hertz_shape"].a[-1]), "hertz_shape",
            "still shrinking unless t_end is long")
    if "bie" in series:
        st = series["bie"].stats
        it = st.get("iterations", st.get("radius_iterations"))
        mx = st.get("iterations_max", st.get("radius_iterations_max"))
        steps = st.get("steps")
        mean = (it / steps) if isinstance(it, (int, float)) and steps else None
        row("active-set iterations per step (max)", PAPER["active_set_iterations"], mx, "bie",
            "paper: five suffice for < 1% in a" + ("" if mean is None else f"; mean {mean:.2f}"))
    if "fem" in series:
        st = series["fem"].stats
        its, steps = st.get("iterations", st.get("active_set_iterations")), st.get("steps")
        row("active-set iterations per step (FE, mean)", PAPER["active_set_iterations"],
            its / steps if isinstance(its, (int, float)) and steps else None, "fem",
            f"{its} iterations in {steps} steps")
    return rows


def run_scene(scene: Scene, out_dir: str | os.PathLike, *, quiet: bool = False,
              backends: Backends | None = None) -> RunOutcome:
    """Run ``scene`` into ``out_dir``; see the module notes for what is (not) computed.

    Returns
    -------
    RunOutcome
        ``exit_code`` 1 when a tolerance is missed, else 0.
    """
    t_start = time.perf_counter()
    be = backends or Backends.real()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    for pattern in _STALE:   # an old complete-looking result must not survive a crash
        for old in out_dir.glob(pattern):
            old.unlink(missing_ok=True)
    p, skipped = plan(scene)
    calls: dict[str, Any] = {}
    series: dict[str, Series] = {}
    params: dict[str, Any] = {}
    files: list[Path] = []
    if scene.solvers.bie is not None:
        series["bie"] = _run_bie(scene, be, p, quiet, calls)
    if scene.solvers.hertz_shape:
        calls["hertz_shape"] = {"a0": scene.physics.a0, "t_end": scene.t_end}
        series["hertz_shape"] = Series.from_result(
            "hertz_shape", be.hertz_shape(scene.physics.a0, scene.t_end))
    if scene.solvers.fem is not None:
        series["fem"], params, fem_files = _run_fem(scene, be, p, quiet, calls, out_dir, skipped)
        files += fem_files
    if "bie" in series and "fem" in series:
        cmp = compare(series["bie"], series["fem"], dict(scene.tolerances.values),
                      pressure_times=p["pressure_times"], want_radius=scene.outputs.radius)
        metrics, verdict = cmp["metrics"], cmp["verdict"]
    else:
        metrics, verdict = {}, {"checks": {}, "overall": "no comparison", "failed": []}
    a0_fem = params.get("fem_scales", {}).get("a0")
    if a0_fem is not None:
        rel = abs(a0_fem / scene.physics.a0 - 1.0)
        ok = rel <= A0_CONSISTENCY
        verdict["checks"]["a0_consistency"] = {"value": rel, "tolerance": A0_CONSISTENCY,
                                               "pass": ok, "excess": 0.0 if ok else rel / A0_CONSISTENCY - 1}
        if not ok:
            verdict["failed"].append("a0_consistency")
            verdict["overall"] = "fail"
    results: dict[str, Any] = {
        "format": FORMAT, "complete": True,
        "scene": {**scene.to_dict(), "text": scene.text},
        "units": UNITS,
        "parameters": {"a0": scene.physics.a0, "t_end": scene.t_end, **params},
        "plan": {k: list(v) if isinstance(v, tuple) else v for k, v in p.items()},
        "calls": calls, "skipped": skipped,
        "series": {k: s.to_json() for k, s in series.items()},
        "stats": {k: jsonable(s.stats) for k, s in series.items()},
        "metrics": metrics, "tolerances": dict(scene.tolerances.values), "verdict": verdict,
        "claims": claims(scene, series, be) if scene.outputs.report else [],
        "versions": versions(),
    }
    if scene.outputs.report:
        from comparison.report import write_report
        results["timing"] = {"solvers_wall_s": time.perf_counter() - t_start}
        files += write_report(results, out_dir, extra_images=[f for f in files
                                                              if str(f).endswith(".png")])
    results["files"] = sorted({str(Path(f).relative_to(out_dir)) for f in files})
    results["timing"] = {**results.get("timing", {}),
                         "total_wall_s": time.perf_counter() - t_start}
    write_json(out_dir / "results.json", results)
    code = 1 if verdict["overall"] == "fail" else 0
    return RunOutcome(scene, out_dir, results, code, files)
