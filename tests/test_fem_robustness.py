"""Robustness of the FE reference (issue 6): condition estimates and their bound, the
active-set fallback, the requested time accuracy, mesh-size guard, isothermal resolution."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import scipy.sparse as sp

import fem_reference as fr
from comparison.mapping import parameters_for_a0
from fem_reference import InputError, SolverError, contact, solver
from fem_reference.inputs import DT_LEVEL2
from fem_reference.linalg import Factorised


def prm_for(a0: float) -> fr.Parameters:
    return fr.Parameters(**parameters_for_a0(a0))


# ------------------------------------------------------------------------ conditioning
def test_factorised_condition_estimate_matches_exact_small_matrix():
    """Jacobi-scaled 1-norm estimate against numpy's exact 1-norm condition number."""
    n = 60
    rng = np.random.default_rng(3)
    lap = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    d = sp.diags(10.0 ** rng.uniform(-4, 4, n))  # badly scaled, same scaled matrix
    A = (d @ lap @ d).tocsr()
    f = Factorised(A, np.array([], int), {})
    B = lap.toarray() / 2.0  # D^-1/2 A D^-1/2 of A
    exact = np.linalg.cond(B, 1)
    assert exact / 3 <= f.condition <= exact * (1 + 1e-9), (f.condition, exact)
    assert f.condition == pytest.approx(exact, rel=0.05)


def test_factorised_rejects_what_cholesky_cannot_solve():
    """The sparse Cholesky reads one triangle and needs a positive definite matrix: a
    non-symmetric or an indefinite operator is a SolverError, not a wrong solution; an
    operator whose dofs are all fixed solves to zeros."""
    with pytest.raises(SolverError, match="not symmetric"):
        Factorised(sp.csr_matrix(np.array([[2.0, 1.0], [0.0, 2.0]])), np.array([], int), {})
    with pytest.raises(SolverError, match="factorisation failed"):
        Factorised(sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 1.0]])), np.array([], int), {})
    f = Factorised(sp.eye(3).tocsr(), np.arange(3), {})
    assert np.all(f.solve(np.ones((3, 2))) == 0.0)
    A = sp.csr_matrix(np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]]))
    f = Factorised(A, np.array([2]), {})
    x = f.solve(np.array([1.0, 2.0, 5.0]))
    np.testing.assert_allclose(x, [*np.linalg.solve(A.toarray()[:2, :2], [1.0, 2.0]), 0.0])


def test_contact_condition_is_the_scaled_saddle():
    S = np.array([[2.0, 0.5, 0.1], [0.5, 3.0, 0.2], [0.1, 0.2, 4.0]]) * 1e-9
    act = np.array([True, True, False])
    A = np.array([[2.0, 0.5, -3.0], [0.5, 3.0, -3.0], [3.0, 3.0, 0.0]]) * 1e-9
    assert contact.condition(S, act) == pytest.approx(np.linalg.cond(A), rel=1e-12)


@pytest.fixture(scope="module")
def short_run():
    prm = prm_for(5.0)
    return prm, fr.solve(prm, t_end=0.1 * prm.time_scale, level=0, dt=0.05 * prm.time_scale)


def test_condition_reported(short_run):
    _, res = short_run
    st = res.stats
    assert math.isfinite(st["condition_max"]) and st["condition_max"] >= 1
    assert st["condition_max"] == max(st["condition_contact_max"], st["condition_factorised_max"])
    # measured 4.5e3 (contact) and 8.5e5 (factorisations) at level 0: far below the bound
    assert st["condition_max"] < 1e-4 * solver.CONDITION_BOUND
    assert st["condition_bound"] == solver.CONDITION_BOUND


