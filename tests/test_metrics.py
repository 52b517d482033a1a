"""Agreement metrics on synthetic series whose differences are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from comparison.metrics import (
    Series,
    annulus_events,
    common_grid,
    compare,
    linear_slope,
    pressure_pair,
    verdict,
)


def hertz(r, a):
    return np.where(
        r < a, 3 / (2 * np.pi * a**2) * np.sqrt(np.clip(1 - (r / a) ** 2, 0, None)), 0.0
    )


def make(label, dt, t_end=2.0, scale=1.0, b_window=None, shift=0.0, temp=None, p_scale=1.0):
    t = np.linspace(0, t_end, round(t_end / dt) + 1)
    a = (5.0 - 1.7 * t) * scale
    b = np.zeros_like(t)
    if b_window:
        lo, hi = b_window
        b[(t >= lo + shift) & (t < hi + shift)] = 0.5
    T = {0.0: (temp if temp is not None else np.sqrt(t))}
    P = {}
    for tp in (0.5, 1.0):
        r = np.linspace(0, 6, 301)
        P[tp] = (r, p_scale * hertz(r, 5.0 - 1.7 * tp))
    return Series(label, t, a, b, 1 + 0.1 * t, T, P, {"steps": len(t) - 1})


def test_common_grid_is_the_coarser_one_inside_the_overlap():
    t1 = np.linspace(0, 2, 201)
    t2 = np.linspace(0, 1.5, 31)
    g = common_grid(t1, t2)
    np.testing.assert_array_equal(g, t2)
    g = common_grid(t1, np.linspace(0, 3, 1001))  # dt 0.01 vs 0.003: shared every 0.03
    np.testing.assert_allclose(g, np.arange(67) * 0.03, atol=1e-12)
    g = common_grid(t1, np.linspace(0, 3, 751))  # dt 0.01 vs 0.004: shared every 0.02
    assert len(g) == 101
    g = common_grid(t1, np.linspace(0, 3, 977))  # nothing shared but t = 0: the coarser
    np.testing.assert_array_equal(g, t1)


def test_radius_relative_difference_exact():
    ref, test = make("bie", 0.01), make("fem", 0.05, scale=1.03)
    out = compare(ref, test, {"radius_rel": 0.02, "radius_rms_rel": 0.05})
    m = out["metrics"]["radius"]
    assert m["max_rel"] == pytest.approx(0.03, rel=1e-9)
    assert m["rms_rel"] == pytest.approx(0.03, rel=1e-9)
    assert m["grid_points"] == 41
    v = out["verdict"]
    assert v["checks"]["radius_rel"]["pass"] is False
    assert v["checks"]["radius_rel"]["excess"] == pytest.approx(0.5, rel=1e-9)
    assert v["checks"]["radius_rms_rel"]["pass"] is True
    assert v["overall"] == "fail" and v["failed"] == ["radius_rel"]
    assert v["checks"]["radius_rel"]["where"].startswith("t = ")  # constant difference: any t


def test_identical_series_pass_everything():
    ref = make("bie", 0.02, b_window=(0.6, 1.2))
    out = compare(
        ref,
        make("fem", 0.02, b_window=(0.6, 1.2)),
        {
            "radius_rel": 1e-12,
            "inner_radius_abs": 1e-12,
            "temperature_rel": 1e-12,
            "pressure_rel_l2": 1e-12,
            "pressure_peak_rel": 1e-12,
            "approach_abs": 1e-12,
        },
        pressure_times=(0.5, 1.0),
    )
    assert out["verdict"]["overall"] == "pass", out["verdict"]
    assert out["verdict"]["checks"]["annulus_timing"]["pass"] is True


def test_annulus_events_and_timing_within_one_step():
    t = np.linspace(0, 2, 101)
    b = np.where((t >= 0.6) & (t < 1.2), 0.3, 0.0)
    ev = annulus_events(t, b)
    assert [k for k, _ in ev] == ["open", "close"]
    assert ev[0][1] == pytest.approx(0.6) and ev[1][1] == pytest.approx(1.2)
    ref = make("bie", 0.02, b_window=(0.6, 1.2))
    near = compare(ref, make("fem", 0.02, b_window=(0.6, 1.2), shift=0.02), {})
    assert near["metrics"]["inner_radius"]["timing_ok"] is True
    far = compare(ref, make("fem", 0.02, b_window=(0.6, 1.2), shift=0.1), {})
    assert far["metrics"]["inner_radius"]["timing_ok"] is False
    assert far["verdict"]["checks"]["annulus_timing"]["pass"] is False
    assert far["metrics"]["inner_radius"]["max_abs"] == pytest.approx(0.5)
    missing = compare(ref, make("fem", 0.02), {})
    assert missing["verdict"]["checks"]["annulus_timing"]["pass"] is False
    # no annulus anywhere: no timing check at all
    assert (
        "annulus_timing" not in compare(make("x", 0.02), make("y", 0.02), {})["verdict"]["checks"]
    )


def test_temperature_rule_ignores_tiny_values():
    t = np.linspace(0, 2, 201)
    Tref = t**2  # below 5% of its peak (4) for t < 0.447
    Ttest = Tref * 1.01
    Ttest[1:40] = 3 * Tref[1:40]  # wild only where T_ref is tiny
    out = compare(
        make("bie", 0.01, temp=Tref), make("fem", 0.01, temp=Ttest), {"temperature_rel": 0.02}
    )
    m = out["metrics"]["temperature"]
    assert m["max_rel"] == pytest.approx(0.01, rel=1e-9)
    assert m["radii"]["0.0"]["max_abs_over_peak"] > 0.01  # the absolute view sees it
    assert out["verdict"]["checks"]["temperature_rel"]["pass"] is True
    Ttest[50] = 1.5 * Tref[50]  # not tiny: judged
    out = compare(
        make("bie", 0.01, temp=Tref), make("fem", 0.01, temp=Ttest), {"temperature_rel": 0.02}
    )
    assert out["metrics"]["temperature"]["max_rel"] == pytest.approx(0.5, rel=1e-9)
    assert out["metrics"]["temperature"]["radii"]["0.0"]["t_at_max"] == pytest.approx(0.5)
    assert out["verdict"]["checks"]["temperature_rel"]["where"] == "r = 0.0, t = 0.5"
    assert out["verdict"]["overall"] == "fail"


def test_pressure_scaled_profile_exact_and_regrid_consistent():
    out = compare(
        make("bie", 0.02),
        make("fem", 0.02, p_scale=1.04),
        {"pressure_rel_l2": 0.05, "pressure_peak_rel": 0.03},
        pressure_times=(0.5, 1.0),
    )
    m = out["metrics"]["pressure"]
    assert m["max_rel_l2"] == pytest.approx(0.04, rel=1e-9)
    assert m["max_abs_peak_rel"] == pytest.approx(0.04, rel=1e-9)
    assert out["verdict"]["failed"] == ["pressure_peak_rel"]
    # the same Hertz profile sampled on two different grids agrees closely
    r1, r2 = np.linspace(0, 3, 60), np.linspace(0, 2.0, 1000)
    d = pressure_pair(r1, hertz(r1, 2.0), r2, hertz(r2, 2.0))
    assert d["rel_l2"] < 0.02 and abs(d["peak_rel"]) < 1e-3
    # two radii: relative L2 against an independent fine quadrature
    rr = np.linspace(0, 2.0, 200001)
    ref_val = np.sqrt(
        np.trapezoid((hertz(rr, 1.9) - hertz(rr, 2.0)) ** 2 * rr, rr)
        / np.trapezoid(hertz(rr, 2.0) ** 2 * rr, rr)
    )
    d = pressure_pair(r2, hertz(r2, 2.0), r2, hertz(r2, 1.9), n=4001)
    assert d["rel_l2"] == pytest.approx(ref_val, rel=2e-2)


def test_missing_metric_is_reported_not_passed():
    out = compare(make("bie", 0.02), make("fem", 0.02), {"pressure_rel_l2": 0.05})
    c = out["verdict"]["checks"]["pressure_rel_l2"]
    assert c["pass"] is None and "not measured" in c["note"]
    assert out["verdict"]["overall"] == "not judged"
    assert verdict({}, {})["overall"] == "not judged"


def test_linear_slope_of_a_known_law():
    t = np.linspace(0, 3, 151)
    a = np.maximum(5 - 1.7 * t, 1.0)
    s = linear_slope(t, a, a_inf=1.0)
    assert s["slope"] == pytest.approx(-1.7, rel=1e-9)
    assert s["t_window"] <= 2.0 / 1.7 + 1e-9


def test_non_nested_grids_compare_on_shared_levels():
    """Same sqrt-like T sampled with dt = 1/60 and dt = 0.01: no spurious difference."""
    from comparison.metrics import on_grid

    t1, t2 = np.linspace(0, 1, 61), np.linspace(0, 1, 101)
    g = common_grid(t1, t2)
    np.testing.assert_allclose(g, np.linspace(0, 1, 21), atol=1e-12)  # multiples of 0.05
    f = lambda t: np.sqrt(t) * (1 + 0.3 * t)
    ref = Series("bie", t1, 5 - t1, np.zeros_like(t1), None, {0.0: f(t1)})
    test = Series("fem", t2, 5 - t2, np.zeros_like(t2), None, {0.0: f(t2)})
    m = compare(ref, test, {"temperature_rel": 1e-12, "radius_rel": 1e-12})
    assert m["metrics"]["temperature"]["max_rel"] < 1e-12
    assert m["verdict"]["overall"] == "pass"
    # linear interpolation on the coarse grid would have seen about 1% at t = 1/60
    lin = np.interp(t1[1], t2, f(t2))
    assert abs(lin / f(t1[1]) - 1) > 0.01
    # no shared levels: PCHIP interpolation, far below the linear error
    t3 = np.linspace(0, 1, 77)
    assert len(common_grid(t3, t2)) == 77
    y = on_grid(t3, t2, f(t2))
    rel = np.abs(y[1:] - f(t3[1:])) / f(t3[1:])
    lin_rel = np.abs(np.interp(t3[1:], t2, f(t2)) - f(t3[1:])) / f(t3[1:])
    # beyond the first interval (where sqrt(t) defeats any polynomial) 10x better than lines
    assert rel[1:].max() < 0.1 * lin_rel[1:].max()
    np.testing.assert_array_equal(on_grid(t2[::2], t2, f(t2)), f(t2)[::2])  # exact at shared levels


def test_region_metrics_of_an_annulus_agree_with_the_b_metrics():
    """Regions derived from a and b: two implementations of one annulus check agree."""
    ref = make("bie", 0.02, b_window=(0.6, 1.2))
    test = make("fem", 0.02, scale=1.01, b_window=(0.6, 1.2), shift=0.02)
    m = compare(ref, test, {})["metrics"]
    g, ir = m["regions"], m["inner_radius"]
    assert g["edges"]["edge 1 (inner edge of interval 1)"]["max_abs"] == pytest.approx(
        ir["max_abs"]
    )
    assert [e[1] for e in g["events_ref"]] == ["centre-opens", "centre-closes"]
    assert [(p["t_ref"], p["t_test"]) for p in g["event_pairs"]] == [
        (pytest.approx(p["t_ref"]), pytest.approx(p["t_test"])) for p in ir["event_pairs"]
    ]
    assert g["event_max_steps"] == pytest.approx(1.0) and ir["timing_ok"]
    # the outer edge is a: 1% of 5 - 1.7 t, largest at t = 0
    assert g["edges"]["edge 2 (outer edge of interval 1)"]["max_abs"] == pytest.approx(0.05)
    assert g["count_mismatch"] == 0


def test_zero_tolerance_failure_has_a_note_not_a_ratio():
    v = verdict(
        {"regions": {"count_mismatch": 3, "where": {"count_mismatch": "first at t = 1"}}},
        {"region_count": 0},
    )
    c = v["checks"]["region_count"]
    assert c["pass"] is False and c["excess"] is None
    assert c["note"] == "3 where at most 0 is allowed (first at t = 1)"
