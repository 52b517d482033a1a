"""The paper's scheme (method="paper"): Hertz limit, discrete constraints, the contact rule
against an independent complementarity solve, early-time law, off-axis pressure peak
(a0 = 5), the annular contact of a0 = 10, the stepper, and the regression against the gold
reference (docs/verification.md)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import Bounds, LinearConstraint, milp

import bie_solver
from bie_solver import stepping
from bie_solver.contact_region import solve_contact
from bie_solver.elastic import ring_displacement
from bie_solver.errors import SolverError
from bie_solver.paper import C_T, PaperStepper, paper_options, solve_paper
from bie_solver.thermal_kernels import disp_ring_matrix


def test_constant_is_erratum_4():
    assert C_T == pytest.approx(1.0 / (4.0 * 1.566), rel=1e-15)
    assert 8 * np.pi * C_T == pytest.approx(1.28 * np.pi, rel=3e-3)  # the paper's rounded 1.28 pi


@pytest.mark.parametrize("a0", [0.7, 5.0])
def test_isothermal_limit_is_hertz(a0, hertz_pressure):
    n = 40
    res = bie_solver.solve(
        a0=a0,
        t_end=0.03,
        method="paper",
        dt=0.01,
        rings=n,
        pressure_times=(0.03,),
        thermal=False,
        check=True,
    )
    assert np.all(np.abs(res.a - a0) <= a0 / n + 1e-12), res.a  # within one ring
    assert np.all(res.b == 0.0)
    np.testing.assert_allclose(res.delta0, 1.0, atol=1e-3)
    r, p = res.pressure[0.03]
    w = r * np.gradient(r)
    ph = hertz_pressure(r, a0)
    rel_l2 = np.sqrt(np.sum(w * (p - ph) ** 2) / np.sum(w * ph**2))
    assert rel_l2 < 1e-2, rel_l2
    assert res.stats["equilibrium_residual_max"] < 1e-12


@pytest.fixture(scope="module")
def a0_5():
    return bie_solver.solve(
        a0=5.0,
        t_end=1.2,
        method="paper",
        dt=0.02,
        rings=30,
        pressure_times=(0.4, 1.0),
        temperature_radii=(0.0,),
        check=True,
    )


def test_constraints_hold_at_every_step(a0_5):
    ch = a0_5.stats["checks"]
    assert len(ch["equilibrium"]) == a0_5.stats["steps"] == 60
    assert max(ch["equilibrium"]) < 1e-12  # 2 pi ∫ p s ds = 1
    assert min(ch["p_min"]) >= 0.0  # p >= 0 on every active ring
    assert min(ch["gap_min"]) >= 0.0  # no interpenetration at inactive midpoints
    assert a0_5.stats["radius_iterations"] >= a0_5.stats["steps"]
    assert 1 <= a0_5.stats["radius_iterations_max"] <= 60


def test_radius_is_quantised_to_the_ring_grid(a0_5):
    a = a0_5.a
    assert a[0] == 5.0 and np.all(np.diff(a) <= 1e-12)  # shrinks monotonically here
    # each step's a is n whole rings of its own grid: a_l = a_{l-1} * (m / n) with m integer
    m = 30 * a[1:] / a[:-1]
    np.testing.assert_allclose(m, np.round(m), atol=1e-9)
    assert np.all(np.diff(a0_5.temperature[0.0]) > 0)  # centre heats up


def test_a0_5_peak_off_axis_near_t1_while_disk(a0_5):
    assert np.all(a0_5.b == 0.0)
    r, p = a0_5.pressure[1.0]
    a = a0_5.a[np.argmin(np.abs(a0_5.t - 1.0))]
    assert r[np.argmax(p)] > 0.3 * a
    assert p[0] < 0.97 * p.max()
    r, p = a0_5.pressure[0.4]
    assert np.argmax(p) == 0 or p[0] > 0.99 * p.max()  # still centred earlier


def test_early_time_thermal_term_is_8_pi_cT_t_p():
    """For t << 1 the bulge follows the pressure: c_T ∫∫∫ p Phi = 8 pi c_T t p(r) (1 + O(t^1/2))."""
    times = (0.001, 0.004, 0.016)
    res = solve_paper(
        10.0,
        0.016,
        dt=0.001,
        rings=40,
        pressure_times=times,
        temperature_radii=(),
        thermal=True,
        progress=None,
        thermal_snapshots=True,
    )
    dev = []
    for tp in times:
        r, u = map(np.asarray, res.stats["thermal_term"][tp])
        p = res.pressure[tp][1][: r.size]
        inner = r < 0.75 * 10.0
        ratio = u[inner] / (8 * np.pi * C_T * tp * p[inner])
        dev.append(np.abs(ratio - 1.0).max())
    dev = np.array(dev)
    assert dev[0] < 0.01, dev
    orders = np.log(dev[1:] / dev[:-1]) / np.log(4.0)
    assert np.all((orders > 0.4) & (orders < 0.7)), orders


def _annulus_checks(res):
    on = res.b > 0
    assert on.any(), "no annular contact found"
    t_on = res.t[on]
    assert 3.0 < t_on[0] < 4.0 and 4.0 < t_on[-1] < 5.0, (t_on[0], t_on[-1])
    assert np.all(res.b[res.t < 3.0] == 0.0) and res.b[-1] == 0.0  # a disk before and after
    assert 0.4 < res.b.max() < 1.1
    ch = res.stats["checks"]
    assert min(ch["p_min"]) >= 0.0 and min(ch["gap_min"]) >= 0.0  # incl. the hole's midpoints
    r, p = res.pressure[4.0]
    assert p[0] == 0.0 and p.max() > 0
    hole = r < res.b[np.argmin(np.abs(res.t - 4.0))]
    assert hole.any() and np.all(p[hole] == 0.0)


def test_a0_10_annulus_coarse():
    res = bie_solver.solve(
        a0=10.0, t_end=5.0, method="paper", dt=0.025, rings=16, pressure_times=(4.0,), check=True
    )
    _annulus_checks(res)


@pytest.mark.slow
def test_a0_10_annulus_default_resolution():
    res = bie_solver.solve(
        a0=10.0,
        t_end=5.0,
        method="paper",
        dt=0.01,
        rings=40,
        pressure_times=(4.0,),
        temperature_radii=(0.0,),
        check=True,
    )
    _annulus_checks(res)
    T = res.temperature[0.0]
    stall = (res.t > 3.1) & (res.t < 3.8)
    assert (
        0.045 < T[stall].min() and T[stall].max() < 0.056
    )  # docs/verification.md: stalls near 0.051


# ------------------------------------------------------------------ the contact rule


def _complementarity_by_milp(M, f, w, alpha):
    """The discrete contact problem of one step solved without the paper's rule: find
    ``p >= 0``, ``Delta0`` and a set of active rings with ``gap = M p - alpha Delta0 - f >= 0``,
    ``gap = 0`` on active rings, ``p = 0`` off them and ``w . p = 1``, as a mixed-integer
    feasibility problem (HiGHS through scipy.optimize.milp; binary ``z_i`` = ring ``i``
    active, big-M bounds ``p_i <= z_i / w_i`` from ``w . p = 1`` and
    ``gap_i <= G (1 - z_i)``).  Returns ``(p, Delta0, active)``; HiGHS's feasibility
    tolerance is about 1e-7 of the data."""
    n = len(f)
    big_p = 1.0 / w.min()
    big_g = 10.0 * (np.abs(M).sum(axis=1).max() * big_p + np.abs(f).max() + 1.0)
    one, eye, zero = np.ones((n, 1)), np.eye(n), np.zeros((n, n))
    gap = np.hstack([M, -alpha * one, zero])  # x = (p, Delta0, z): gap + f
    cons = [
        LinearConstraint(gap, f, np.inf),
        LinearConstraint(gap + np.hstack([zero, 0 * one, big_g * eye]), -np.inf, f + big_g),
        LinearConstraint(np.hstack([eye, 0 * one, -big_p * eye]), -np.inf, 0.0),
        LinearConstraint(np.concatenate([w, [0.0], np.zeros(n)])[None, :], 1.0, 1.0),
    ]
    bounds = Bounds(
        np.concatenate([np.zeros(n), [-np.inf], np.zeros(n)]),
        np.concatenate([np.full(n, np.inf), [np.inf], np.ones(n)]),
    )
    out = milp(
        np.zeros(2 * n + 1),
        constraints=cons,
        bounds=bounds,
        integrality=np.concatenate([np.zeros(n + 1), np.ones(n)]),
    )
    assert out.status == 0, out.message
    return out.x[:n], float(out.x[n]), out.x[n + 1 :] > 0.5


def _ring_problem(kind):
    """A small contact problem of the paper scheme: a0 = 5 on 10 rings plus 4 candidates,
    the scheme's own elastic (and thermal) matrices and right-hand sides."""
    a0, n, extra = 5.0, 10, 4
    edges = a0 / n * np.arange(n + extra + 1)
    mids = 0.5 * (edges[1:] + edges[:-1])
    w = np.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    alpha = 3.0 / (8.0 * a0)
    M = ring_displacement(mids[:, None], edges[None, :-1], edges[None, 1:])
    f = -alpha * mids**2 / (2.0 * a0**2)
    if kind == "first thermal step":  # the current interval of dt = 0.05 heats
        M = M - C_T * disp_ring_matrix(mids, edges, 0.0, 0.05)
    elif kind == "centre lifted":  # a central bulge of the surface: an annulus
        f = f - 0.02 * np.exp(-((mids / 1.5) ** 2))
    return M, f, w, alpha, np.arange(n + extra) < n


