"""Run a scene: both solvers (only what the outputs need), metrics, report, results.json.

Data flow: scene -> solver calls (the FE one through :func:`comparison.adapters.run_fem`,
which converts to SI and back) -> dimensionless :class:`~comparison.metrics.Series` ->
metrics + verdict -> report -> ``results.json``. ``results.json`` is written last and
atomically (:func:`comparison.io.write_json`), after any stale ``results.json`` / ``report.*`` of
an earlier run in the
same folder was removed: a run that fails mid-way leaves no results file at all.

What the scene does not need is not computed, and each omission is recorded in
``results["skipped"]`` as ``{"what": ..., "why": ...}``:

* no temperature evaluation (empty ``temperature_radii`` passed to the solvers);
* no pressure snapshots (empty ``pressure_times``);
* no FE run when the scene has no ``[solvers].fem``;
* no field snapshots (``fields_at``), VTK or renderings unless ``outputs.vtk``; with it,
  each solver with fields writes its series into ``vtk/`` (the FE ``fields.pvd``, the fast
  BIE ``surface.pvd``, in the same SI units: :mod:`comparison.vtk_outputs`), and with
  ``outputs.revolve`` their revolved 3-D copies;
* no figures, report or claims (steady-radius solve) when ``outputs.report = false``.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import bie_solver
import fem_reference
from bie_solver.fields import solve_with_fields
from bie_solver.hertz_model import hertz_shape as hertz_shape_model
from bie_solver.hertz_model import steady_radius_hertz_shape
from comparison.adapters import run_fem
from comparison.claims import PAPER, claims, versions  # noqa: F401  (re-exported)
from comparison.io import jsonable, write_json
from comparison.metrics import Series, compare
from comparison.progress import FALLBACK_SIZE, progress_bar, terminal_size  # noqa: F401
from comparison.report import write_report
from comparison.scenes import Scene
from comparison.vtk_outputs import si_scales, write_bie, write_fem
from fem_reference.render import render_views

FORMAT = "crosscheck-results/1"
UNITS = {
    "time": "k t / a_cr^2",
    "length": "a_cr",
    "pressure": "P / a_cr^2",
    "temperature": "T0",
    "approach": "Delta(0)",
}
_STALE = (
    "results.json",
    "report.html",
    "report.md",
    "figures/radius.png",
    "figures/pressure.png",
    "figures/temperature.png",
    "figures/radius_error.png",
    "figures/contact_map.png",
    "figures/T_t*.png",
    "figures/von_mises_t*.png",
    "vtk/fields*.vtu",
    "vtk/fields*.pvd",
    "vtk/surface*.vtu",
    "vtk/surface*.pvd",
)
#: the FE package's own a0 must equal the scene's (mapping and FE derive the scales apart)
A0_CONSISTENCY = 1e-9


@dataclass
class Backends:
    """The solver entry points the runner calls (tests substitute fakes)."""

    bie: Callable | None = None
    bie_fields: Callable | None = None
    hertz_shape: Callable | None = None
    steady_radius: Callable | None = None
    hertz_shape_steady: Callable | None = None
    fem_parameters: Callable | None = None
    fem_solve: Callable | None = None
    render: Callable | None = None

    @classmethod
    def real(cls) -> Backends:
        return cls(
            bie=bie_solver.solve,
            bie_fields=solve_with_fields,
            hertz_shape=hertz_shape_model,
            steady_radius=bie_solver.steady_radius,
            hertz_shape_steady=steady_radius_hertz_shape,
            fem_parameters=fem_reference.Parameters,
            fem_solve=fem_reference.solve,
            render=render_views,
        )


@dataclass
class RunOutcome:
    """What :func:`run_scene` produced."""

    scene: Scene
    out_dir: Path
    results: dict[str, Any]
    exit_code: int
    files: list[Path] = field(default_factory=list)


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
        skipped.append(
            {
                "what": "temperature",
                "why": "no [outputs].temperature_radii: "
                "solvers called with temperature_radii=() (T not evaluated)",
            }
        )
    if not o.pressure_times:
        skipped.append(
            {
                "what": "pressure snapshots",
                "why": "no [outputs].pressure_times: "
                "solvers called with pressure_times=() (no p(r) kept)",
            }
        )
    if s.bie is None:
        skipped.append({"what": "bie", "why": "no [solvers].bie in the scene"})
    if s.fem is None:
        skipped.append({"what": "fem", "why": "no [solvers].fem in the scene: FE model not run"})
    if not s.hertz_shape:
        skipped.append({"what": "hertz_shape", "why": "[solvers].hertz_shape = false"})
    if s.fem is not None and not o.vtk:
        skipped.append(
            {
                "what": "fields/vtk",
                "why": "[outputs].vtk = false: no field "
                "snapshots (fields_at=()), no VTK, no renderings",
            }
        )
    if s.bie is not None and o.vtk and s.bie.method != "fast":
        skipped.append(
            {
                "what": "bie fields/vtk",
                "why": f"[solvers].bie method = {s.bie.method!r}: the surface fields come "
                "from the fast scheme only",
            }
        )
    if not o.report:
        skipped.append(
            {
                "what": "report",
                "why": "[outputs].report = false: no figures, "
                "no report, no claims (steady-radius solve)",
            }
        )
    if not o.radius:
        skipped.append({"what": "radius metrics", "why": "[outputs].radius = false"})
    if s.bie is None or s.fem is None:
        skipped.append({"what": "comparison", "why": "only one of bie/fem runs: no metrics"})
    vtk_times = (o.vtk_times or (scene.t_end,)) if o.vtk else ()
    return {
        "pressure_times": o.pressure_times,
        "temperature_radii": o.temperature_radii,
        "fields_at": vtk_times,
        "revolve": o.revolve if o.vtk else 0,
        "figures": o.report,
    }, skipped


def _run_bie(scene, be, p, quiet, calls, out_dir, skipped):
    st = scene.solvers.bie
    kw = {
        "a0": scene.physics.a0,
        "t_end": scene.t_end,
        "method": st.method,
        "dt": st.dt,
        "rings": st.rings,
        "pressure_times": p["pressure_times"],
        "temperature_radii": p["temperature_radii"],
    }
    calls["bie"] = dict(kw)
    fields = None
    with_fields = bool(p["fields_at"]) and st.method == "fast"
    if with_fields and be.bie_fields is None:
        skipped.append({"what": "bie fields/vtk", "why": "no BIE field backend"})
        with_fields = False
    cb, close = progress_bar(f"bie:{st.method}", scene.t_end, quiet)
    try:
        if with_fields:  # the same run, with the surface fields kept at the VTK times
            kw.pop("method")
            calls["bie"]["fields_at"] = list(p["fields_at"])
            res, fields = be.bie_fields(times=p["fields_at"], progress=cb, **kw)
        else:
            res = be.bie(progress=cb, **kw)
    finally:
        close()
    files = []
    if fields is not None:
        scales = si_scales(scene.physics.a0, scene.physics.si)
        files = write_bie(fields, out_dir / "vtk", scales, p["revolve"])
    s = Series.from_result("bie", res)
    s.temperature = _snap_keys(s.temperature, p["temperature_radii"])
    s.pressure = _snap_keys(s.pressure, p["pressure_times"])
    return s, files


def _run_fem(scene, be, p, quiet, calls, out_dir, skipped):
    st = scene.solvers.fem
    cb, close = progress_bar(f"fem:L{st.level}", scene.t_end, quiet)
    try:
        run = run_fem(
            scene.t_end,
            a0=None if scene.physics.si else scene.physics.a0,
            si=scene.physics.si,
            level=st.level,
            dt=st.dt,
            pressure_times=p["pressure_times"],
            temperature_radii=p["temperature_radii"],
            fields_at=p["fields_at"],
            progress=cb,
            solve=be.fem_solve,
            parameters=be.fem_parameters,
        )
    finally:
        close()
    calls["fem"] = dict(run.call, parameters=run.si)
    s = Series.from_result("fem", run.data)
    s.temperature = _snap_keys(s.temperature, p["temperature_radii"])
    s.pressure = _snap_keys(s.pressure, p["pressure_times"])
    params = {"si": run.si, "scales": run.scales, "fem_scales": run.fem_scales}
    files = []
    if p["fields_at"]:
        files = _fem_fields(run, s, p, out_dir, be, skipped)
    return s, params, files


def _fem_fields(run, s, p, out_dir, be, skipped) -> list[Path]:
    """The FE fields as VTK and, with a report, the renderings near the contact."""
    vtk_dir = out_dir / "vtk"
    write_fem(run.result, vtk_dir, p["revolve"])
    files = [vtk_dir]
    if be.render is None or not p["figures"]:
        skipped.append(
            {
                "what": "renderings",
                "why": "no renderer (Backends.render is None)"
                if be.render is None
                else "[outputs].report = false",
            }
        )
        return files
    try:
        # near the contact: three contact radii, so that the contact fills a third of the
        # picture (the diffusion length sqrt(t) made it a spot in a mostly empty field)
        t_last = max(p["fields_at"])
        a_last = float(np.interp(t_last, s.t, s.a))
        window = 3.0 * a_last * run.scales["a_cr"]
        pngs = be.render(
            run.result, t_last * run.scales["time_scale"], out_dir / "figures", window=window
        )
        files.extend(Path(x) for x in pngs)
    except Exception as exc:  # noqa: BLE001 - a missing picture is reported, not fatal
        skipped.append(
            {"what": "renderings", "why": f"rendering failed: {type(exc).__name__}: {exc}"}
        )
    return files


def run_scene(
    scene: Scene,
    out_dir: str | os.PathLike,
    *,
    quiet: bool = False,
    backends: Backends | None = None,
) -> RunOutcome:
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
    for pattern in _STALE:  # an old complete-looking result must not survive a crash
        for old in out_dir.glob(pattern):
            old.unlink(missing_ok=True)
    p, skipped = plan(scene)
    calls: dict[str, Any] = {}
    series: dict[str, Series] = {}
    params: dict[str, Any] = {}
    files: list[Path] = []
    if scene.solvers.bie is not None:
        series["bie"], bie_files = _run_bie(scene, be, p, quiet, calls, out_dir, skipped)
        files += bie_files
    if scene.solvers.hertz_shape:
        calls["hertz_shape"] = {"a0": scene.physics.a0, "t_end": scene.t_end}
        series["hertz_shape"] = Series.from_result(
            "hertz_shape", be.hertz_shape(scene.physics.a0, scene.t_end)
        )
    if scene.solvers.fem is not None:
        series["fem"], params, fem_files = _run_fem(scene, be, p, quiet, calls, out_dir, skipped)
        files += fem_files
    if "bie" in series and "fem" in series:
        cmp = compare(
            series["bie"],
            series["fem"],
            dict(scene.tolerances.values),
            pressure_times=p["pressure_times"],
            want_radius=scene.outputs.radius,
        )
        metrics, verdict = cmp["metrics"], cmp["verdict"]
    else:
        metrics, verdict = {}, {"checks": {}, "overall": "no comparison", "failed": []}
    a0_fem = params.get("fem_scales", {}).get("a0")
    if a0_fem is not None:
        rel = abs(a0_fem / scene.physics.a0 - 1.0)
        ok = rel <= A0_CONSISTENCY
        verdict["checks"]["a0_consistency"] = {
            "value": rel,
            "tolerance": A0_CONSISTENCY,
            "pass": ok,
            "excess": 0.0 if ok else rel / A0_CONSISTENCY - 1,
        }
        if not ok:
            verdict["failed"].append("a0_consistency")
            verdict["overall"] = "fail"
    results: dict[str, Any] = {
        "format": FORMAT,
        "complete": True,
        "scene": {**scene.to_dict(), "text": scene.text},
        "units": UNITS,
        "parameters": {"a0": scene.physics.a0, "t_end": scene.t_end, **params},
        "plan": {k: list(v) if isinstance(v, tuple) else v for k, v in p.items()},
        "calls": calls,
        "skipped": skipped,
        "series": {k: s.to_json() for k, s in series.items()},
        "stats": {k: jsonable(s.stats) for k, s in series.items()},
        "metrics": metrics,
        "tolerances": dict(scene.tolerances.values),
        "verdict": verdict,
        "claims": claims(scene, series, be) if scene.outputs.report else [],
        "versions": versions(),
    }
    if scene.outputs.report:
        results["timing"] = {"solvers_wall_s": time.perf_counter() - t_start}
        files += write_report(
            results, out_dir, extra_images=[f for f in files if str(f).endswith(".png")]
        )
    results["files"] = sorted({str(Path(f).relative_to(out_dir)) for f in files})
    results["timing"] = {**results.get("timing", {}), "total_wall_s": time.perf_counter() - t_start}
    write_json(out_dir / "results.json", results)
    code = 1 if verdict["overall"] == "fail" else 0
    return RunOutcome(scene, out_dir, results, code, files)
