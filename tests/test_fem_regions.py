"""Contact regions of any shape in the FE model: extraction from the active set, the event
classifier, event timing, and real runs whose regions must agree with a and b."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fem_reference as fr
from comparison.mapping import parameters_for_a0
from fem_reference import contact, regions
from fem_reference.errors import SolverError
from fem_reference.regions import Change, classify, event_time, is_region, normalise

E_STAR = 2.3e11  # plane modulus of the synthetic edge data [Pa]


def kinds(changes):
    return [(c.kind, pytest.approx(c.r)) for c in changes]


# ------------------------------------------------------------------------- classifier
def test_moving_edges_are_no_event():
    assert classify(((0.0, 5.0),), ((0.0, 4.7),)) == []
    assert classify(((0.0, 2.0), (3.0, 5.0)), ((0.0, 1.8), (3.2, 4.9))) == []
    assert classify(((1.0, 4.0),), ((0.6, 3.8),)) == []


def test_centre_opens_and_closes():
    assert kinds(classify(((0.0, 5.0),), ((0.7, 4.8),))) == [("centre-opens", 0.0)]
    assert classify(((0.0, 5.0),), ((0.7, 4.8),))[0].span == (0.0, 0.7)
    assert kinds(classify(((0.4, 4.0),), ((0.0, 3.9),))) == [("centre-closes", 0.0)]
    assert classify(((0.4, 4.0),), ((0.0, 3.9),))[0].span == (0.0, 0.4)


def test_ring_separates_in_the_middle_of_the_new_gap():
    ch = classify(((0.0, 6.0),), ((0.0, 2.6), (3.2, 5.6)))
    assert kinds(ch) == [("ring-separates", 2.9)]
    assert ch[0].span == (2.6, 3.2)
    # one interval into three: two separations
    assert kinds(classify(((0.0, 6.0),), ((0.0, 1.0), (2.0, 3.0), (4.0, 6.0)))) == [
        ("ring-separates", 1.5),
        ("ring-separates", 3.5),
    ]


def test_contact_appears_outside_and_in_a_gap():
    assert kinds(classify(((0.0, 3.0),), ((0.0, 2.9), (4.0, 5.0)))) == [("contact-appears", 4.5)]
    ch = classify(((0.0, 1.0), (3.0, 4.0)), ((0.0, 1.0), (1.8, 2.2), (3.0, 4.0)))
    assert kinds(ch) == [("contact-appears", 2.0)] and ch[0].span == (1.8, 2.2)


def test_interval_vanishes_at_its_last_middle():
    assert kinds(classify(((0.5, 1.5), (3.0, 4.0)), ((3.1, 3.9),))) == [("interval-vanishes", 1.0)]
    # the central disk vanishing beside an outer ring also opens the centre
    assert kinds(classify(((0.0, 1.0), (3.0, 4.0)), ((3.1, 3.9),))) == [
        ("centre-opens", 0.0),
        ("interval-vanishes", 0.5),
    ]


def test_merge_in_the_middle_of_the_closed_gap():
    ch = classify(((0.0, 1.0), (1.5, 3.0)), ((0.0, 2.9),))
    assert kinds(ch) == [("merge", 1.25)] and ch[0].span == (1.0, 1.5)
    assert kinds(classify(((0.0, 1.0), (2.0, 3.0), (4.0, 5.0)), ((0.0, 5.0),))) == [
        ("merge", 1.5),
        ("merge", 3.5),
    ]


def test_disk_appearing_on_the_axis_inside_a_hole():
    assert kinds(classify(((2.0, 4.0),), ((0.0, 0.5), (2.0, 4.0)))) == [
        ("centre-closes", 0.0),
        ("contact-appears", 0.25),
    ]


def test_a_gap_closing_and_another_opening_in_one_step():
    assert kinds(classify(((0.0, 1.0), (2.0, 3.0)), ((0.0, 2.5), (2.7, 3.0)))) == [
        ("merge", 1.5),
        ("ring-separates", 2.6),
    ]


def _region(draw_bits, grid):
    """Region from on/off cells of a grid of radii: each run of 'on' cells is an interval."""
    runs = regions.active_runs(np.array(draw_bits, bool))
    return tuple((float(grid[i]), float(grid[j + 1])) for i, j in runs)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.booleans(), min_size=12, max_size=12).filter(any),
    st.lists(st.booleans(), min_size=12, max_size=12).filter(any),
    st.floats(0.0, 0.45),
    st.floats(0.0, 0.45),
)
def test_event_counts_add_up(bits0, bits1, s0, s1):
    """Interval count and centre state follow from the events of any pair of regions."""
    grid0 = np.concatenate([[0.0], np.arange(1, 13) + s0])
    grid1 = np.concatenate([[0.0], np.arange(1, 13) + s1])
    old, new = _region(bits0, grid0), _region(bits1, grid1)
    assert is_region(old) and is_region(new)
    ch = classify(old, new)
    n = {k: sum(c.kind == k for c in ch) for k in regions.KINDS}
    assert len(new) - len(old) == (
        n["contact-appears"] + n["ring-separates"] - n["interval-vanishes"] - n["merge"]
    ), ch
    opened = old[0][0] == 0.0 and new[0][0] > 0.0
    closed = old[0][0] > 0.0 and new[0][0] == 0.0
    assert (n["centre-opens"], n["centre-closes"]) == (int(opened), int(closed)), ch
    assert all(c.span[0] <= c.r <= c.span[1] for c in ch)
    assert [c.r for c in ch] == sorted(c.r for c in ch)
    assert classify(new, new) == []


# ------------------------------------------------------------------------ event times
R = np.linspace(0.0, 1.0, 11)
ACT0 = np.array([1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0], bool)


def test_opening_node_is_timed_by_its_margin_crossing():
    act1 = ACT0.copy()
    act1[[3, 6]] = False  # node 6 opens too, outside the new gap
    mu0 = np.where(ACT0, 3.0, -1.0)
    mu1 = np.where(act1, 3.0, -1.0)
    mu1[6] = -9.0  # it would cross earlier, at s = 0.25
    ch = Change("ring-separates", 0.3, (0.25, 0.35))
    assert event_time(ch, R, 2.0, 3.0, ACT0, act1, mu0, mu1) == pytest.approx(2.75)


def test_first_last_and_innermost_witness():
    act0 = np.zeros(11, bool)
    act0[[0, 1, 8]] = True
    act1 = act0.copy()
    act1[3:7] = True  # four nodes close between t = 0 and 1
    mu0 = np.where(act0, 1.0, -1.0)
    mu0[3:7] = [-1.0, -3.0, -0.25, -1.0]  # crossings at s = 0.5, 0.75, 0.2, 0.5
    mu1 = np.where(act1, 1.0, -1.0)
    span = (0.25, 0.65)
    appear = event_time(Change("contact-appears", 0.45, span), R, 0.0, 1.0, act0, act1, mu0, mu1)
    merge = event_time(Change("merge", 0.45, span), R, 0.0, 1.0, act0, act1, mu0, mu1)
    close = event_time(Change("centre-closes", 0.0, span), R, 0.0, 1.0, act0, act1, mu0, mu1)
    assert (appear, merge, close) == pytest.approx((0.2, 0.75, 0.5))


def test_without_a_witness_the_event_is_at_the_later_level():
    act1 = ACT0.copy()
    act1[0] = False  # only the axis node (margin NaN) switched
    w = 2 * np.pi * R
    mu0 = regions.margin(
        np.where(ACT0, 1.0, 0.0), np.where(ACT0, 0.0, 1e-6), ACT0, np.full(11, 1e-9), w
    )
    mu1 = regions.margin(
        np.where(act1, 1.0, 0.0), np.where(act1, 0.0, 1e-6), act1, np.full(11, 1e-9), w
    )
    assert np.isnan(mu0[0]) and np.isnan(mu1[0])
    ch = Change("centre-opens", 0.0, (0.0, 0.05))
    assert event_time(ch, R, 4.0, 4.5, ACT0, act1, mu0, mu1) == 4.5


def test_margin_is_force_in_contact_and_gap_over_compliance_outside():
    act = np.array([1, 1, 0], bool)
    mu = regions.margin(
        np.array([5.0, 2.0, 0.0]),
        np.array([0.0, 0.0, 3e-6]),
        act,
        np.array([1e-9, 1e-9, 2e-9]),
        np.array([0.0, 1.0, 1.0]),
    )
    assert np.isnan(mu[0])
    np.testing.assert_allclose(mu[1:], [2.0, -1.5e3])


def test_event_log_orders_a_step_in_time():
    """A ring separates (late in the step) at r = 0.35 while contact appears (early) at
    r = 0.9: the log lists the appearance first, each at its margin crossing."""
    log = regions.EventLog(R)
    act0 = ACT0.copy()
    act1 = ACT0.copy()
    act1[3] = False
    act1[9] = True
    mu0 = np.where(act0, 1.0, -1.0)
    mu1 = np.where(act1, 1.0, -1.0)
    mu1[3] = -0.25  # opens at s = 0.8
    mu0[9] = -0.25  # closes at s = 0.2
    log.add(1.0, ((0.0, 0.65),), act0, mu0)
    log.add(2.0, ((0.0, 0.25), (0.35, 0.65), (0.85, 0.95)), act1, mu1)
    assert log.regions == [((0.0, 0.65),), ((0.0, 0.25), (0.35, 0.65), (0.85, 0.95))]
    assert [(k, r) for _, k, r in log.events] == [
        ("contact-appears", pytest.approx(0.9)),
        ("ring-separates", pytest.approx(0.3)),
    ]
    assert [t for t, _, _ in log.events] == pytest.approx([1.2, 1.8])


# ------------------------------------------------------------------- region extraction
def synthetic(active, edge_data=None):
    """Candidate arrays on r = 0, 0.1, ..., 2 m: unit pressure on active nodes, gap 1e-9 m
    on inactive ones (``edge_data`` {node: (p [Pa] or gap [m])} overrides)."""
    r = np.linspace(0.0, 2.0, 21)
    w = 2 * np.pi * r * 0.1
    act = np.zeros(r.size, bool)
    act[list(active)] = True
    p = np.where(act, 1e8, 0.0)
    gap = np.where(act, 0.0, 1e-9)
    for j, v in (edge_data or {}).items():
        (p if act[j] else gap)[j] = v
    return r, p * w, gap, w, act


def test_active_runs():
    act = np.array([1, 1, 0, 0, 1, 0, 1, 1, 1, 0], bool)
    assert regions.active_runs(act) == [(0, 1), (4, 4), (6, 8)]
    assert regions.active_runs(np.zeros(4, bool)) == []
    assert regions.active_runs(np.ones(3, bool)) == [(0, 2)]


def test_several_runs_one_interval_each_with_edges_inside_the_elements():
    r, lam, gap, w, act = synthetic([0, 1, 2, 3, 8, 9, 10, 14, 15])
    reg = contact.region(r, lam, gap, w, act, E_STAR)
    assert is_region(reg) and len(reg) == 3
    assert reg[0][0] == 0.0 and type(reg[0][0]) is float
    for (r_in, r_out), (i, j) in zip(reg[1:], [(8, 10), (14, 15)]):
        assert r[i - 1] < r_in < r[i] and r[j] < r_out < r[j + 1]
    assert r[3] < reg[0][1] < r[4]
    assert contact.edges(r, lam, gap, w, act, E_STAR) == (reg[-1][1], reg[0][0])


def test_edge_of_the_local_solution_is_recovered():
    """p = A sqrt(e - r_J), g = 4 A / (3 E*) (r_{J+1} - e)^(3/2) puts the edge back at e."""
    e, A = 1.03, 4e9
    r, lam, gap, w, act = synthetic(
        range(11), {10: A * np.sqrt(e - 1.0), 11: 4 * A / (3 * E_STAR) * (1.1 - e) ** 1.5}
    )
    reg = contact.region(r, lam, gap, w, act, E_STAR)
    assert reg == ((0.0, pytest.approx(e, rel=1e-12)),)


def test_single_active_node_is_a_narrow_interval_across_its_two_elements():
    r, lam, gap, w, act = synthetic([0, 1, 2, 7])
    reg = contact.region(r, lam, gap, w, act, E_STAR)
    assert len(reg) == 2
    r_in, r_out = reg[1]
    assert r[6] < r_in < r[7] < r_out < r[8]
    # same pressure and the same gaps on both sides, uniform spacing: symmetric edges
    assert r_out - r[7] == pytest.approx(r[7] - r_in, rel=1e-9)
    # a larger gap on the outer side pulls that edge towards the node
    r, lam, gap, w, act = synthetic([0, 1, 2, 7], {8: 1e-7})
    r_in2, r_out2 = contact.region(r, lam, gap, w, act, E_STAR)[1]
    assert r_in2 == r_in and r[7] < r_out2 < r_out


def test_run_touching_the_axis_and_an_annulus():
    r, lam, gap, w, act = synthetic(range(6))
    assert contact.region(r, lam, gap, w, act, E_STAR)[0][0] == 0.0
    r, lam, gap, w, act = synthetic(range(3, 9))
    ((r_in, r_out),) = contact.region(r, lam, gap, w, act, E_STAR)
    assert r[2] < r_in < r[3] and r[8] < r_out < r[9]


def test_zero_gap_between_two_runs_joins_them():
    r, lam, gap, w, act = synthetic([0, 1, 2, 4, 5], {3: 0.0})
    reg = contact.region(r, lam, gap, w, act, E_STAR)
    assert len(reg) == 1 and reg[0][0] == 0.0 and r[5] < reg[0][1] < r[6]


def test_contact_on_the_last_candidate_is_an_error():
    r, lam, gap, w, act = synthetic([18, 19, 20])
    with pytest.raises(SolverError, match="last candidate node"):
        contact.region(r, lam, gap, w, act, E_STAR)


def test_normalise():
    assert normalise([(0.0, 1.0), (1.0, 2.0), (3.0, 4.0)]) == ((0.0, 2.0), (3.0, 4.0))
    assert normalise([(0.0, 0.0), (3.0, 4.0)]) == ((3.0, 4.0),)
    assert normalise([(0.0, 0.0)]) == ((0.0, 0.0),)
    out = normalise([(np.float64(0.0), np.float64(0.5))])
    assert type(out[0][0]) is float and is_region(out)


def test_is_region_rejects_contract_violations():
    assert is_region(((0.0, 1.0), (2.0, 3.0)))
    assert not is_region(((0.0, 1.0), (1.0, 3.0)))  # touching
    assert not is_region(((2.0, 3.0), (0.0, 1.0)))  # not ascending
    assert not is_region(((0.0, np.float64(1.0)),))  # not a Python float
    assert not is_region([(0.0, 1.0)]) and not is_region(())


# ------------------------------------------------------------------------- real runs
def run(a0: float, t_end: float, level: int = 0):
    prm = fr.Parameters(**parameters_for_a0(a0))
    return prm, fr.solve(prm, t_end * prm.time_scale, level=level)


def check_consistent(res):
    """One contract region per level, a and b its outer and inner edges, and the logged
    events exactly the classifier's on consecutive levels, each inside its step."""
    assert len(res.regions) == len(res.t)
    expected = {}
    for n, reg in enumerate(res.regions):
        assert is_region(reg), (n, reg)
        assert res.a[n] == reg[-1][1] and res.b[n] == reg[0][0], n
        if n:
            expected.update(
                {(c.kind, c.r): (res.t[n - 1], res.t[n]) for c in classify(res.regions[n - 1], reg)}
            )
    events = res.stats["events"]
    assert sorted((k, r) for _, k, r in events) == sorted(expected)
    for t, k, r in events:
        t0, t1 = expected[k, r]
        assert t0 <= t <= t1, (t, k, r)
    assert [e[0] for e in events] == sorted(e[0] for e in events)


