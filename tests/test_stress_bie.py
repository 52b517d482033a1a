"""Stress tests of the integral-equation solver (issue 6, "Solvers under stress").

Stated tolerances (per step, every step of a run):

* load equilibrium ``|2 pi int p r dr - 1| <= EQ_TOL = 1e-10``;
* pressure ``p >= -P_TOL * 3/(2 pi a^2)`` inside the contact, ``P_TOL = 1e-8`` (the
  scheme raises at ``-1e-6``);
* gap ``>= -GAP_TOL * 3/(8 a0)`` outside the contact, ``GAP_TOL = 1e-4`` of the Hertz
  approach (dimensionless displacement unit), for ``rings >= 8``.  Measured with the
  default 14 basis functions: worst ``-5.4e-5`` (a0 = 0.3, first step); ``rings = 8``:
  ``-3.7e-6``; ``rings = 4``: ``-1.7e-3`` (outside the tolerance, see the xfail below);
* ``a``, ``b``, ``Delta0``, ``T`` finite; ``0 <= b < a <= a0``.

Long runs (slow): ``a(t_end)`` within 0.5 % of ``bie_solver.steady_radius(a0)``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import bie_solver
from bie_solver import InputError, SolverError

EQ_TOL = 1e-10
P_TOL = 1e-8
GAP_TOL = 1e-4
SETTLE_TOL = 5e-3


def check_every_step(res, a0):
    """Assert the per-step properties of a fast-scheme result; returns a summary dict."""
    s = res.stats
    n = s["steps"] + 1
    assert res.t.shape == res.a.shape == res.b.shape == res.delta0.shape == (n,)
    for name in ("t", "a", "b", "delta0"):
        v = getattr(res, name)
        assert np.all(np.isfinite(v)), (
            f"{name} not finite at steps {np.flatnonzero(~np.isfinite(v))}"
        )
    for r, T in res.temperature.items():
        assert T.shape == (n,) and np.all(np.isfinite(T)), f"T({r}) not finite"
        assert np.all(T >= -1e-12), f"T({r}) < 0: {T.min():.3g}"
    assert np.all(res.a > 0) and np.all(res.a <= a0 * (1 + 1e-12))
    assert np.all(res.b >= 0) and np.all(res.b < res.a)
    eq = np.asarray(s["per_step_equilibrium_error"])
    pm = np.asarray(s["per_step_min_pressure"])
    gm = np.asarray(s["per_step_min_gap"])
    assert eq.shape == pm.shape == gm.shape == (n,), "per-step diagnostics missing steps"
    assert eq.max() <= EQ_TOL, f"load equilibrium {eq.max():.3g} at step {eq.argmax()}"
    pscale = 3 / (2 * math.pi * res.a**2)
    assert np.all(pm >= -P_TOL * pscale), f"p < 0 at step {np.argmin(pm / pscale)}"
    hz = 3 / (8 * a0)
    assert gm.min() >= -GAP_TOL * hz, (
        f"gap {gm.min() / hz:.3g} x Hertz approach at step {gm.argmin()} (t = "
        f"{res.t[gm.argmin()]:.3g})"
    )
    return {"eq": eq.max(), "pmin": float(np.min(pm / pscale)), "gap": gm.min() / hz}


def snapshot_load(r, p, M):
    """Load of a snapshot ``p(r)`` of the fast scheme, independent of its diagnostics.

    ``p w`` (``w = sqrt(1 - r^2/a^2)``) is an even polynomial in ``w``; fitted exactly
    from the samples, ``2 pi int_0^a p r dr = 2 pi a^2 int_0^1 (p w) dw``.
    """
    a = r[-1]
    inside = r < a
    w = np.sqrt(1 - (r[inside] / a) ** 2)
    y = p[inside] * w
    deg = 2 * (M - 1)
    leg = np.polynomial.legendre.Legendre.fit(
        np.concatenate([-w, w]), np.concatenate([y, y]), deg, domain=[-1, 1]
    )
    return 2 * math.pi * a * a * leg.integ(lbnd=0)(1.0)


# ------------------------------------------------------------------ properties per step
@pytest.mark.parametrize(
    "a0, t_end, dt", [(0.3, 2.0, 0.05), (1.0, 2.0, 0.05), (2.0, 2.0, 0.05), (5.0, 1.5, 0.05)]
)
def test_fast_every_step(a0, t_end, dt):
    res = bie_solver.solve(
        a0=a0, t_end=t_end, dt=dt, pressure_times=(0.5, t_end), temperature_radii=(0.0, 0.5 * a0)
    )
    check_every_step(res, a0)
    # the radius only shrinks for these a0 on this span (no zigzag)
    assert np.all(np.diff(res.a) <= 1e-12 * a0), "a(t) not monotone"
    for tp, (r, p) in res.pressure.items():
        assert np.all(p >= -P_TOL * p.max()), f"snapshot t = {tp}: p < 0"
        assert abs(snapshot_load(r, p, res.stats["rings"]) - 1) < EQ_TOL, (
            f"snapshot t = {tp}: load off"
        )


@pytest.mark.parametrize("a0, t_end", [(1.0, 1.0), (5.0, 1.0), (10.0, 4.2)])
def test_paper_every_step(a0, t_end):
    """The paper scheme's own per-step records (``check=True``), same tolerances; a0 = 10
    runs into the annulus window (t ~ 3.7-4.5)."""
    res = bie_solver.solve(
        a0=a0, t_end=t_end, dt=0.1, rings=20, method="paper", check=True, temperature_radii=(0.0,)
    )
    c = res.stats["checks"]
    n = res.stats["steps"]
    assert all(len(c[k]) == n for k in ("equilibrium", "p_min", "gap_min"))
    for name in ("a", "b", "delta0"):
        assert np.all(np.isfinite(getattr(res, name)))
    assert np.all(np.isfinite(res.temperature[0.0]))
    assert max(c["equilibrium"]) <= EQ_TOL
    assert min(c["p_min"]) >= 0.0
    assert min(c["gap_min"]) >= -GAP_TOL * 3 / (8 * a0), min(c["gap_min"])
    assert np.all(res.b >= 0) and np.all(res.b < res.a)
    if a0 == 10.0:
        assert res.b.max() > 0.3, "the centre never separated"


def test_gap_violation_shrinks_with_rings():
    """The interpenetration is a discretisation error: it must fall as the basis grows."""
    gaps = {}
    for M in (5, 6, 8, 14):
        res = bie_solver.solve(a0=5.0, t_end=1.0, dt=0.1, rings=M)
        gaps[M] = min(res.stats["per_step_min_gap"]) / (3 / 40)
    assert gaps[5] < gaps[6] < gaps[8] <= gaps[14] + 1e-12, gaps
    assert gaps[8] >= -GAP_TOL and gaps[14] >= -GAP_TOL, gaps


def test_coarse_basis_interpenetration_is_reported():
    """rings = 4 interpenetrates by ~1.7e-3 of the Hertz approach: a named SolverError."""
    with pytest.raises(SolverError, match="interpenetration|gap"):
        bie_solver.solve(a0=5.0, t_end=1.0, dt=0.1, rings=4)


# ------------------------------------------------------------------- dt refinement
def test_no_oscillation_growth_under_dt_refinement():
    runs = {
        dt: bie_solver.solve(a0=5.0, t_end=3.0, dt=dt, pressure_times=(1.0, 3.0))
        for dt in (0.2, 0.1, 0.05)
    }
    curv, peaks, a_end = {}, {}, {}
    for dt, r in runs.items():
        assert np.all(np.diff(r.a) <= 1e-12), f"dt = {dt}: a(t) zigzags"
        late = r.t[1:-1] >= 0.5  # away from the initial layer
        curv[dt] = np.max(np.abs(np.diff(r.a, 2)[late])) / dt**2
        peaks[dt] = [
            int(np.sum(np.diff(np.sign(np.diff(p))) != 0))
            for _, (_, p) in sorted(r.pressure.items())
        ]
        a_end[dt] = r.a[-1]
    # a'' on t >= 0.5 converges instead of growing like 1/dt^2
    assert curv[0.05] < 1.5 * curv[0.2], curv
    # p(r) keeps one maximum: refinement adds no wiggles
    assert all(pk == peaks[0.2] for pk in peaks.values()), peaks
    d1, d2 = a_end[0.2] - a_end[0.1], a_end[0.1] - a_end[0.05]
    assert abs(d2) < 0.5 * abs(d1), f"a(3) differences {d1:.3g}, {d2:.3g} do not shrink"


# ------------------------------------------------------------------------- settling
@pytest.mark.parametrize("a0, t_end, dt", [(0.3, 5.0, 0.1), (1.0, 10.0, 0.1)])
def test_settles_to_steady_radius_small_a0(a0, t_end, dt):
    res = bie_solver.solve(a0=a0, t_end=t_end, dt=dt)
    check_every_step(res, a0)
    a_inf = bie_solver.steady_radius(a0)
    rel = abs(res.a[-1] / a_inf - 1)
    assert rel < SETTLE_TOL, f"a0 = {a0}: a({t_end}) = {res.a[-1]:.6g} vs steady {a_inf:.6g}"


@pytest.mark.slow
@pytest.mark.parametrize("a0", [0.3, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0])
def test_settles_to_steady_radius_long_run(a0):
    """a(t) within 0.5 % of the steady radius at t = 50 (for a0 = 5 it needs t ~ 30),
    through the annulus, ring and two-annuli windows of a0 = 10 and 20.  Not a0 = 50: its
    path after t ~ 10 depends on the discretisation (see the next test); at dt = 0.1 one
    version of the far grid settled (a(50) 0.48% above the steady radius), the final one
    keeps an outer ring (a(50) = 7.8), and the regime map's default-step run settles at
    t = 35.95."""
    res = bie_solver.solve(a0=a0, t_end=50.0, dt=0.1, temperature_radii=(0.0,))
    check_every_step(res, a0)
    a_inf = bie_solver.steady_radius(a0)
    assert abs(res.a[-1] / a_inf - 1) < SETTLE_TOL, (res.a[-1], a_inf)
    # settled: the last 10 time units move a by less than the tolerance
    tail = res.a[res.t >= 40.0]
    assert np.ptp(tail) < SETTLE_TOL * a_inf


@pytest.mark.slow
def test_large_a0_amplifies_the_step_error():
    """a0 = 50 is still a disk at t = 10, but the transient amplifies the discretisation
    error by about 4 per unit of time (docs/methods.md, "Defaults, accuracy, failures"):
    dt = 0.1 and 0.05 agree on p(0, t) to 1e-3 of the pressure scale at t = 6 (measured
    1e-4) and differ by more than 1e-2 at t = 10 (measured 3.2e-2)."""
    p0 = {}
    for dt in (0.1, 0.05):
        r = bie_solver.solve(a0=50.0, t_end=10.0, dt=dt, pressure_times=(6.0, 10.0))
        check_every_step(r, 50.0)
        assert r.b[-1] == 0.0 and len(r.regions[-1]) == 1  # a disk throughout
        for t in (6.0, 10.0):
            rr, p = r.pressure[t]
            a = float(np.interp(t, r.t, r.a))
            p0[dt, t] = float(p[np.argmin(rr)]) / (3.0 / (2.0 * math.pi * a * a))
    assert abs(p0[0.1, 6.0] - p0[0.05, 6.0]) < 1e-3, p0
    assert abs(p0[0.1, 10.0] - p0[0.05, 10.0]) > 1e-2, p0


@pytest.mark.slow
@pytest.mark.parametrize("a0", [2.0, 5.0])
def test_dt_ladder_to_1e3_no_oscillation(a0):
    a_at, curv = {}, {}
    for dt in (0.032, 0.016, 0.008, 0.004, 0.002, 0.001):
        r = bie_solver.solve(a0=a0, t_end=1.0, dt=dt)
        check_every_step(r, a0)
        assert np.all(np.diff(r.a) <= 1e-12 * a0)
        late = r.t[1:-1] >= 0.25
        curv[dt] = np.max(np.abs(np.diff(r.a, 2)[late])) / dt**2
        a_at[dt] = r.a[-1]
    assert curv[0.001] < 1.5 * curv[0.032], curv
    # successive differences of a(1) keep shrinking (no error growth at small dt); the
    # rate is the convergence tests' business (measured a0 = 5: ratios 4.8, 1.3, 2.4, 2.4)
    ks = sorted(a_at, reverse=True)
    diffs = [abs(a_at[x] - a_at[y]) for x, y in itertools.pairwise(ks)]
    assert all(d2 < d1 for d1, d2 in itertools.pairwise(diffs)), diffs


@pytest.mark.slow
@pytest.mark.parametrize("rings", [8, 14, 24, 40])
def test_rings_ladder_every_step(rings):
    res = bie_solver.solve(a0=5.0, t_end=3.0, dt=0.05, rings=rings)
    check_every_step(res, 5.0)


# ---------------------------------------------------------------------- failure modes
@pytest.mark.parametrize(
    "kw, name",
    [
        ({"a0": math.nan}, "a0"),
        ({"a0": math.inf}, "a0"),
        ({"a0": -1.0}, "a0"),
        ({"a0": 0.0}, "a0"),
        ({"a0": None}, "a0"),
        ({"a0": "five"}, "a0"),
        ({"t_end": math.nan}, "t_end"),
        ({"t_end": -math.inf}, "t_end"),
        ({"t_end": 0.0}, "t_end"),
        ({"dt": math.nan}, "dt"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -0.1}, "dt"),
        ({"rings": 1}, "rings"),
        ({"rings": 2.5}, "rings"),
        ({"rings": math.nan}, "rings"),
        ({"pressure_times": (math.nan,)}, "pressure_times"),
        ({"pressure_times": (2.0,)}, "pressure_times"),
        ({"temperature_radii": (math.nan,)}, "temperature_radii"),
        ({"temperature_radii": (-1.0,)}, "temperature_radii"),
        ({"method": "nope"}, "method"),
        ({"bogus_option": 1}, "bogus_option"),
    ],
)
def test_bad_input_is_input_error(kw, name):
    args = {"a0": 5.0, "t_end": 1.0, **kw}
    with pytest.raises(InputError) as exc:
        bie_solver.solve(**args)
    msg = str(exc.value)
    assert "\n" not in msg
    if name is not None:
        assert name in msg, msg


def test_string_a0_rejected():
    with pytest.raises(InputError, match="a0"):
        bie_solver.solve(a0="5", t_end=0.1, dt=0.05)


def test_rings_beyond_basis_limit_is_input_error():
    with pytest.raises(InputError, match=r"rings must be in \[2, 80\]"):
        bie_solver.solve(a0=5.0, t_end=0.1, dt=0.05, rings=81)


def test_basis_beyond_forty_functions_is_exact():
    """Beyond 40 functions the spherical Bessel recurrence of the disk transforms would
    overflow; it rescales itself, so j_2k(x) stays at round-off against scipy for 80
    functions, and a 60-function run keeps equilibrium and the 40-function a(t) to the
    scheme's accuracy (measured 7.5e-6 at dt = 0.05)."""
    from scipy import special

    from bie_solver import fast_disk

    x = np.linspace(1.0, 164.0, 400)
    ref = np.stack([special.spherical_jn(2 * k, x) for k in range(80)], axis=1)
    assert np.max(np.abs(fast_disk._sph_even_small(80, x) - ref)) < 1e-13
    r40 = bie_solver.solve(a0=5.0, t_end=0.2, dt=0.05, rings=40)
    r60 = bie_solver.solve(a0=5.0, t_end=0.2, dt=0.05, rings=60)
    assert r60.stats["equilibrium_error"] <= 1e-10
    assert np.max(np.abs(r60.a / r40.a - 1)) < 1e-4


