"""The FE stepper's cheap forms equal the direct ones: the block-assembled stiffness
against the vector form, the per-coefficient responses ``V_c = A_c^-1 U`` against
``G_c = A_c^-1 H`` computed column by column, one step against its history solve plus
thermal update, the 1-norm contact condition estimate against the exact 1- and 2-norm
condition numbers, and kept contact factors against fresh ones."""

from __future__ import annotations

import math

import numpy as np
import pytest
from skfem import asm

import fem_reference as fr
from comparison.mapping import parameters_for_a0
from fem_reference import contact, elasticity, forms, heat, history_product, model, saddle
from fem_reference.errors import SolverError
from fem_reference.heat import history_vector
from fem_reference.model import default_geometry


@pytest.fixture(scope="module")
def case():
    prm = fr.Parameters(**parameters_for_a0(5.0))
    dt = 0.05 * prm.time_scale
    setup = fr.Setup.build(prm, default_geometry(prm, 5 * dt, 0))
    return prm, dt, setup


@pytest.fixture(scope="module")
def unreached(case):
    """The setup of ``case`` with no thermal reach (every temperature dof free), so that the
    history product's own truncation is what leaves columns out."""
    prm, dt, _ = case
    geo = default_geometry(prm, 5 * dt, 0, thermal_reach=math.inf)
    return prm, dt, fr.Setup.build(prm, geo)


def test_contracted_assembly_equals_the_skfem_forms(case):
    """``elasticity.assemble`` and ``heat.assemble`` (``fem_reference.assembly``: the weak
    forms contracted over the quadrature points) give the matrices of ``skfem.asm`` on the
    vector and scalar forms of ``fem_reference.forms``, on the run's mesh."""
    prm, _, su = case
    disc = su.model.disc
    lame, mu, alpha = prm.lame_lambda, prm.shear_modulus, prm.alpha
    K, Th = elasticity.assemble(disc, lame, mu, alpha)
    M, Kh = heat.assemble(disc, prm.conductivity, prm.diffusivity)
    ub = disc.ubasis  # the vector basis, built on this first read
    reference = [
        (K, asm(forms.elasticity(lame, mu), ub)),
        (Th, asm(forms.thermal_load(lame, mu, alpha), disc.tbasis, ub)),
        (M, asm(forms.heat_capacity(prm.conductivity, prm.diffusivity), disc.tbasis)),
        (Kh, asm(forms.heat_conduction(prm.conductivity), disc.tbasis)),
    ]
    for ours, theirs in reference:
        assert ours.shape == theirs.shape
        assert abs(ours - theirs).max() <= 1e-13 * abs(theirs).max()
    assert abs(K - K.T).max() <= 1e-13 * abs(K).max()


def test_step_matrix_is_the_direct_thermal_response(case):
    """``S_c = C + V_c^T H`` equals ``C + U^T G_c`` with ``G_c`` solved per heated node."""
    prm, dt, su = case
    hs = su.model.heat_solver(1.5 / dt)
    VT = su.thermal_response(hs)
    N = su.model.disc.n_temperature
    H = np.zeros((N, su.nodes.size))
    H[su.nodes, np.arange(su.nodes.size)] = su.heat
    direct = su.C + su.thermal_gap(hs.solve(H))
    S = su.step_matrix(VT)
    thermal = direct - su.C
    assert np.abs(thermal).max() > 1e-3 * np.abs(su.C).max()  # the heat term is not small
    np.testing.assert_allclose(S, direct, rtol=0, atol=1e-12 * np.abs(direct).max())
    assert su.heat[0] == 0.0 and np.all(su.heat[1:] == prm.heating)  # no heat on the axis


def test_a_step_equals_history_solve_plus_update(case):
    """One stepper solve: the gap offset ``V_c^T M h`` is ``U^T T_hist`` of the history
    solve, and ``T^n`` is ``T_hist + G_c lambda`` (the former two-solve form)."""
    prm, dt, su = case
    st = fr.CoupledStepper(su, "bdf2", 5, dt)
    for _ in range(4):  # past the start sub-steps: the plain BDF2 coefficient
        st.step()
    idx = st._next
    ps = st.plan[idx]
    past = [T.copy() for T in st._history.past(ps)]
    hs = su.model.heat_solver(ps.rule.c)
    T_hist = hs.solve(history_vector(su.model.M, ps.rule, past))
    rec = st.step()
    lam = rec.state.lam
    H = np.zeros((su.model.disc.n_temperature, su.nodes.size))
    H[su.nodes, np.arange(su.nodes.size)] = su.heat
    expect_T = T_hist + hs.solve(H @ lam)
    np.testing.assert_allclose(rec.state.T, expect_T, rtol=0, atol=1e-12 * expect_T.max())
    # the gaps of the step follow from the direct offset and the step matrix
    o = su.shape + su.thermal_gap(T_hist)
    S = su.C + su.thermal_gap(hs.solve(H))
    gap = o - rec.state.delta + S @ lam
    inactive = ~rec.state.active
    scale = np.abs(o).max()
    np.testing.assert_allclose(rec.state.gap[inactive], gap[inactive], atol=1e-11 * scale)