@pytest.mark.parametrize("kind", ["isothermal", "first thermal step", "centre lifted"])
def test_contact_rule_matches_an_independent_complementarity_solve(kind):
    """The paper's rule (drop negative rings, add interpenetrating midpoints) returns the
    solution of the discrete contact problem that a mixed-integer solver finds without it:
    the same active rings, the same pressures and approach to the solver's tolerance, and
    the constraints hold to round-off."""
    M, f, w, alpha, start = _ring_problem(kind)
    res = solve_contact(M, f, w, alpha, start)
    p_ref, d0_ref, active_ref = _complementarity_by_milp(M, f, w, alpha)
    np.testing.assert_array_equal(res.active, active_ref)
    assert np.abs(res.p - p_ref).max() <= 1e-6 * p_ref.max()
    assert res.delta0 == pytest.approx(d0_ref, rel=1e-6)
    if kind == "centre lifted":
        assert not res.active[0] and res.active[1:10].all()  # an annulus, as built
    scale = np.abs(f).max()
    assert res.p.min() >= 0.0 and abs(w @ res.p - 1.0) < 1e-13
    assert res.gap.min() >= -1e-12 * scale and np.abs(res.gap[res.active]).max() < 1e-12 * scale


@pytest.mark.parametrize(
    "M, f, start",
    [
        # {1} -> gap_2 = -1 < 0, add ring 2 -> p = (2, -1), drop ring 2 -> {1} again
        (np.array([[1.0, 3.0], [0.0, 1.0]]), np.zeros(2), np.array([True, False])),
        (
            np.array(
                [[0.3611, 0.0614, -0.9641], [0.7572, -0.0342, -0.9145], [0.7096, 1.1564, -0.158]]
            ),
            np.array([-0.498, 0.328, -0.6092]),
            np.ones(3, bool),
        ),
    ],
    ids=["2 rings", "3 rings"],
)
def test_chattering_contact_rule_is_named_although_a_region_exists(M, f, start):
    """Non-physical matrices on which the rule and its one-change-at-a-time fallback cycle.
    The problem itself has an admissible region (found by the mixed-integer solve): the
    SolverError is the rule's failure, so it must name the step and the rings it cycled on;
    started on that region, the rule accepts it at once."""
    w = np.ones(len(f))
    p_ref, d0_ref, active_ref = _complementarity_by_milp(M, f, w, 1.0)
    with pytest.raises(SolverError, match=r"chatters at step 7 \(active rings \[") as err:
        solve_contact(M, f, w, 1.0, start, step=7)
    named = str(err.value).split("[")[1].split("]")[0]
    assert named != ", ".join(str(i + 1) for i in np.flatnonzero(active_ref))
    res = solve_contact(M, f, w, 1.0, active_ref, step=7)
    assert res.iterations == 1 and not res.fallback
    np.testing.assert_allclose(res.p, p_ref, atol=1e-7)
    assert res.delta0 == pytest.approx(d0_ref, abs=1e-7)