def test_absurd_step_count_is_input_error():
    with pytest.raises(InputError, match="dt"):
        bie_solver.solve(a0=5.0, t_end=100.0, dt=1e-7)


def test_separating_centre_gives_an_annulus():
    """a0 = 10: the centre separates near t = 3.7 (docs/verification.md).  The fast scheme
    follows it as an annulus with p >= 0 everywhere, the hole open at t = 4."""
    res = bie_solver.solve(a0=10.0, t_end=4.2, dt=0.1, pressure_times=(4.0,))
    check_every_step(res, 10.0)
    _r, p = res.pressure[4.0]
    assert np.all(p >= -P_TOL * p.max())
    k = int(np.argmin(abs(res.t - 4.0)))
    assert res.b[k] > 0.3 and len(res.regions[k]) == 1 and res.regions[k][0][0] == res.b[k]
    assert [e[1] for e in res.stats["events"]] == ["centre-opens"]
    assert 3.6 <= res.stats["events"][0][0] <= 3.8


def test_paper_scheme_radius_leaving_the_grid_is_named():
    with pytest.raises(SolverError, match="last candidate ring"):
        bie_solver.solve(a0=5.0, t_end=0.2, dt=0.05, rings=20, method="paper", extra_rings=0)


def test_dt_too_large_for_requested_accuracy():
    with pytest.raises(SolverError, match=r"dt"):
        bie_solver.solve(a0=5.0, t_end=1.0, dt=0.5, rtol=1e-4)