def test_truncated_history_product_equals_the_full_one(unreached):
    """The history product leaves out the far columns whose bounded sum is below round-off
    (``history_product``): on a real history vector it reads fewer columns and equals the
    full ``V_c^T (M h)`` to 1e-14 of its largest entry; a zero history reads none.  The
    step matrix built from the reordered columns is the one of the dof order."""
    prm, dt, su = unreached
    st = fr.CoupledStepper(su, "bdf2", 5, dt)
    for _ in range(4):
        st.step()
    ps = st.plan[st._next]
    hs = su.model.heat_solver(ps.rule.c)
    Mh = history_vector(su.model.M, ps.rule, st._history.past(ps))
    VT = su.thermal_response(hs)
    S, prod = su.responses(hs)
    assert np.array_equal(S, su.step_matrix(VT))
    full = VT @ Mh
    got = prod(Mh)
    assert prod.last_kept < 0.9, prod.last_kept  # the truncation is at work
    np.testing.assert_allclose(got, full, rtol=0, atol=1e-14 * np.abs(full).max())
    assert np.all(prod(np.zeros_like(Mh)) == 0.0) and prod.last_kept == 0.0


def test_truncation_leaves_the_run_unchanged(monkeypatch):
    """A run with the truncated history product and one that reads every column (``TAIL =
    0`` drops exact zeros only) agree in a(t) and T(0, t) to round-off."""
    prm = fr.Parameters(**parameters_for_a0(5.0))
    ts = prm.time_scale
    runs = {}
    default = history_product.TAIL
    for tail in (default, 0.0):
        monkeypatch.setattr(history_product, "TAIL", tail)
        runs[tail] = fr.solve(prm, 0.5 * ts, level=0, dt=0.05 * ts, temperature_radii=[0.0])
    cut, full = runs[default], runs[0.0]
    assert cut.stats["history_columns_kept"] < full.stats["history_columns_kept"]
    np.testing.assert_allclose(cut.a, full.a, rtol=1e-12, atol=0)
    T_cut, T_full = cut.temperature[0.0], full.temperature[0.0]
    np.testing.assert_allclose(T_cut, T_full, rtol=0, atol=1e-12 * np.abs(T_full).max())


@pytest.mark.parametrize(("mesh", "kept"), [("tensor", 0.7), ("surface", 0.85)])
def test_thermal_reach_leaves_the_run_unchanged(monkeypatch, mesh, kept):
    """Holding the temperature at zero beyond the thermal reach (``model.THERMAL_REACH``)
    takes dofs out of the heat problem and leaves a(t) and T(0, t) as they are.  Measured
    at a0 = 5, t <= 3 against no reach (tensor mesh): a(t) within 6.9e-12 a_cr at
    level 1 and 3.2e-13 at level 2, T(0, t) within 4.2e-12 and 3.9e-14 of its maximum; at
    level 0 1.2e-7 and 3.8e-8, the level-0 far field's own (see
    docs/fem-mesh.md, "The thermal reach").  The tensor mesh's fine columns run to the far
    boundary, so the reach frees more of its dofs (level 1: 0.47 of them stay) than of the
    surface mesh's, whose far elements are few (0.79)."""
    monkeypatch.setattr(model, "MESH", mesh)
    prm = fr.Parameters(**parameters_for_a0(5.0))
    ts, acr = prm.time_scale, prm.a_cr
    runs, default = {}, model.THERMAL_REACH
    for reach in (default, math.inf):
        monkeypatch.setattr(model, "THERMAL_REACH", reach)
        runs[reach] = fr.solve(prm, 3.0 * ts, level=1, temperature_radii=[0.0])
    cut, full = runs[default], runs[math.inf]
    assert cut.stats["temperature_dofs_free"] < kept * full.stats["temperature_dofs_free"]
    assert cut.stats["history_columns_kept"] < full.stats["history_columns_kept"]
    np.testing.assert_allclose(cut.a / acr, full.a / acr, rtol=0, atol=1e-10)
    T_cut, T_full = cut.temperature[0.0], full.temperature[0.0]
    np.testing.assert_allclose(T_cut, T_full, rtol=0, atol=1e-10 * np.abs(T_full).max())