@pytest.fixture(scope="module")
def run10():
    return run(10.0, 5.5)


def test_a0_10_annulus_opens_and_closes_inside_its_steps(run10):
    prm, res = run10
    check_consistent(res)
    ts = prm.time_scale
    assert [k for _, k, _ in res.stats["events"]] == ["centre-opens", "centre-closes"]
    (t_open, _, _), (t_close, _, _) = res.stats["events"]
    ann = np.nonzero(res.b > 0)[0]
    assert res.t[ann[0] - 1] <= t_open <= res.t[ann[0]]
    assert res.t[ann[-1]] <= t_close <= res.t[ann[-1] + 1]
    assert 3.5 < t_open / ts < 3.9 and 4.3 < t_close / ts < 4.7, (t_open / ts, t_close / ts)
    # the margin interpolation moves the time inside the step, not onto a level
    assert t_open < res.t[ann[0]] and t_close < res.t[ann[-1] + 1]


def test_a0_15_disk_ring_annulus_disk():
    """BIE fast (README): a disk plus a separate outer ring from t ~ 5.3, then an annulus
    near 6.7 that closes into a disk again near 11 (level 0 here, times within 0.3)."""
    prm, res = run(15.0, 12.0)
    check_consistent(res)
    ts, acr = prm.time_scale, prm.a_cr
    ev = [(t / ts, k, r / acr) for t, k, r in res.stats["events"]]
    assert [k for _, k, _ in ev] == [
        "ring-separates",
        "centre-opens",
        "interval-vanishes",
        "centre-closes",
    ], ev
    assert 4.9 < ev[0][0] < 5.6 and 2.0 < ev[0][2] < 4.0, ev
    assert 6.4 < ev[1][0] < 7.0 and ev[1][0] == pytest.approx(ev[2][0], abs=0.1), ev
    assert 10.7 < ev[3][0] < 11.6, ev
    shapes = {len(reg) for reg in res.regions}
    assert shapes == {1, 2}


