"""Property-based tests of the physics the solvers must respect (issue 6).

* Scaling: the dimensionless solution depends on the SI parameters only through ``a0``.
  For the FE model two random SI sets with the same ``a0`` and the same Poisson ratio give
  the same dimensionless ``a(t)``, ``Delta0(t)`` and ``T(0,t)`` to round-off (its mesh is
  sized in ``a_cr`` and the Hertz radius, so the two discrete problems are similar); with
  different Poisson ratios they agree to the truncation accuracy of the domain (stated
  below).  The harness mapping (``comparison.mapping``) round-trips ``a0`` exactly.
* Doubling the load multiplies ``a(0)`` by ``2^(1/3)``.
* Zero friction (or ``thermal=False``) gives Hertz at every step.

Every run here is short and coarse (FE level 0, a few steps): a handful of examples each.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bie_solver
import fem_reference as fr
from comparison import mapping

BETA = 1.566
#: FE, level 0: dimensionless a(t) of two Poisson ratios agree to this (the far boundary is
#: clamped at 20 Hertz radii; nu enters only through that truncation; measured 0.11 %)
FE_NU_TRUNCATION = 0.01
#: FE, level 0, Hertz radius read off the nodal solution (measured 0.04-0.4 %)
FE_HERTZ_RADIUS_L0 = 0.01
#: FE, level 0, max nodal pressure error of the isothermal contact per Hertz peak (2.3 %)
FE_HERTZ_PRESSURE_L0 = 0.03

materials = st.fixed_dictionaries(
    {
        "E": st.floats(50e9, 400e9),
        "alpha": st.floats(5e-6, 3e-5),
        "conductivity": st.floats(10.0, 400.0),
        "diffusivity": st.floats(3e-6, 1.2e-4),
        "friction": st.floats(0.05, 1.0),
        "speed": st.floats(0.01, 10.0),
        "radius": st.floats(0.01, 10.0),
    }
)


def si_for(a0: float, nu: float = 0.3, **m) -> fr.Parameters:
    """SI parameters with dimensionless load ``a0`` (load from the scales of
    docs/formulation.md)."""
    mu = m["E"] / (2 * (1 + nu))
    acr = (
        math.pi
        * m["conductivity"]
        * (1 - nu)
        / (BETA * m["alpha"] * mu * m["friction"] * m["speed"] * (1 + nu))
    )
    load = 8 * mu * (a0 * acr) ** 3 / (3 * m["radius"] * (1 - nu))
    return fr.Parameters(nu=nu, load=load, **m)


def fe_dimensionless(p: fr.Parameters, t_end=0.5, dt=0.05, level=0):
    ts = p.time_scale
    r = fr.solve(p, t_end=t_end * ts, level=level, dt=dt * ts, temperature_radii=[0.0])
    return {
        "t": r.t / ts,
        "a": r.a / p.a_cr,
        "delta0": r.approach / p.hertz_approach,
        "T0": r.temperature[0.0] / p.T0,
    }


STEEL = dict(
    E=210e9, alpha=12e-6, conductivity=50.0, diffusivity=1.4e-5, friction=0.3, speed=0.1, radius=1.0
)
_REF: dict = {}


def _reference(a0, nu=0.3):
    key = (a0, nu)
    if key not in _REF:
        _REF[key] = fe_dimensionless(si_for(a0, nu, **STEEL))
    return _REF[key]


# ---------------------------------------------------------------------------- scaling
@settings(max_examples=4, deadline=None)
@given(m=materials, a0=st.sampled_from([2.0, 5.0]))
def test_fe_depends_on_si_only_through_a0(m, a0):
    p = si_for(a0, **m)
    assert p.a0 == pytest.approx(a0, rel=1e-12)
    got, ref = fe_dimensionless(p), _reference(a0)
    np.testing.assert_allclose(got["t"], ref["t"], rtol=1e-12)
    for q in ("a", "delta0", "T0"):
        scale = np.max(np.abs(ref[q]))
        err = np.max(np.abs(got[q] - ref[q])) / scale
        assert err < 1e-8, f"{q}: relative difference {err:.3g} between equal-a0 SI sets"


@settings(max_examples=2, deadline=None)
@given(m=materials, nu=st.floats(0.2, 0.4))
def test_fe_poisson_ratio_enters_only_through_truncation(m, nu):
    got, ref = fe_dimensionless(si_for(5.0, nu, **m)), _reference(5.0)
    err = np.max(np.abs(got["a"] - ref["a"])) / 5.0
    assert err < FE_NU_TRUNCATION, f"nu = {nu:.3f}: a(t) differs by {err:.3g} a0"


@settings(max_examples=25, deadline=None)
@given(m=materials, nu=st.floats(0.0, 0.49), a0=st.floats(0.3, 50.0))
def test_mapping_round_trips_a0(m, nu, a0):
    material = {k: m[k] for k in ("E", "alpha", "conductivity", "diffusivity", "friction")}
    material["nu"] = nu
    kw = mapping.parameters_for_a0(a0, material, speed=m["speed"], radius=m["radius"])
    s = mapping.scales(kw)
    p = fr.Parameters(**kw)
    assert s["a0"] == pytest.approx(a0, rel=1e-11)
    assert p.a0 == pytest.approx(a0, rel=1e-11)  # the FE's own scales agree
    assert s["a_cr"] == pytest.approx(p.a_cr, rel=1e-12)
    assert s["time_scale"] == pytest.approx(p.time_scale, rel=1e-12)
    assert s["T0"] == pytest.approx(p.T0, rel=1e-12)
    # a fake FE result in SI maps back to the dimensionless numbers it was built from
    t = np.array([0.0, 0.5, 1.0])
    fake = type("R", (), {})()
    fake.t, fake.a, fake.b = t * p.time_scale, np.array([a0, 0.9 * a0, 0.8 * a0]) * p.a_cr, 0 * t
    fake.approach = np.array([1.0, 1.1, 1.3]) * p.hertz_approach
    fake.temperature = {0.0: np.array([0.0, 0.01, 0.02]) * p.T0}
    fake.pressure = {
        0.5 * p.time_scale: (
            np.array([0.0, a0 * p.a_cr]),
            np.array([2.0, 0.0]) * p.load / p.a_cr**2,
        )
    }
    d = mapping.fem_to_dimensionless(fake, p)
    np.testing.assert_allclose(d["t"], t, rtol=1e-12)
    np.testing.assert_allclose(d["a"], [a0, 0.9 * a0, 0.8 * a0], rtol=1e-12)
    np.testing.assert_allclose(d["delta0"], [1.0, 1.1, 1.3], rtol=1e-12)
    np.testing.assert_allclose(d["T_center"], [0.0, 0.01, 0.02], rtol=1e-12, atol=1e-15)
    ((tp, (rp, pp)),) = d["pressure"].items()
    assert tp == pytest.approx(0.5, rel=1e-12)
    np.testing.assert_allclose(rp, [0.0, a0], rtol=1e-12)
    np.testing.assert_allclose(pp, [2.0, 0.0], rtol=1e-12, atol=1e-15)


# ------------------------------------------------------------------------ load doubling
@settings(max_examples=20, deadline=None)
@given(m=materials, nu=st.floats(0.0, 0.49), load=st.floats(1.0, 1e7))
def test_doubling_load_scales_hertz_radius(m, nu, load):
    kw = dict(m, nu=nu)
    p1, p2 = fr.Parameters(load=load, **kw), fr.Parameters(load=2 * load, **kw)
    assert p2.hertz_radius / p1.hertz_radius == pytest.approx(2 ** (1 / 3), rel=1e-13)
    assert p2.a0 / p1.a0 == pytest.approx(2 ** (1 / 3), rel=1e-13)
    s1, s2 = mapping.scales(p1.as_dict()), mapping.scales(p2.as_dict())
    assert s2["a_hertz"] / s1["a_hertz"] == pytest.approx(2 ** (1 / 3), rel=1e-13)
    assert s2["a_cr"] == s1["a_cr"]


@settings(max_examples=3, deadline=None)
@given(m=materials, a0=st.floats(1.0, 6.0))
def test_doubling_load_fe_initial_radius(m, a0):
    """The FE's discrete a(0) follows 2^(1/3) up to its (level-0) radius accuracy."""
    p1 = si_for(a0, **m)
    p2 = fr.Parameters(**{**p1.as_dict(), "load": 2 * p1.load})
    a1 = fr.solve(p1, t_end=0.0, level=0).a[0]
    a2 = fr.solve(p2, t_end=0.0, level=0).a[0]
    assert a1 / p1.hertz_radius == pytest.approx(1, abs=FE_HERTZ_RADIUS_L0)
    assert a2 / a1 == pytest.approx(2 ** (1 / 3), rel=2 * FE_HERTZ_RADIUS_L0)