def test_bordered_contact_solves_leave_the_run_unchanged(monkeypatch):
    """A run whose new active sets are solved on kept factors (``saddle.Bordered``, here
    from 10 active nodes on) and one that factorises every new set agree in a(t), the
    approach and T(0, t) to round-off, with fewer factorisations and a condition estimate
    of the same size."""
    from fem_reference import stepper

    prm = fr.Parameters(**parameters_for_a0(5.0))
    ts, acr = prm.time_scale, prm.a_cr
    monkeypatch.setattr(saddle, "BORDER_MIN_NODES", 10)
    runs, made, default = {}, {}, stepper.MAX_BORDER
    for border in (default, 0):
        monkeypatch.setattr(stepper, "MAX_BORDER", border)
        made[border] = []
        orig = saddle.SaddleFactors._factored

        def counting(self, *args, _orig=orig, _log=made[border]):
            _log.append(1)
            return _orig(self, *args)

        monkeypatch.setattr(saddle.SaddleFactors, "_factored", counting)
        runs[border] = fr.solve(prm, 2.0 * ts, level=1, temperature_radii=[0.0])
        monkeypatch.setattr(saddle.SaddleFactors, "_factored", orig)
    cut, full = runs[default], runs[0]
    assert len(made[default]) < 0.5 * len(made[0])
    np.testing.assert_allclose(cut.a / acr, full.a / acr, rtol=0, atol=1e-11)
    np.testing.assert_allclose(cut.approach, full.approach, rtol=1e-11)
    T_cut, T_full = cut.temperature[0.0], full.temperature[0.0]
    np.testing.assert_allclose(T_cut, T_full, rtol=0, atol=1e-11 * np.abs(T_full).max())
    ratio = cut.stats["condition_contact_max"] / full.stats["condition_contact_max"]
    assert 1 / 3 < ratio < 3, ratio


def test_partial_history_product_bounds_the_rows_it_leaves(unreached):
    """``HistoryProduct.partial``: the rows before ``far`` are the full product's, the rows
    from ``far`` on keep the reference's values within the bound it returns, and
    ``complete`` gives the full product (which becomes the new reference)."""
    prm, dt, su = unreached
    st = fr.CoupledStepper(su, "bdf2", 5, dt)
    for _ in range(3):  # past the start sub-steps
        st.step()
    ps = st.plan[st._next]
    hs = su.model.heat_solver(ps.rule.c)
    _, prod = su.responses(hs)
    Mh0 = history_vector(su.model.M_history, ps.rule, st._history.past(ps))
    prod(Mh0)  # the reference
    st.step()
    ps1 = st.plan[st._next]
    assert ps1.rule == ps.rule  # the same step matrix, a later history
    Mh1 = history_vector(su.model.M_history, ps1.rule, st._history.past(ps1))
    full = prod.VT @ Mh1[prod.order]
    n = full.size
    far = n // 2
    u, error = prod.partial(Mh1, far)
    scale = np.abs(full).max()
    np.testing.assert_allclose(u[:far], full[:far], rtol=0, atol=1e-14 * scale)
    true = np.abs(u[far:] - full[far:])
    assert np.all(true <= error + 1e-14 * scale) and np.any(true > 0)
    assert prod.last_rows == pytest.approx(far / n)
    done = prod.complete(u)
    np.testing.assert_allclose(done, full, rtol=0, atol=1e-14 * scale)
    assert prod.last_rows == 1.0 and np.array_equal(prod.reference[1], done)


def test_rows_left_at_the_reference_leave_the_run_unchanged(monkeypatch):
    """Candidates far beyond the contact keep the history product's reference rows
    (``stepper.HISTORY_GUARD``): the run is the one that computes every row, exactly (they
    never enter the active set's equations), with fewer rows computed."""
    from fem_reference import stepper

    prm = fr.Parameters(**parameters_for_a0(5.0))
    ts = prm.time_scale
    runs, default = {}, stepper.HISTORY_GUARD
    for guard in (default, 10**9):
        monkeypatch.setattr(stepper, "HISTORY_GUARD", guard)
        runs[guard] = fr.solve(prm, 3.0 * ts, level=1, temperature_radii=[0.0])
    cut, full = runs[default], runs[10**9]
    assert cut.stats["history_rows_kept"] < 0.8 and full.stats["history_rows_kept"] == 1.0
    np.testing.assert_array_equal(cut.a, full.a)
    np.testing.assert_array_equal(cut.temperature[0.0], full.temperature[0.0])
    assert cut.regions == full.regions and cut.stats["events"] == full.stats["events"]


