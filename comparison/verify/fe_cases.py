"""Finite-element cases: Hertz contact, Carslaw-Jaeger heating, the Kummer bulge,
similarity (docs/verification.md). Each ``run_*`` returns :func:`~comparison.verify.case.result`;
``tests/test_fem_hertz.py``, ``tests/test_fem_subproblems.py`` and
``tests/test_fem_coupled.py`` assert the same quantities.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import fem_reference as fr
from comparison.mapping import STEEL, parameters_for_a0, scales
from comparison.verify.quantity import q_bound, q_rel, q_window
from comparison.verify.references import carslaw_jaeger_centre, hertz_pressure, kummer_bulge
from fem_reference import contact
from fem_reference.heat import FORMAL_ORDER
from fem_reference.model import Model, default_geometry
from fem_reference.prescribed import prescribed_flux

__all__ = [
    "HERTZ_BASE",
    "FLUX",
    "OTHER_MATERIAL",
    "bulge_error",
    "carslaw_jaeger_result",
    "flux_run",
    "kummer_result",
    "hertz_radius_errors",
    "run_carslaw_jaeger",
    "run_carslaw_jaeger_order",
    "run_carslaw_jaeger_order_bdf3",
    "run_hertz",
    "run_hertz_order",
    "run_kummer_bulge",
    "run_similarity",
]

#: steel-like body, R = 1 m, P = 2e5 N: Hertz radius about 8.7 mm (friction 0: isothermal)
HERTZ_BASE = {
    "E": 210e9,
    "nu": 0.3,
    "alpha": 12e-6,
    "conductivity": 50.0,
    "diffusivity": 1.4e-5,
    "friction": 0.0,
    "speed": 0.1,
    "load": 2.0e5,
    "radius": 1.0,
}
#: the prescribed-flux sub-problems: the same body with friction (only the flux heats)
FLUX_MATERIAL = {**HERTZ_BASE, "friction": 0.3}
FLUX = 1.0e6  # W/m^2
#: an aluminium-like material for the similarity case (nu differs too)
OTHER_MATERIAL = {
    "E": 70e9,
    "nu": 0.22,
    "alpha": 23e-6,
    "conductivity": 150.0,
    "diffusivity": 6.0e-5,
    "friction": 0.5,
}


def _l2(r, p, pe, mask) -> float:
    """Relative L2 difference of two axisymmetric profiles (weight r) over ``mask``."""
    r, d, e = r[mask], (p - pe)[mask], pe[mask]
    return float(np.sqrt(np.trapezoid(d**2 * r, r) / np.trapezoid(e**2 * r, r)))


def run_hertz(out_dir: Path | None = None, level: int = 2) -> dict:
    """Isothermal Hertz contact at ``level``: radius, approach, pressure, load."""
    prm = fr.Parameters(**HERTZ_BASE)
    res = fr.solve(prm, 0.0, level=level, pressure_times=[0.0])
    a = prm.hertz_radius
    r, p = res.pressure[0.0]
    pe = hertz_pressure(r, a, prm.plane_modulus, prm.radius)
    outside = r > 1.05 * a
    qs = [
        q_rel("contact radius a [m]", a, res.a[0], 0.01),
        q_rel("approach Delta [m]", prm.hertz_approach, res.approach[0], 0.01),
        q_bound("pressure p(r), relative L2 over r < a", _l2(r, p, pe, r < a), 0.01),
        q_rel("total load [N]", prm.load, res.force[0], 1e-10),
        q_bound("inner radius b [m] (a disk: 0)", abs(res.b[0]), 0.0, 0.0, res.b[0]),
        q_bound(
            "max p beyond 1.05 a / Hertz peak",
            float(np.abs(p[outside]).max() / pe.max()) if outside.any() else 0.0,
            0.0,
        ),
    ]
    series = {"r_over_a": r / a, "p_over_p0": p / pe.max(), "hertz_over_p0": pe / pe.max()}
    return {
        "quantities": [q.to_json() for q in qs],
        "series": series,
        "settings": {"level": level, **HERTZ_BASE},
    }


def hertz_radius_errors(level: int, loads: np.ndarray) -> np.ndarray:
    """Relative error of the FE contact radius over a sweep of loads on one mesh.

    The mesh is sized from the mid load; the sweep moves the exact edge across more than a
    node spacing, so the worst case of the sub-element edge estimate is sampled. The
    radial resolution is that of the heated runs (two extra radial bisections of the
    contact zone at every level); each level halves every element.
    """
    prm0 = fr.Parameters(**HERTZ_BASE)
    geo = default_geometry(prm0, 0.0, level, r_contact=1.15 * prm0.hertz_radius, r_extra=2)
    model = Model(prm0, geo, {})
    d = model.disc
    n = d.surface.size
    ez = np.zeros((d.n_displacement, n))
    ez[2 * d.surface + 1, np.arange(n)] = 1.0
    compliance = model.elastic.solve(ez)[2 * d.surface + 1]
    out = []
    for load in loads:
        prm = fr.Parameters(**{**HERTZ_BASE, "load": load})
        o = d.surface_r**2 / (2 * prm.radius)
        lam, _, act, gap, _ = contact.active_set(
            compliance, o, load, np.zeros(n, bool), 0, d.surface_r
        )
        a, _ = contact.edges(d.surface_r, lam, gap, d.weights, act, prm.plane_modulus)
        out.append(a / prm.hertz_radius - 1)
    return np.asarray(out)


def run_hertz_order(out_dir: Path | None = None) -> dict:
    """The radius error under mesh refinement (levels 0, 1, 2; 11 loads each)."""
    loads = HERTZ_BASE["load"] * np.linspace(0.9, 1.0, 11) ** 3
    levels = [0, 1, 2]
    errs = [float(np.abs(hertz_radius_errors(lv, loads)).max()) for lv in levels]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    qs = [
        # first order in the radial node spacing; measured 3.5e-3, 1.6e-3, 8.2e-4
        q_window("observed order of the radius error (levels 1-2)", orders[-1], 0.7, 1.4, 1.0),
        q_bound("max |a/a_Hertz - 1| over the loads, level 2", errs[-1], 0.0015),
        q_bound("level-2 error / level-0 error", errs[-1] / errs[0], 1.0),
    ]
    return {
        "quantities": [q.to_json() for q in qs],
        "series": {"levels": levels, "max_errors": errs, "orders": orders.tolist()},
    }


def flux_run(level: int = 1):
    """The prescribed-flux run: a disk of the Hertz radius, to the time at which the
    diffusion length equals it, 100 steps; T(0, t) and the surface at t_end/4 and t_end."""
    prm = fr.Parameters(**FLUX_MATERIAL)
    a = prm.hertz_radius
    t_end = a**2 / prm.diffusivity
    res = prescribed_flux(
        prm, FLUX, a, t_end, dt=t_end / 100, level=level, radii=[0.0], times=[t_end / 4, t_end]
    )
    return prm, a, t_end, res


def carslaw_jaeger_result(run) -> dict:
    """Quantities and series of a :func:`flux_run` against Carslaw & Jaeger."""
    prm, a, t_end, res = run
    t, temp = res["t"], res["temperature"][0.0]
    m = t >= 0.05 * t_end
    exact = carslaw_jaeger_centre(FLUX, a, prm.diffusivity, prm.conductivity, t[m])
    err = np.abs(temp[m] / exact - 1)
    k = int(err.argmax())
    qs = [
        q_bound(
            "T(0, t) [K], max relative error for t >= 0.05 t_end",
            err.max(),
            0.01,
            exact[k],
            temp[m][k],
            f"t = {t[m][k] / t_end:.3g} t_end",
        )
    ]
    tt = np.linspace(t[1], t_end, 200)
    return {
        "quantities": [q.to_json() for q in qs],
        "series": {
            "t_over_tend": (t / t_end).tolist(),
            "T_fe": temp.tolist(),
            "t_exact": (tt / t_end).tolist(),
            "T_exact": carslaw_jaeger_centre(
                FLUX, a, prm.diffusivity, prm.conductivity, tt
            ).tolist(),
            "t_end_s": t_end,
        },
    }


def run_carslaw_jaeger(out_dir: Path | None = None) -> dict:
    """FE centre temperature under a uniform disk flux against Carslaw & Jaeger."""
    return carslaw_jaeger_result(flux_run())


#: observed-order window (lo, hi) of the Carslaw-Jaeger time convergence per scheme (the
#: formal order is ``fem_reference.heat.FORMAL_ORDER``), 10 -> 20 steps at level 1: a
#: sub-stepped start on a sqrt(t) solution plus a fixed mesh error.  Measured: BDF2
#: 3.5e-3, 1.7e-3, 4.7e-4 (orders 1.03, 1.85); BDF3 2.2e-3, 4.5e-4, 8.1e-5 (orders 2.33,
#: 2.46; at 40 steps 3.0e-5, the mesh error)
CJ_ORDER_WINDOWS = {"bdf2": (1.3, 2.6), "bdf3": (2.0, 3.6)}


def run_carslaw_jaeger_order(out_dir: Path | None = None, scheme: str = "bdf2") -> dict:
    """``scheme`` in time against Carslaw & Jaeger: 5, 10, 20 steps to t_end = a^2/(4 k)."""
    prm = fr.Parameters(**FLUX_MATERIAL)
    a = prm.hertz_radius
    t_end = 0.25 * a**2 / prm.diffusivity
    exact = carslaw_jaeger_centre(FLUX, a, prm.diffusivity, prm.conductivity, t_end)
    errs = []
    for n in (5, 10, 20):
        res = prescribed_flux(
            prm, FLUX, a, t_end, dt=t_end / n, level=1, radii=[0.0], scheme=scheme
        )
        errs.append(float(abs(res["temperature"][0.0][-1] / exact - 1)))
    order = float(np.log2(errs[1] / errs[2]))
    lo, hi = CJ_ORDER_WINDOWS[scheme]
    formal = float(FORMAL_ORDER[scheme])
    qs = [
        q_window("observed order in dt (10 -> 20 steps)", order, lo, hi, formal),
        q_bound("error at 20 steps / error at 5 steps", errs[2] / errs[0], 1.0),
    ]
    return {
        "quantities": [q.to_json() for q in qs],
        "series": {"steps": [5, 10, 20], "errors": errs, "scheme": scheme, "formal_order": formal},
    }


def run_carslaw_jaeger_order_bdf3(out_dir: Path | None = None) -> dict:
    """:func:`run_carslaw_jaeger_order` with BDF3 (the FE solver's default scheme)."""
    return run_carslaw_jaeger_order(out_dir, scheme="bdf3")


def bulge_error(r, uz, t, a, prm, r_far_factor: float = 3.0):
    """Max |FE - Kummer| of the bulge relative to its value at r_far, over 0 <= r <= 2a,
    over the peak; also the sampled profiles ``(xs, fe, ref)``."""
    r_far = r_far_factor * a
    xs = np.linspace(0.0, 2.0 * a, 9)
    fe = -(np.interp(xs, r, uz) - np.interp(r_far, r, uz))  # u_z is positive into the body
    k, dl = prm.diffusivity, prm.distortivity
    ref = np.array([kummer_bulge(x, t, FLUX, a, k, dl) for x in xs]) - kummer_bulge(
        r_far, t, FLUX, a, k, dl
    )
    return float(np.abs(fe - ref).max() / np.abs(ref).max()), (xs, fe, ref)


def kummer_result(run) -> dict:
    """Quantities and series of a :func:`flux_run`'s bulge against the Kummer integral."""
    prm, a, t_end, res = run
    qs, series = [], {}
    for t, (r, uz) in sorted(res["surface"].items()):
        err, (xs, fe, ref) = bulge_error(r, uz, t, a, prm)
        label = f"t = {t / t_end:.3g} t_end"
        qs.append(q_bound(f"surface bulge, max error / peak, {label}", err, 0.02, where=label))
        series[label] = {"r_over_a": (xs / a).tolist(), "fe": fe.tolist(), "ref": ref.tolist()}
    return {"quantities": [q.to_json() for q in qs], "series": series}


def run_kummer_bulge(out_dir: Path | None = None) -> dict:
    """FE surface bulge under the flux against the Kummer-kernel integral."""
    return kummer_result(flux_run())


def run_similarity(out_dir: Path | None = None) -> dict:
    """Two very different materials with a0 = 3 give one dimensionless a(t)."""
    out = []
    for material, speed, radius in ((STEEL, 0.1, 1.0), (OTHER_MATERIAL, 2.0, 0.2)):
        kw = parameters_for_a0(3.0, material=material, speed=speed, radius=radius)
        prm = fr.Parameters(**kw)
        s = scales(kw)
        res = fr.solve(prm, 1.0 * s["time_scale"], level=0, dt=0.02 * s["time_scale"])
        out.append((prm.a0, res.t / s["time_scale"], res.a / s["a_cr"]))
    (a0_1, t1, a1), (a0_2, t2, a2) = out
    rel = np.abs(a1 / a2 - 1)
    k = int(rel.argmax())
    qs = [
        q_bound(
            "a(t)/a_cr, max relative difference of the two materials",
            rel.max(),
            0.005,
            a2[k],
            a1[k],
            f"t = {t1[k]:.3g}",
        ),
        q_rel("a0 of material 1", 3.0, a0_1, 1e-12),
        q_rel("a0 of material 2", 3.0, a0_2, 1e-12),
        q_bound("time levels k t/a_cr^2, max |t1 - t2|", float(np.abs(t1 - t2).max()), 1e-8),
        # the case is not trivially isothermal: the radius falls by more than 20 %
        q_bound("a(1)/a(0) (heating matters: < 0.8)", a1[-1] / a1[0], 0.8),
    ]
    return {
        "quantities": [q.to_json() for q in qs],
        "series": {"t": t1.tolist(), "a_steel": a1.tolist(), "a_other": a2.tolist()},
    }
