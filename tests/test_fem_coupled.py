"""The coupled problem: a0 = 5 properties, similarity, and the a0 = 10 annulus window."""

from __future__ import annotations

import numpy as np
import pytest

import fem_reference as fr
from comparison.mapping import parameters_for_a0
from comparison.verify import fe_cases
from comparison.verify.case import failures


@pytest.fixture(scope="module")
def run5():
    prm = fr.Parameters(**parameters_for_a0(5.0))
    ts = prm.time_scale
    res = fr.solve(
        prm,
        1.5 * ts,
        level=1,
        temperature_radii=[0.0],
        pressure_times=[0.5 * ts, 1.0 * ts, 1.5 * ts],
    )
    return prm, res


def test_a0_5_radius_decreases_and_stays_positive(run5):
    prm, res = run5
    a = res.a / prm.a_cr
    assert abs(a[0] / 5.0 - 1) < 0.01, a[0]
    assert np.all(a > 0)
    assert np.all(res.b == 0.0)
    # sampled every 0.1 k t/a_cr^2 the radius falls strictly (steps may wiggle by far less)
    every = round(0.1 * prm.time_scale / res.stats["dt_s"])
    assert np.all(np.diff(a[::every]) < 0), np.diff(a[::every])
    assert a[-1] < 0.6 * a[0]


def test_a0_5_pressure_nonnegative_and_equilibrium_every_step(run5):
    prm, res = run5
    assert np.all(np.abs(res.force / prm.load - 1) < 1e-10), np.abs(res.force / prm.load - 1).max()
    assert np.all(res.multiplier_min >= 0.0)
    for t, (r, p) in res.pressure.items():
        assert np.all(p >= 0.0), t
        assert np.all(p[r > 1.05 * np.interp(t, res.t, res.a)] == 0.0), t


def test_a0_5_centre_temperature_rises(run5):
    prm, res = run5
    T = res.temperature[0.0] / prm.T0
    assert T[0] == 0.0
    assert np.all(np.diff(T) > 0)
    assert 0.0 < T[-1] < 1.0
    # elasticity + the start sub-steps' BE and BDF2 + BDF2 at dt (heat.step_plan)
    assert res.stats["factorisations"] == 4
    assert res.stats["step_coefficients"] == 3
    assert res.stats["steps"] == len(res.t) - 1


def test_similarity_two_materials_same_a0():
    """Quite different SI inputs (nu too, which only the scales absorb) with a0 = 3: a(t)
    within 0.5%, on the same time levels, and not trivially isothermal (the dossier's
    case fe-similarity)."""
    res = fe_cases.run_similarity()
    s = res["series"]
    print(f"similarity: {res['quantities'][0]}")
    assert s["a_steel"][-1] < 0.8 * s["a_steel"][0]
    assert not failures(res), failures(res)


@pytest.mark.slow
def test_a0_10_centre_separates_in_a_window():
    """docs/verification.md: annulus from about t = 3.7 to 4.5, inner radius up to 0.64 a_cr near
    4.0.

    Measured at level 1: from 3.71 to 4.50, max b = 0.640 a_cr at t = 4.03.
    """
    prm = fr.Parameters(**parameters_for_a0(10.0))
    ts = prm.time_scale
    res = fr.solve(prm, 5.5 * ts, level=1, temperature_radii=[0.0])
    t, b = res.t / ts, res.b / prm.a_cr
    ann = b > 0
    assert ann.any()
    assert 3.0 < t[ann].min() < 4.0 and 4.0 < t[ann].max() < 5.0, (t[ann].min(), t[ann].max())
    assert 0.5 < b.max() < 0.8 and 3.7 < t[b.argmax()] < 4.3
    assert np.all(b[t < 3.0] == 0) and np.all(b[t > 5.0] == 0)
    assert np.all(res.b < res.a)
    assert np.all(np.abs(res.force / prm.load - 1) < 1e-10)