def test_rejected_far_rows_are_computed_and_the_run_stays_the_same(monkeypatch):
    """With no guard rows (the bounded rows start next to the edge) many steps fail the
    check and compute their far rows (``HistoryProduct.complete``); the run still equals
    the one that computes every row, to round-off."""
    from fem_reference import stepper

    prm = fr.Parameters(**parameters_for_a0(5.0))
    ts = prm.time_scale
    calls = []
    orig = history_product.HistoryProduct.complete

    def counting(self, u):
        calls.append(1)
        return orig(self, u)

    monkeypatch.setattr(history_product.HistoryProduct, "complete", counting)
    runs = {}
    for guard in (0, 10**9):
        monkeypatch.setattr(stepper, "HISTORY_GUARD", guard)
        runs[guard] = fr.solve(prm, 3.0 * ts, level=1, temperature_radii=[0.0])
    cut, full = runs[0], runs[10**9]
    assert len(calls) > 10  # steps whose bounded rows failed the check
    np.testing.assert_allclose(cut.a, full.a, rtol=1e-12, atol=0)
    T_cut, T_full = cut.temperature[0.0], full.temperature[0.0]
    np.testing.assert_allclose(T_cut, T_full, rtol=0, atol=1e-12 * np.abs(T_full).max())
    assert [len(x) for x in cut.regions] == [len(x) for x in full.regions]
    edges = [np.ravel(x) for x in cut.regions], [np.ravel(x) for x in full.regions]
    np.testing.assert_allclose(np.concatenate(edges[0]), np.concatenate(edges[1]), rtol=1e-12)


def test_bounded_rows_that_close_get_exact_margins(unreached, monkeypatch):
    """A node whose gap the previous level only bounded and which is active now: the
    event log's previous margin there becomes the one of the exact history product
    (``CoupledStepper._exact_previous_margins``)."""
    from fem_reference import stepper

    # level 0 has 56 candidates: 10 guard rows (more than HISTORY_EDGE_ROWS) leave a few
    monkeypatch.setattr(stepper, "HISTORY_GUARD", 10)
    prm, dt, su = unreached
    st = fr.CoupledStepper(su, "bdf2", 6, dt)
    for _ in range(5):
        st.step()
    assert st._bounded_level is not None, "the last level left rows at the reference"
    V, far, u_old, diag, (xo, k) = st._bounded_level
    full = V.VT @ xo  # every row of that level's product (its dropped terms are zero)
    rows = np.arange(far, min(far + 3, u_old.size))
    mu_before = st._log._last[3][rows].copy()
    act = np.zeros_like(st.state.active)
    act[rows] = True
    st._exact_previous_margins(act)
    c = np.abs(diag[rows])
    expected = mu_before - (full[rows] - u_old[rows]) / c
    np.testing.assert_allclose(st._log._last[3][rows], expected, rtol=1e-12, atol=0)
    assert np.any(st._log._last[3][rows] != mu_before)


def test_contact_condition_estimate_against_exact_norms():
    rng = np.random.default_rng(7)
    m = 40
    B = rng.standard_normal((m, m))
    S = (B @ B.T + 0.05 * np.eye(m)) * 1e-9  # SPD compliance [m/N], widely spread spectrum
    act = np.ones(m, bool)
    act[[3, 17]] = False
    A, _ = saddle._saddle(S, act)
    k1, k2 = np.linalg.cond(A, 1), np.linalg.cond(A)
    est = contact.condition_estimate(S, act)
    assert k1 / 3 <= est <= k1 * (1 + 1e-9), (est, k1)
    n = A.shape[0]
    assert k2 / n <= est <= n * k2  # the documented relation to the former 2-norm value
    assert contact.condition(S, act) == pytest.approx(k2, rel=1e-12)
    singular = np.zeros((3, 3))
    assert contact.condition_estimate(singular, np.array([True, True, False])) == np.inf


