"""What a run's ``results.json`` quotes besides the comparison: the source paper's claims
beside our measured numbers (the report's claims table), and the code versions."""

from __future__ import annotations

import platform
from importlib import metadata
from typing import TYPE_CHECKING, Any

from comparison.metrics import Series, linear_slope
from comparison.report.numbers import fmt
from comparison.scenes import Scene

if TYPE_CHECKING:  # the runner imports this module; the type is only named
    from comparison.runner import Backends

#: the paper's quoted numbers (its section 3; docs/errata.md, erratum 5 for the time unit)
PAPER = {
    "linear_slope_paper_unit": -0.425,
    "linear_slope": -0.425 * 4.0,
    "limit_radius": 1.0,
    "hertz_shape_limit": 0.783,
    "active_set_iterations": 5,
}


def versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for dist in (
        "thermocontact-crosscheck",
        "numpy",
        "scipy",
        "matplotlib",
        "scikit-fem",
        "meshio",
        "tqdm",
        "pyvista",
    ):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def claims(scene: Scene, series: dict[str, Series], be: Backends) -> list[dict[str, Any]]:
    """The paper's quoted claims beside our measured numbers (time unit k t/a_cr^2)."""
    a0 = scene.physics.a0
    a_inf = float(be.steady_radius(a0)) if be.steady_radius else None
    rows = []

    def row(claim, paper, measured, source, note=""):
        rows.append(
            {"claim": claim, "paper": paper, "measured": measured, "source": source, "note": note}
        )

    for lab in ("bie", "fem", "hertz_shape"):
        if lab in series:
            s = series[lab]
            fit = linear_slope(s.t, s.a, a_inf if lab != "hertz_shape" else None)
            row(
                "linear law slope da/dt",
                PAPER["linear_slope"],
                None if fit is None else fit["slope"],
                lab,
                "paper: a0 - 0.425 t in 4kt/a_cr^2 (erratum 5); fit over the first half of "
                "the drop" + ("" if fit is None else f", t <= {fmt(fit['t_window'], 'given')}"),
            )
    if a_inf is not None:
        row(
            "limit radius (t -> inf)",
            PAPER["limit_radius"],
            a_inf,
            "bie_solver.steady_radius",
            "paper: tends to a_cr; finite-a0 steady radius",
        )
    for lab in ("bie", "fem"):
        if lab in series:
            row(
                f"radius at t_end = {scene.t_end:g}",
                PAPER["limit_radius"],
                float(series[lab].a[-1]),
                lab,
                "paper: settles near a_cr"
                + ("" if a_inf is None else f"; steady radius for this a0: {fmt(a_inf)}"),
            )
    if "hertz_shape" in series:
        if be.hertz_shape_steady is not None:
            row(
                "Hertz-shape steady radius",
                PAPER["hertz_shape_limit"],
                float(be.hertz_shape_steady(a0)),
                "hertz_shape",
                "the model's t -> inf root for this a0; paper: -> 0.783 as a0 -> inf "
                "(its '22% error' against a_cr)",
            )
        row(
            f"Hertz-shape radius at t_end = {scene.t_end:g}",
            PAPER["hertz_shape_limit"],
            float(series["hertz_shape"].a[-1]),
            "hertz_shape",
            "still shrinking unless t_end is long",
        )
    if "bie" in series:
        st = series["bie"].stats
        it = st.get("iterations", st.get("radius_iterations"))
        mx = st.get("iterations_max", st.get("radius_iterations_max"))
        steps = st.get("steps")
        mean = (it / steps) if isinstance(it, (int, float)) and steps else None
        row(
            "active-set iterations per step (max)",
            PAPER["active_set_iterations"],
            mx,
            "bie",
            "paper: five suffice for < 1% in a" + ("" if mean is None else f"; mean {fmt(mean)}"),
        )
    if "fem" in series:
        st = series["fem"].stats
        its, steps = st.get("iterations"), st.get("steps")
        row(
            "active-set iterations per step (FE, mean)",
            PAPER["active_set_iterations"],
            its / steps if isinstance(its, (int, float)) and steps else None,
            "fem",
            f"{its} iterations in {steps} steps",
        )
    return rows