def test_condition_above_bound_warns(monkeypatch, short_run):
    prm, res = short_run
    # the bound between the measured contact and factorisation estimates: the warning
    # names the factorisation (a real provocation needs r_out ~ 1e9 Hertz radii: 25 s)
    bound = math.sqrt(res.stats["condition_contact_max"] * res.stats["condition_factorised_max"])
    monkeypatch.setattr(solver, "CONDITION_BOUND", bound)
    with pytest.warns(RuntimeWarning, match="condition estimate .* factorisation exceeds") as rec:
        fr.solve(prm, t_end=0.1 * prm.time_scale, level=0, dt=0.05 * prm.time_scale)
    assert len([w for w in rec if "condition" in str(w.message)]) == 1  # once per run


def test_tiny_element_size_is_an_input_error():
    prm = prm_for(5.0)
    with pytest.raises(InputError, match="^h_contact"):
        fr.solve(
            prm,
            t_end=0.1 * prm.time_scale,
            level=0,
            dt=0.05 * prm.time_scale,
            h_contact=1e-6 * prm.hertz_radius,
        )


# -------------------------------------------------------------------------- active set
# SPD, uniquely solvable, and the full primal-dual update cycles on it (test_stress_fem)
S_CHAT = np.array([[1.063, -0.0004, -1.1673], [-0.0004, 1.2006, 0.2842], [-1.1673, 0.2842, 5.0967]])
O_CHAT = np.array([-1.4253, 0.3328, -0.6513])
# indefinite (eigenvalues -0.44, 1.36, 3.56): the one-node-at-a-time fallback cycles too
S_BAD = np.array([[1.187, 0.073, 1.2], [0.073, 1.463, -1.573], [1.2, -1.573, 1.829]])
O_BAD = np.array([-0.02, -1.249, -0.314])


def test_fallback_solves_the_cycling_spd_problem():
    lam, _, _, gap, _ = contact.active_set(
        S_CHAT, O_CHAT, 1.0, np.zeros(3, bool), 7, np.arange(3.0)
    )
    np.testing.assert_allclose(lam, [0.82855562, 0.0, 0.17144438], atol=1e-7)
    assert np.all(lam >= 0) and np.all(gap >= -1e-12) and np.all(lam * gap == 0)
    assert lam.sum() == pytest.approx(1.0, rel=1e-14)


def test_chattering_that_the_fallback_cannot_fix_is_named():
    with pytest.raises(SolverError, match=r"chatters at step 7: nodes \[2\] \(r = 3 m\)"):
        contact.active_set(S_BAD, O_BAD, 1.0, np.zeros(3, bool), 7, np.arange(1.0, 4.0))


# ------------------------------------------------------------------- requested accuracy
def test_dt_too_large_for_rtol_names_dt():
    prm = prm_for(5.0)
    with pytest.raises(
        SolverError,
        match=r"^dt = .* too large for rtol = 0\.001: .* "
        r"observed order 1\.00\); try dt <= ",
    ):
        fr.solve(prm, t_end=1.0 * prm.time_scale, level=0, dt=0.25 * prm.time_scale, rtol=1e-3)


def test_rtol_run_too_short_for_the_companions_names_dt():
    prm = prm_for(5.0)
    with pytest.raises(SolverError, match=r"^dt = .* gives 3 step\(s\); rtol needs at least 4"):
        fr.solve(prm, t_end=0.3 * prm.time_scale, level=0, dt=0.1 * prm.time_scale, rtol=0.5)


def test_dt_error_estimate_stored_and_falls_with_dt():
    prm = prm_for(5.0)
    ts = prm.time_scale
    est = {}
    for dt in (0.25, 0.05):
        res = fr.solve(prm, t_end=1.0 * ts, level=0, dt=dt * ts, rtol=0.5)
        est[dt] = res.stats["dt_error_estimate"]
        assert res.stats["dt_error_order"] == 1.0  # DT_ERROR_ORDER caps it at 1
        assert res.stats["wall_s_error_estimate"] > 0
    assert 0 < est[0.05] < est[0.25] < 0.5, est