def test_kept_contact_factors_solve_as_a_fresh_factorisation():
    """``saddle.SaddleFactors``: a kept factorisation gives the fresh solve's result, an
    array under the same key is never served another's factors, the least recently used
    system is the one dropped, and the condition from kept factors is the estimate's."""
    rng = np.random.default_rng(11)
    m = 30
    B = rng.standard_normal((m, m))
    S = (B @ B.T + 0.1 * np.eye(m)) * 1e-9
    r = np.linspace(0.0, 1.0, m)
    o = 1e-6 * (r**2 - 0.3)
    start = r < 0.5
    fresh = contact.active_set(S, o, 1.0, start, 1, r)
    kept = contact.SaddleFactors(size=2)
    first = contact.active_set(S, o, 1.0, start, 1, r, factors=kept, key=1.0)
    made = kept.factorisations
    again = contact.active_set(S, o, 1.0, first[2], 1, r, factors=kept, key=1.0)
    assert kept.factorisations == made  # the final active set's factors were kept
    assert again[4] == 1 and first[4] == fresh[4] > 1
    for x, y, z in zip(fresh[:4], first[:4], again[:4]):  # lam, delta, active, gap
        np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(y, z)
    # another array under the same key and active set: factorised anew, its own solution
    S2 = 2.0 * S
    other = contact.active_set(S2, o, 1.0, first[2], 1, r, factors=kept, key=1.0)
    assert kept.factorisations > made
    np.testing.assert_array_equal(other[0], contact.active_set(S2, o, 1.0, first[2], 1, r)[0])
    # LRU (size 2): A and B kept; A used again; C drops B, the least recently used
    kept = contact.SaddleFactors(size=2)
    a, b = first[2], first[2].copy()
    b[np.nonzero(b)[0][-1]] = False
    A, B, C = (1.0, S, a), (2.0, S2, a), (3.0, S, b)
    for entry in (A, B, A, C):
        kept.get(*entry)
    assert kept.factorisations == 3  # A, B, C; the second A was kept
    kept.get(*A)
    assert kept.factorisations == 3  # A survived C: it was used after B
    kept.get(*B)
    assert kept.factorisations == 4  # B was dropped
    assert kept.condition(1.0, S, first[2]) == contact.condition_estimate(S, first[2])


def test_bordered_contact_system_equals_a_fresh_factorisation(monkeypatch):
    """``saddle.Bordered``: the saddle system of an active set solved on the factors of one
    that differs in a few nodes (added and removed) gives the fresh LU's forces, approach,
    inverse and transposed inverse to round-off, and a condition estimate within the
    estimators' factor 3 of the fresh ``dgecon`` one; a singular new system is an error."""
    monkeypatch.setattr(saddle, "BORDER_MIN_NODES", 10)
    rng = np.random.default_rng(5)
    m = 40
    B = rng.standard_normal((m, m))
    S = (B @ B.T + 0.5 * np.eye(m) + 0.2 * rng.standard_normal((m, m))) * 1e-9  # unsymmetric
    o = 1e-6 * rng.standard_normal(m)
    base_act = np.zeros(m, bool)
    base_act[5:30] = True
    kept = saddle.SaddleFactors(size=4, max_border=6)
    kept.system(1.0, S, base_act)
    assert kept.factorisations == 1
    new = base_act.copy()
    new[[5, 6, 17]] = False  # removed, one of them inside the set
    new[[30, 31, 2]] = True  # added
    system = kept.system(1.0, S, new)
    assert isinstance(system, saddle.Bordered) and kept.factorisations == 1
    fresh = saddle.SaddleFactors().system(None, S, new)
    lam_b, d_b = system.solve(o, 2.0)
    lam_f, d_f = fresh.solve(o, 2.0)
    np.testing.assert_allclose(lam_b, lam_f, rtol=0, atol=1e-10 * np.abs(lam_f).max())
    assert abs(d_b - d_f) <= 1e-10 * abs(d_f)
    A, _ = saddle._saddle_scaled(S, new, system.sc)
    eye = np.eye(A.shape[0])
    np.testing.assert_allclose(system.solve_matrix(eye) @ A, eye, atol=1e-9)
    np.testing.assert_allclose(system.solve_matrix(eye, 1) @ A.T, eye, atol=1e-9)
    exact = np.abs(A).sum(0).max() * np.abs(np.linalg.inv(A)).sum(0).max()
    assert exact / 3 <= system.condition() <= exact * (1 + 1e-9)
    assert system.condition_bound() >= exact
    assert system.condition(below=system.condition_bound()) == system.condition_bound()
    assert kept.system(1.0, S, new) is system  # kept, not built again
    far = np.zeros(m, bool)
    far[20:40] = True  # 15 nodes from the base: more than max_border, a new LU
    assert isinstance(kept.system(1.0, S, far), saddle.Factored) and kept.factorisations == 2
    # a border that makes the new system singular: two added nodes whose rows and columns
    # vanish (both gap rows then read -Delta = -o_j)
    Z = S.copy()
    Z[[30, 31], :] = 0.0
    Z[:, [30, 31]] = 0.0
    k2 = saddle.SaddleFactors(max_border=6)
    k2.system(2.0, Z, base_act)
    with pytest.raises(SolverError, match="singular"):
        k2.system(2.0, Z, new)