def test_unknown_option_is_input_error():
    with pytest.raises(bie_solver.InputError, match="unknown option"):
        bie_solver.solve(a0=5.0, t_end=0.1, method="paper", bogus=1)


def test_temperature_skipped_when_not_requested():
    res = bie_solver.solve(a0=5.0, t_end=0.1, method="paper", dt=0.05, rings=8)
    assert res.temperature == {} and res.pressure == {}
    assert res.to_json()["T_center"] is None


def _t_centre_orders(intervals, dts, rings=20):
    T = []
    for dt in dts:
        res = solve_paper(
            5.0, 2.0, dt=dt, rings=rings, temperature_radii=(0.0,), intervals=intervals
        )
        T.append(res.temperature[0.0][-1])
    d = np.abs(np.diff(T))
    return np.log(d[:-1] / d[1:]) / np.log(2.0), T


def test_end_intervals_are_first_order_in_time():
    """The paper's text ([t_{j-1}, t_j] intervals): T(0, t=2) converges like dt^1."""
    orders, T = _t_centre_orders("end", (0.04, 0.02, 0.01))
    assert 0.8 < orders[-1] < 1.3, (orders, T)


@pytest.mark.slow
def test_centred_intervals_are_second_order_in_time():
    """The paper's t_jl^± = (l - j ± 1/2) dt (centred intervals): T(0, t=2) like dt^2,
    and both variants tend to the same limit."""
    orders, T = _t_centre_orders("centred", (0.04, 0.02, 0.01, 0.005))
    assert 1.5 < orders[-1] < 2.6, (orders, T)
    _, T_end = _t_centre_orders("end", (0.01, 0.005))
    richardson_end = 2 * T_end[-1] - T_end[-2]
    assert richardson_end == pytest.approx(T[-1], rel=2e-3)


