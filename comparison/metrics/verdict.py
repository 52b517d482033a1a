"""All metrics of two series (:func:`compare`) and their verdict against the scene's
tolerances (:func:`verdict`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .constants import CHECKS
from .region_checks import region_metrics
from .scalar import (
    approach_metrics,
    inner_radius_metrics,
    pressure_metrics,
    radius_metrics,
    temperature_metrics,
)
from .series import Series


def compare(
    ref: Series,
    test: Series,
    tolerances: dict[str, float],
    *,
    pressure_times=(),
    want_radius: bool = True,
) -> dict[str, Any]:
    """All metrics the two series support, and the verdict against ``tolerances``.

    Returns
    -------
    dict
        ``metrics`` (groups as in the module notes) and ``verdict``: per tolerance key,
        ``value``, ``tolerance``, ``pass`` and ``excess`` (value/tolerance - 1 when failed),
        plus the annulus timing check whenever either solver opens an annulus, and
        ``overall`` ("pass"/"fail"; "not judged" when no tolerance applies).
    """
    metrics: dict[str, Any] = {"reference": ref.label, "test": test.label}
    if want_radius:
        metrics["radius"] = radius_metrics(ref, test)
        if ref.b is not None and test.b is not None:
            metrics["inner_radius"] = inner_radius_metrics(ref, test)
        metrics["regions"] = region_metrics(ref, test)
    if ref.temperature and test.temperature:
        metrics["temperature"] = temperature_metrics(ref, test)
    if pressure_times and ref.pressure and test.pressure:
        metrics["pressure"] = pressure_metrics(ref, test, pressure_times)
    if "approach_abs" in tolerances and ref.delta0 is not None and test.delta0 is not None:
        metrics["approach"] = approach_metrics(ref, test)
    return {"metrics": metrics, "verdict": verdict(metrics, tolerances)}


def verdict(metrics: dict[str, Any], tolerances: dict[str, float]) -> dict[str, Any]:
    """Judge every metric that has a tolerance; a tolerance without its metric is reported."""
    checks: dict[str, Any] = {}
    for key, tol in tolerances.items():
        group, name = CHECKS[key]
        value = metrics.get(group, {}).get(name)
        if value is None:
            checks[key] = {
                "value": None,
                "tolerance": tol,
                "pass": None,
                "note": f"not measured (no {group} output from both solvers)",
            }
            continue
        ok = bool(value <= tol)
        checks[key] = {
            "value": value,
            "tolerance": tol,
            "pass": ok,
            "excess": _excess(value, tol, ok),
            "where": _where(metrics[group], name),
        }
        if checks[key]["excess"] is None:  # no ratio to print: say what was measured
            checks[key]["note"] = f"{value:g} where at most {tol:g} is allowed" + (
                f" ({checks[key]['where']})" if checks[key]["where"] else ""
            )
    ir = metrics.get("inner_radius")
    if ir and (ir["events_ref"] or ir["events_test"]):
        checks["annulus_timing"] = {
            "value": f"{len(ir['events_ref'])} vs {len(ir['events_test'])} events",
            "tolerance": "same events, each within one time step",
            "pass": ir["timing_ok"],
            "excess": 0.0 if ir["timing_ok"] else None,
        }
    judged = [c["pass"] for c in checks.values() if c["pass"] is not None]
    overall = "not judged" if not judged else ("pass" if all(judged) else "fail")
    return {
        "checks": checks,
        "overall": overall,
        "failed": [k for k, c in checks.items() if c["pass"] is False],
    }


def _excess(value: float, tol: float, ok: bool) -> float | None:
    """value/tol - 1 of a failed check; None when that ratio means nothing (a tolerance
    of 0, as for region_count, or an unmatched event sequence, whose value is inf)."""
    if ok:
        return 0.0
    return value / tol - 1.0 if tol > 0 and np.isfinite(value) else None


def _where(m: dict[str, Any], name: str) -> str:
    """Where a worst value occurs, for messages ("t = 2.58", "r = 0.0, t = 0.01")."""
    if isinstance(m.get("where"), dict):
        return m["where"].get(name, "")
    if "t_at_max" in m:
        return f"t = {m['t_at_max']:.4g}"
    if "radii" in m:
        r, e = max(m["radii"].items(), key=lambda kv: kv[1]["max_rel"])
        return f"r = {r}, t = {e['t_at_max']:.4g}" if e.get("t_at_max") is not None else f"r = {r}"
    if "times" in m:
        key = "rel_l2" if name == "max_rel_l2" else "peak_rel"
        t, _ = max(m["times"].items(), key=lambda kv: abs(kv[1][key]))
        return f"t = {t}"
    return ""