def test_dt_error_estimate_is_richardson_on_independent_runs():
    """The estimate equals SAFETY max|a_dt - a_2dt| / ((2^p - 1) max a) with p = 1,
    a_2dt from a separate solve() at 2 dt (the companion reuses the main run's setup; its
    step 2 dt may differ from the separate run's t_end / n by an ulp)."""
    from fem_reference.dterror import SAFETY

    prm = prm_for(5.0)
    ts, dt = prm.time_scale, 0.05 * prm.time_scale
    res = fr.solve(prm, t_end=1.0 * ts, level=0, dt=dt, rtol=0.5)
    coarse = fr.solve(prm, t_end=1.0 * ts, level=0, dt=2 * dt)
    expected = SAFETY * np.max(np.abs(res.a[::2] - coarse.a)) / np.max(res.a)
    assert res.stats["dt_error_estimate"] == pytest.approx(expected, rel=1e-9)


def test_rtol_with_the_default_dt():
    """rtol needs no explicit dt: level 0 takes the default dt 4 DT_LEVEL2 a_cr^2/k."""
    prm = prm_for(5.0)
    res = fr.solve(prm, t_end=1.0 * prm.time_scale, level=0, rtol=0.5)
    steps = math.ceil(1.0 / (4 * DT_LEVEL2) - 1e-9)
    assert res.stats["steps"] == steps
    assert 0 < res.stats["dt_error_estimate"] < 0.5
    dt = re.escape(f"{prm.time_scale / steps:.4g}")
    with pytest.raises(SolverError, match=rf"^dt = {dt} s is too large for rtol = 1e-05"):
        fr.solve(prm, t_end=1.0 * prm.time_scale, level=0, rtol=1e-5)


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"rtol": 0.0}, "rtol"),
        ({"rtol": math.nan}, "rtol"),
        ({"rtol": 1.0}, "rtol"),
        ({"rtol": "tight"}, "rtol"),
    ],
)
def test_bad_rtol_is_an_input_error(kw, name):
    prm = prm_for(5.0)
    args = {"t_end": 1.0 * prm.time_scale, "level": 0, "dt": 0.5 * prm.time_scale, **kw}
    with pytest.raises(InputError, match=f"^{name}"):
        fr.solve(prm, **args)


# -------------------------------------------------------------- isothermal resolution
def test_isothermal_default_keeps_radial_resolution():
    from fem_reference.model import R_EXTRA

    kw = parameters_for_a0(5.0)
    prm = fr.Parameters(**{**kw, "friction": 0.0})
    res = fr.solve(prm, t_end=1.0, level=0, dt=0.5)
    assert res.stats["r_extra"] == R_EXTRA == 2
    # measured 0.04% with the extra bisections (1.6% without)
    assert res.a[0] / prm.hertz_radius == pytest.approx(1, abs=0.005)


# --------------------------------------------------------------------------- progress
def test_progress_is_step_t_a():
    """One convention with bie_solver: progress(step, t [s], a [m]) after every output step
    (the start sub-steps are not reported)."""
    prm = prm_for(5.0)
    ts = prm.time_scale
    calls = []
    res = fr.solve(
        prm,
        t_end=0.1 * ts,
        level=0,
        dt=0.05 * ts,
        progress=lambda *args, **kw: calls.append((args, kw)),
    )
    assert [args for args, _ in calls] == [(1, res.t[1], res.a[1]), (2, res.t[2], res.a[2])]
    assert all(kw == {} for _, kw in calls)


def test_progress_two_argument_callback_is_not_sniffed():
    prm = prm_for(5.0)
    ts = prm.time_scale
    with pytest.raises(TypeError):
        fr.solve(prm, t_end=0.1 * ts, level=0, dt=0.05 * ts, progress=lambda step, n: None)


def test_progress_that_is_not_callable_is_an_input_error():
    prm = prm_for(5.0)
    with pytest.raises(InputError, match="^progress must be a callable, True or None"):
        fr.solve(prm, t_end=0.1 * prm.time_scale, level=0, progress="yes")
