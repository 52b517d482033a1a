"""Isothermal Hertz contact (friction 0) against the closed form (docs/verification.md,
"Anchors")."""

from __future__ import annotations

import numpy as np
import pytest

import fem_reference as fr
from fem_reference import contact
from fem_reference.model import Model, default_geometry

# steel-like body, R = 1 m, P = 2e5 N: Hertz radius about 8.7 mm
BASE = {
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


def hertz_pressure(prm: fr.Parameters, r: np.ndarray) -> np.ndarray:
    a = prm.hertz_radius
    return 2.0 * prm.plane_modulus / (np.pi * prm.radius) * np.sqrt(np.clip(a**2 - r**2, 0, None))


def test_default_level_matches_hertz_within_one_percent():
    prm = fr.Parameters(**BASE)
    res = fr.solve(prm, 0.0, level=2, pressure_times=[0.0])
    a = prm.hertz_radius
    assert abs(res.a[0] / a - 1) < 0.01, res.a[0] / a - 1
    assert abs(res.approach[0] / prm.hertz_approach - 1) < 0.01, (
        res.approach[0] / prm.hertz_approach
    )
    assert res.b[0] == 0.0
    r, p = res.pressure[0.0]
    pe = hertz_pressure(prm, r)
    inside = r < a
    l2 = np.sqrt(
        np.trapezoid((p - pe)[inside] ** 2 * r[inside], r[inside])
        / np.trapezoid(pe[inside] ** 2 * r[inside], r[inside])
    )
    assert l2 < 0.01, l2
    assert abs(res.force[0] / prm.load - 1) < 1e-10
    assert np.all(p[r > 1.05 * a] == 0.0)


def _radius_errors(level: int, loads: np.ndarray) -> np.ndarray:
    """Relative error of the contact radius over a sweep of loads on one mesh.

    The mesh is sized from the mid load; the sweep moves the exact edge across more than a
    node spacing, so the worst case of the sub-element edge estimate is sampled.
    """
    prm0 = fr.Parameters(**BASE)
    # with the radial resolution of the heated runs (two extra radial bisections of the
    # contact zone at every level); each level halves every element
    geo = default_geometry(prm0, 0.0, level, r_contact=1.15 * prm0.hertz_radius, r_extra=2)
    model = Model(prm0, geo, {})
    d = model.disc
    n = d.surface.size
    Ez = np.zeros((d.n_displacement, n))
    Ez[2 * d.surface + 1, np.arange(n)] = 1.0
    C = model.elastic.solve(Ez)[2 * d.surface + 1]
    out = []
    for P in loads:
        prm = fr.Parameters(**{**BASE, "load": P})
        o = d.surface_r**2 / (2 * prm.radius)
        lam, _, act, gap, _ = contact.active_set(C, o, P, np.zeros(n, bool), 0, d.surface_r)
        a, _ = contact.edges(d.surface_r, lam, gap, d.weights, act, prm.plane_modulus)
        out.append(a / prm.hertz_radius - 1)
    return np.asarray(out)


def test_radius_error_decreases_with_observed_order():
    loads = BASE["load"] * np.linspace(0.9, 1.0, 11) ** 3
    levels = [0, 1, 2]
    errs = [np.abs(_radius_errors(L, loads)).max() for L in levels]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    msg = f"max radius errors {errs}, observed orders {orders}"
    assert errs[-1] < errs[0], msg
    # the edge estimate is first order in the radial node spacing (the nodal quantisation
    # is reduced to a fraction of a spacing); measured worst cases 3.5e-3, 1.6e-3, 8.2e-4
    # (orders 1.08, 1.00), slope taken on the two finest levels
    assert 0.7 < orders[-1] < 1.4, msg
    assert errs[-1] < 0.0015, msg


def test_far_boundary_truncation_is_small():
    """Clamped far boundaries at 300 Hertz radii (default) vs 600: radius and approach."""
    prm = fr.Parameters(**BASE)
    a = prm.hertz_radius
    near = fr.solve(prm, 0.0, level=1)
    far = fr.solve(prm, 0.0, level=1, r_out=600 * a, z_out=600 * a)
    assert abs(near.a[0] / far.a[0] - 1) < 2e-4, near.a[0] / far.a[0] - 1
    # the approach is the truncation-sensitive quantity (about 0.6 a / r_out)
    d = near.approach[0] / far.approach[0] - 1
    assert -3e-3 < d < 0.0, d


def test_active_set_bound_raises_solver_error_naming_the_step():
    prm = fr.Parameters(**{**BASE, "friction": 0.3})
    with pytest.raises(fr.SolverError, match="step 0"):
        fr.solve(prm, 0.0, level=0, max_active_set_iterations=1)