def test_to_json_is_plain_json(run10):
    prm, res = run10
    doc = json.loads(json.dumps(res.to_json()))
    assert doc["solver"] == "fem" and len(doc["regions"]) == len(doc["t"]) == len(res.t)
    assert doc["a"] == [float(x) for x in res.a] and doc["b"] == [float(x) for x in res.b]
    n = int(np.argmax(res.b))
    assert doc["regions"][n] == [list(iv) for iv in res.regions[n]]
    assert [e[1] for e in doc["events"]] == [e[1] for e in doc["stats"]["events"]]
    assert doc["parameters"]["load"] == prm.load


@pytest.mark.slow
def test_a0_20_two_annuli_then_the_outer_one_vanishes():
    """a0 = 20 to t = 10: a disk, an outer ring from t ~ 6.3, two annuli from ~ 7.5, the
    outer annulus gone by ~ 9.3 (measured: level 0 6.331 / 7.532 / 9.284, level 1 6.343 /
    7.520 / 9.371); the two levels give the same events within 0.15."""
    ev = {}
    for level in (0, 1):
        prm, res = run(20.0, 10.0, level)
        check_consistent(res)
        ts, acr = prm.time_scale, prm.a_cr
        ev[level] = [(t / ts, k, r / acr) for t, k, r in res.stats["events"]]
        two = [n for n, reg in enumerate(res.regions) if len(reg) == 2 and reg[0][0] > 0]
        assert two and 7.3 < res.t[two[0]] / ts < 7.8 and 9.0 < res.t[two[-1]] / ts < 9.6
    assert [k for _, k, _ in ev[1]] == ["ring-separates", "centre-opens", "interval-vanishes"]
    (t_sep, _, r_sep), (t_open, _, _), (t_gone, _, r_gone) = ev[1]
    assert 6.0 < t_sep < 6.7 and 5.0 < r_sep < 7.0, ev[1]
    assert 7.2 < t_open < 7.8 and 9.0 < t_gone < 9.7 and 5.0 < r_gone < 7.0, ev[1]
    assert [k for _, k, _ in ev[0]] == [k for _, k, _ in ev[1]], ev
    assert max(abs(x[0] - y[0]) for x, y in zip(ev[0], ev[1])) < 0.15, ev
