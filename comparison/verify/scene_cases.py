"""The shipped scenes as dossier cases: each runs through :func:`comparison.runner.run_scene`
into ``<dossier>/scenes/<name>/`` (its own report beside the dossier), and its verdict's
checks become the case's quantities: the FE against the BIE, the BIE being the reference.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np

from comparison import runner
from comparison.scenes import shipped_scenes
from comparison.verify.case import SCENE_CODE, Case
from comparison.verify.quantity import Quantity, q_bound, q_match

__all__ = ["SCENE_COSTS", "checks_as_quantities", "run_scene_case", "scene_cases"]

#: rough one-core CPU times of the shipped scenes, s (measured by crosscheck verify);
#: other scenes get DEFAULT_COST
SCENE_COSTS = {"a0-20": 80.0, "a0-15": 55.0, "paper-a0-5": 35.0, "a0-10": 27.0, "a0-2": 10.0}
DEFAULT_COST = 6.0
#: what each tolerance key compares, in words (the FE against the BIE)
CHECK_NAMES = {
    "radius_rel": "a(t), max relative difference",
    "inner_radius_abs": "b(t), max difference [a_cr]",
    "temperature_rel": "T(r, t), max relative difference",
    "pressure_rel_l2": "p(r) at the snapshots, relative L2",
    "approach_abs": "Delta0(t) increment, max difference",
    "region_count": "interval count away from events, mismatches",
    "edge_abs": "region edges, max difference [a_cr]",
    "event_time_steps": "topology events, max offset [steps]",
    "a0_consistency": "a0 of the FE package vs the scene, relative",
    "annulus_timing": "annulus events",
}


def scene_folder(root: Path, name: str) -> Path:
    """Where the scene's own run (results.json, report.html) goes in a dossier."""
    return Path(root) / "scenes" / name


def _pointwise(res: dict, key: str, where: str) -> tuple[float | None, float | None]:
    """BIE and FE values where a pointwise check is worst (radius and temperature)."""
    s = res.get("series", {})
    if "bie" not in s or "fem" not in s:
        return None, None
    m = res["metrics"]
    if key == "radius_rel" and "radius" in m:
        t = m["radius"]["t_at_max"]
        return tuple(float(np.interp(t, s[k]["t"], s[k]["a"])) for k in ("bie", "fem"))
    if key == "temperature_rel" and m.get("temperature", {}).get("radii"):
        r, e = max(m["temperature"]["radii"].items(), key=lambda kv: kv[1]["max_rel"])
        if e.get("t_at_max") is None:
            return None, None
        out = []
        for k in ("bie", "fem"):
            temps = s[k]["temperature"]
            tk = min(temps, key=lambda x: abs(float(x) - float(r)))
            out.append(float(np.interp(e["t_at_max"], s[k]["t"], temps[tk])))
        return tuple(out)
    return None, None


def checks_as_quantities(res: dict) -> list[Quantity]:
    """The verdict's checks of a scene's results as quantities (unmeasured ones left out)."""
    qs = []
    for key, c in res["verdict"]["checks"].items():
        name = f"{CHECK_NAMES.get(key, key)} ({key})"
        if c["pass"] is None:
            continue
        if isinstance(c["value"], str) or isinstance(c["tolerance"], str):
            qs.append(q_match(name, c["pass"], str(c["tolerance"]), str(c["value"])))
            continue
        ref, comp = _pointwise(res, key, c.get("where", ""))
        q = q_bound(name, c["value"], c["tolerance"], ref, comp, c.get("where", ""))
        q.passed = bool(c["pass"])  # the runner's verdict is the one that counts
        qs.append(q)
    return qs


def run_scene_case(name: str, root: Path) -> dict:
    """Run the shipped scene ``name`` into the dossier; its checks as quantities."""
    scene = shipped_scenes()[name]
    folder = scene_folder(root, name)
    outcome = runner.run_scene(scene, folder, quiet=True)
    res = outcome.results
    figs = [f["file"] for f in res.get("report", {}).get("figures", [])]
    return {
        "quantities": [q.to_json() for q in checks_as_quantities(res)],
        "series": {},
        "scene": {
            "name": name,
            "description": scene.description,
            "folder": f"scenes/{name}",
            "report": "report.html" if scene.outputs.report else None,
            "figures": figs,
            "overall": res["verdict"]["overall"],
            "skipped": res["skipped"],
            "wall_s": res["timing"]["total_wall_s"],
            "claims": json.loads(json.dumps(res.get("claims", []), default=str)),
        },
    }


def _method(sc) -> str:
    bie, fem = sc.solvers.bie, sc.solvers.fem
    parts = []
    if bie is not None:
        dt = "its default dt" if bie.dt is None else f"dt = {bie.dt:g}"
        rings = f", {bie.rings} basis functions" if bie.rings else ""
        parts.append(f"BIE {bie.method} scheme, {dt}{rings}")
    if fem is not None:
        dt = "its default dt" if fem.dt is None else f"dt = {fem.dt:g}"
        parts.append(f"FE level {fem.level}, {dt}")
    return (
        f"`crosscheck run {sc.name}` (comparison.runner.run_scene): a0 = {sc.physics.a0:g}, "
        f"t_end = {sc.t_end:g} k t/a_cr^2; " + "; ".join(parts) + ". The FE is compared with "
        "the BIE on the common time levels (comparison.metrics); the tolerances are the "
        "scene's [tolerances] (docs/scenes.md)."
    )


def scene_cases() -> list[Case]:
    """One case per shipped scene."""
    out = []
    for name, sc in shipped_scenes().items():
        both = sc.solvers.bie is not None and sc.solvers.fem is not None
        out.append(
            Case(
                key=f"scene-{name}",
                short="the BIE fast scheme (the other solver)" if both else "none",
                title=sc.description,
                group="scene",
                reference="the BIE fast scheme (the reference solver of every scene)"
                if both
                else "none: only one solver runs, nothing is cross-checked",
                source="bie_solver (integral equations); the FE model shares no code with it, "
                "only the formulation (docs/formulation.md)",
                uncertainty="the BIE's own discretisation error at the scene's settings is far "
                "below the FE's (docs/verification.md: converged to about 1e-4 relative in a "
                "at a0 = 5, dt = 0.05); the tolerances budget the FE's error"
                if both
                else "not applicable",
                method=_method(sc),
                run=functools.partial(run_scene_case, name),
                cost_s=SCENE_COSTS.get(name, DEFAULT_COST),
                code=SCENE_CODE,
            )
        )
    return out