def test_progress_defaults_and_t0_snapshot(hertz_pressure):
    calls = []
    res = bie_solver.solve(
        a0=5.0,
        t_end=0.05,
        method="paper",
        pressure_times=(0.0, 0.05),
        progress=lambda s, t, a: calls.append((s, t, a)),
    )
    assert res.stats["rings"] == 40 and res.stats["dt"] == pytest.approx(0.01)  # defaults
    assert [c[0] for c in calls] == [1, 2, 3, 4, 5] and calls[-1][1] == pytest.approx(0.05)
    r, p = res.pressure[0.0]  # t = 0: the discrete Hertz solution
    w = r * np.gradient(r)
    ph = hertz_pressure(r, 5.0)
    assert np.sqrt(np.sum(w * (p - ph) ** 2) / np.sum(w * ph**2)) < 1e-2
    json_stats = res.to_json()["stats"]
    assert json_stats["radius_iterations_max"] >= 1 and json_stats["solves"] >= 5


def test_step_cap_and_condition_reported():
    with pytest.raises(bie_solver.InputError, match="dt"):
        bie_solver.solve(a0=5.0, t_end=100.0, dt=1e-7, method="paper")
    res = bie_solver.solve(a0=5.0, t_end=0.1, dt=0.05, rings=10, method="paper")
    assert 1.0 <= res.stats["condition_max"] < 1e8


def test_paper_regions_are_runs_of_active_rings():
    """a0 = 10: the ring-quantised region is an annulus while the centre is open, every
    edge is a ring edge, and the events are the centre opening then closing."""
    res = bie_solver.solve(10.0, 5.0, method="paper", dt=0.05, rings=20)
    assert len(res.regions) == res.t.size
    for reg, a, b in zip(res.regions, res.a, res.b):
        assert reg[-1][1] == a and reg[0][0] == b
    assert [e[1] for e in res.stats["events"]] == ["centre-opens", "centre-closes"]
    t_open = res.stats["events"][0][0]
    assert 3.2 <= t_open <= 3.9 and res.b[round(t_open / 0.05)] > 0


# ------------------------------------------------------------------ the stepper and the loop


def test_paper_stepper_driven_by_hand_gives_what_solve_paper_returns():
    """The stepper contract (bie_solver.stepping): after each step() the level, its time and
    the temperature are those solve_paper stores through stepping.run, to the last bit;
    pressure(r) is the ring pressure (the snapshot at the midpoints, zero outside)."""
    res = solve_paper(5.0, 0.2, dt=0.05, rings=12, temperature_radii=(0.0,), pressure_times=(0.1,))
    st = PaperStepper(5.0, 0.2, 4, paper_options(12, True, {}), True, (0.0,))
    assert (st.n, st.t, st.level.a, st.level.b, st.level.d0) == (0, 0.0, 5.0, 0.0, 1.0)
    for k in range(1, 5):
        st.step()
        lev = st.level
        assert (st.n, st.t) == (k, res.t[k]) and lev.region == res.regions[k]
        assert (lev.a, lev.b, lev.d0) == (res.a[k], res.b[k], res.delta0[k])
        assert st.temperature(np.array([0.0]))[0] == res.temperature[0.0][k]
        if k == 2:
            r, p = lev.snapshot()
            np.testing.assert_array_equal(r, res.pressure[0.1][0])
            np.testing.assert_array_equal(p, res.pressure[0.1][1])
            np.testing.assert_array_equal(lev.pressure(r), p)
            assert lev.pressure(np.array([lev.a * (1 + 1e-12), 50.0])).tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match="temperature radii"):
        st.temperature(np.array([1.0]))