@settings(max_examples=5, deadline=None)
@given(a0=st.floats(0.3, 30.0))
def test_doubling_load_bie_initial_radius(a0):
    r1 = bie_solver.solve(a0=a0, t_end=0.1, dt=0.05)
    r2 = bie_solver.solve(a0=a0 * 2 ** (1 / 3), t_end=0.1, dt=0.05)
    assert r2.a[0] / r1.a[0] == pytest.approx(2 ** (1 / 3), rel=1e-13)
    assert r1.delta0[0] == pytest.approx(1.0, rel=1e-13)


# ------------------------------------------------------------------ zero friction: Hertz
def hertz_pressure(a0, r):
    return 3 / (2 * np.pi * a0**2) * np.sqrt(np.clip(1 - (r / a0) ** 2, 0, None))


@settings(max_examples=6, deadline=None)
@given(a0=st.floats(0.3, 50.0), dt=st.sampled_from([0.01, 0.05, 0.2]))
def test_bie_isothermal_is_hertz_at_every_step(a0, dt):
    res = bie_solver.solve(
        a0=a0, t_end=4 * dt, dt=dt, thermal=False, pressure_times=(2 * dt, 4 * dt)
    )
    np.testing.assert_allclose(res.a, a0, rtol=1e-10)
    np.testing.assert_allclose(res.b, 0.0, atol=0)
    np.testing.assert_allclose(res.delta0, 1.0, rtol=1e-10)
    p0 = 3 / (2 * np.pi * a0**2)
    for tp, (r, p) in res.pressure.items():
        # off the edge: round-off; at the edge sqrt(1 - r/a) turns a 1e-15 radius error
        # into 1e-8 p0, so the edge point only has to be ~0
        inner = r < a0 * (1 - 1e-9)
        assert np.max(np.abs(p - hertz_pressure(a0, r))[inner]) < 1e-10 * p0, tp
        assert np.max(np.abs(p[~inner])) < 1e-6 * p0, tp