def test_paper_reports_condition_number():
    res = bie_solver.solve(a0=5.0, t_end=0.2, dt=0.05, rings=20, method="paper")
    cond = res.stats["condition_max"]
    assert math.isfinite(cond) and cond >= 1


def test_fast_reports_condition_number():
    res = bie_solver.solve(a0=5.0, t_end=0.2, dt=0.05)
    cond = res.stats["condition_max"]
    assert math.isfinite(cond) and cond >= 1


def test_condition_bound_warning():
    from bie_solver import paper

    bound = paper.CONDITION_BOUND
    assert math.isfinite(bound) and bound > 1
    with pytest.warns(RuntimeWarning, match="condition"):
        bie_solver.solve(
            a0=50.0, t_end=0.1, dt=0.05, rings=40, method="paper", condition_bound=100.0
        )


def _true_error(res, ref):
    """Max relative error of ``res.a`` against a finer run on ``res``'s time levels."""
    step = ref.t[1] - ref.t[0]
    idx = np.rint(res.t / step).astype(int)
    assert np.allclose(ref.t[idx], res.t, rtol=0, atol=1e-9)
    return float(np.max(np.abs(ref.a[idx] - res.a)) / np.max(np.abs(ref.a)))


@pytest.fixture(scope="module")
def reference_a0_5():
    return bie_solver.solve(a0=5.0, t_end=1.0, dt=0.005)


def test_rtol_met_with_margin(reference_a0_5):
    res = bie_solver.solve(a0=5.0, t_end=1.0, dt=0.02, rtol=1e-3)
    assert res.stats["dt_error_estimate"] <= 1e-3
    assert _true_error(res, reference_a0_5) <= 1e-3


def test_rtol_met_means_error_below_rtol(reference_a0_5):
    try:
        res = bie_solver.solve(a0=5.0, t_end=1.0, dt=0.05, rtol=3e-4)
    except SolverError as exc:
        assert "dt" in str(exc)
        return
    assert _true_error(res, reference_a0_5) <= 3e-4