class _LevelK:
    """Level ``k`` of the toy stepper below: a disk of radius ``k + 1``."""

    def __init__(self, k):
        self.k, self.a, self.b, self.d0 = k, k + 1.0, 0.0, 1.0
        self.region = ((0.0, self.a),)

    def pressure(self, r):
        return np.full(np.shape(r), float(self.k))


class _ToyStepper:
    """The smallest stepper of the contract, with or without ``snapshot(tp)``."""

    def __init__(self, with_snapshot):
        self.level, self.t, self.events, self.n = _LevelK(0), 0.0, [], 0
        if with_snapshot:
            self.snapshot = lambda tp: (np.array([tp]), np.array([float(self.n)]))

    def step(self):
        self.n += 1
        self.level = _LevelK(self.n)

    def temperature(self, radii):
        return np.zeros(len(radii))

    def stats(self):
        return {}


@pytest.mark.parametrize("with_snapshot", [False, True])
def test_run_takes_the_nearest_level_and_the_steppers_snapshot(with_snapshot):
    """stepping.run: a pressure time half way between two levels goes to the earlier one
    (0.375 is exactly between 0.25 and 0.5), a time past the end to the last level; a
    stepper's snapshot(tp) replaces the 401 samples of pressure(r)."""
    res = stepping.run(
        _ToyStepper(with_snapshot), "toy", 1.0, 4, 0.25, pressure_times=(0.375, 0.125, 7.0)
    )
    assert list(res.pressure) == [0.125, 0.375, 7.0]  # ascending
    level_of = {tp: int(p[0]) for tp, (_, p) in res.pressure.items()}
    assert level_of == {0.125: 0, 0.375: 1, 7.0: 4}, level_of
    r = res.pressure[0.375][0]
    if with_snapshot:
        assert r.tolist() == [0.375]
    else:
        assert r.size == 401 and r[-1] == 2.0  # [0, a] of level 1


def test_run_ends_at_t_end_to_the_last_bit():
    """With ``t_end`` the last time is ``t_end`` even where ``nsteps * (t_end / nsteps)``
    is not (0.21 / 3 * 3 = 0.20999999999999996)."""
    dt = 0.21 / 3
    assert 3 * dt != 0.21
    assert stepping.run(_ToyStepper(False), "toy", 1.0, 3, dt, t_end=0.21).t[-1] == 0.21
    assert stepping.run(_ToyStepper(False), "toy", 1.0, 3, dt).t[-1] == 3 * dt


# ------------------------------------------------------------------ gold-file regression


def test_regression_paper_a2_error_against_gold_reference(bie_reference_a0_5):
    """Regression against the gold file tests/data/bie_reference_a0_5.json (the converged
    a(t) of a0 = 5 on [0, 3] with a per-time error bound, produced by
    ``python benchmarks/bie_reference.py``: the fast scheme with Richardson extrapolation
    over dt = 0.025, 0.0125, 0.00625 and over 14, 22 basis functions).  The paper scheme
    with 300 steps to t = 2 and its default 40 rings is 0.39% low at t = 2, the number
    docs/methods.md and bie_solver.paper quote; the gold value's own error is 300x smaller."""
    ref = bie_reference_a0_5
    k = int(np.argmin(np.abs(ref["t"] - 2.0)))
    a_ref = ref["a"][k]
    res = solve_paper(5.0, 2.0, dt=2.0 / 300)
    err = res.a[-1] / a_ref - 1.0
    print(f"\npaper a(2) = {res.a[-1]:.10f}, gold {a_ref:.10f}: relative error {err:.4%}")
    assert ref["t"][k] == 2.0 and res.stats["steps"] == 300 and res.stats["rings"] == 40
    assert ref["error_estimate"][k] < abs(err) * a_ref / 300
    assert -0.00395 < err < -0.00385, err