@settings(max_examples=3, deadline=None)
@given(m=materials, load=st.floats(1e3, 1e6))
def test_fe_zero_friction_is_hertz_at_every_step(m, load):
    p = fr.Parameters(nu=0.3, load=load, **{**m, "friction": 0.0})
    # r_extra = 2: the radial resolution every heated run gets by default (model.R_EXTRA);
    # the isothermal default drops it, see the xfail below
    res = fr.solve(
        p,
        t_end=1.0,
        level=0,
        dt=0.25,
        pressure_times=[0.5, 1.0],
        temperature_radii=[0.0],
        r_extra=2,
    )
    ah, p0 = p.hertz_radius, 3 * load / (2 * np.pi * p.hertz_radius**2)
    assert len(res.t) == 5
    np.testing.assert_allclose(res.a, res.a[0], rtol=1e-12)  # nothing moves
    np.testing.assert_allclose(res.approach, res.approach[0], rtol=1e-12)
    np.testing.assert_allclose(res.temperature[0.0], 0.0, atol=0)
    np.testing.assert_allclose(res.force, load, rtol=1e-10)
    assert res.a[0] / ah == pytest.approx(1, abs=FE_HERTZ_RADIUS_L0)
    for tp, (r, pr) in res.pressure.items():
        err = np.max(np.abs(pr - load * hertz_pressure(ah, r)))  # unit load -> P
        assert err < FE_HERTZ_PRESSURE_L0 * p0, f"t = {tp}: {err / p0:.3g} p0"


def test_fe_zero_friction_default_mesh_meets_hertz_radius():
    """The isothermal default mesh keeps the radial refinement of the heated runs (it once
    dropped r_extra and missed Hertz by 1.6 % at level 0)."""
    p = fr.Parameters(nu=0.3, load=1e3, **{**STEEL, "friction": 0.0})
    res = fr.solve(p, t_end=1.0, level=0, dt=0.25)
    assert res.a[0] / p.hertz_radius == pytest.approx(1, abs=FE_HERTZ_RADIUS_L0)
