"""The contact-region type of bie_solver and the fast scheme's event logic (unit level).

The expected events and regions are written out by hand from the definitions in
bie_solver.regions and the local asymptotics of bie_solver.fast_events (docs/methods.md).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bie_solver import fast_events as ev
from bie_solver.fast_checks import LevelCheck
from bie_solver.fast_region import hole_scaling, holes, region_limit
from bie_solver.regions import classify, inner_radius, make_region, outer_radius, topology


def test_make_region_and_derived_radii():
    disk = make_region([2.0], True)
    assert disk == ((0.0, 2.0),) and outer_radius(disk) == 2.0 and inner_radius(disk) == 0.0
    two = make_region([0.5, 1.0, 1.5, 3.0], False)
    assert two == ((0.5, 1.0), (1.5, 3.0)) and inner_radius(two) == 0.5
    assert topology(two) == "2 annuli" and topology(make_region([1, 2, 3], True)) == "disk+1 ring"
    with pytest.raises(ValueError):
        make_region([1.0, 2.0], True)


@pytest.mark.parametrize(
    "before, after, expected",
    [
        (((0.0, 3.0),), ((0.5, 3.0),), [("centre-opens", 0.0)]),
        (((0.5, 3.0),), ((0.0, 3.0),), [("centre-closes", 0.0)]),
        (((0.0, 3.0),), ((0.0, 1.0), (1.4, 3.0)), [("ring-separates", 1.2)]),
        (((0.0, 1.0), (1.4, 3.0)), ((0.0, 3.0),), [("merge", 1.2)]),
        (((0.0, 1.0), (1.4, 3.0)), ((0.2, 1.0), (1.4, 3.0)), [("centre-opens", 0.0)]),
        (
            ((0.0, 0.1), (1.4, 3.0)),
            ((1.4, 3.0),),
            [("centre-opens", 0.0), ("interval-vanishes", 0.05)],
        ),
        (((0.2, 0.4), (1.4, 3.0)), ((1.4, 3.0),), [("interval-vanishes", 0.3)]),
        (((0.0, 1.0),), ((0.0, 1.0), (2.0, 2.2)), [("contact-appears", 2.1)]),
        (
            ((0.5, 1.0),),
            ((0.0, 0.1), (0.5, 1.0)),
            [("centre-closes", 0.0), ("contact-appears", 0.05)],
        ),
        (((0.0, 3.0),), ((0.0, 3.1),), []),
    ],
)
def test_classify_every_kind(before, after, expected):
    got = classify(before, after)
    assert [k for k, _ in got] == [k for k, _ in expected]
    for (_, r), (_, r_exp) in zip(got, expected):
        assert r == pytest.approx(r_exp)


def test_two_annuli_from_an_annulus_splitting():
    got = classify(((0.4, 5.0),), ((0.4, 2.0), (2.6, 5.0)))
    assert got == [("ring-separates", pytest.approx(2.3))]


def test_holes_and_scaling_remove_the_trivial_root():
    x = np.array([0.2, 1.0, 1.3, 2.0])  # two annuli
    assert holes(False, x) == [(0.0, 0.2), (1.0, 1.3)]
    g = hole_scaling(False, x)
    assert g == pytest.approx([1 / 0.2, 1 / math.sqrt(0.3), 1 / math.sqrt(0.3), 1.0])
    assert hole_scaling(True, np.array([2.0])) == pytest.approx([1.0])  # a lone disk
    # the limiter keeps edges ordered: no edge crosses half its neighbour's distance
    lim = region_limit(x, np.array([-0.5, 0.0, 0.0, 0.0]))
    assert 0.2 + lim * -0.5 == pytest.approx(0.1)


def _check(p_samples, gap_r=(), gap=()):
    return LevelCheck(
        0.0, 0.0, 0.0, 0.0, p_samples, np.asarray(gap_r, float), np.asarray(gap, float)
    )


def test_centre_opening_starts_from_the_penny_asymptotics():
    """p = -e + c r^2/2 near the axis: the smooth-edge hole has b^2 = 3 e / c."""
    e, c = 1e-3, 0.02
    r = np.linspace(0.0, 3.0, 601)
    p = -e + c * r**2 / 2
    v = ev.find_violation(_check([(r, p)]), 1e-6, 1e-6)
    assert (
        v.what == "pressure"
        and v.lo == 0.0
        and v.hi == pytest.approx(math.sqrt(2 * e / c), rel=1e-4)
    )
    trial = ev.Trial(True, np.array([3.0]), [ev.Track([3.0], [1.0])])
    new, kind, r0 = ev.open_separation(trial, v, 1.0)
    assert kind == "centre-opens" and r0 == 0.0 and not new.central
    assert new.x[0] == pytest.approx(math.sqrt(3 * e / c), rel=1e-3)
    assert new.tracks[0].birth == (1.0, 0.0) and new.tracks[1] is trial.tracks[0]


def test_ring_separation_starts_from_the_plane_asymptotics():
    """p = -e + c (r - 2)^2/2 inside a disk: the gap half-width is sqrt(4 e / c)."""
    e, c = 1e-4, 0.05
    r = np.linspace(0.0, 3.0, 3001)
    p = -e + c * (r - 2.0) ** 2 / 2
    p[r < 1] = 1.0  # positive near the axis
    v = ev.find_violation(_check([(r, p)]), 1e-6, 1e-6)
    new, kind, r0 = ev.open_separation(ev.Trial(True, np.array([3.0]), [ev.Track()]), v, 2.0)
    assert kind == "ring-separates" and r0 == pytest.approx(2.0, abs=1e-3)
    half = math.sqrt(4 * e / c)
    assert new.x == pytest.approx([2.0 - half, 2.0 + half, 3.0], abs=2e-3)
    assert new.central and new.K == 2


def test_a_newborn_hole_gets_wider_starts_and_an_old_one_none():
    """When the asymptotic start of a hole born in this step does not converge, the edge
    search is restarted with the hole widened (REOPEN_FACTORS), within the bounds of
    open_separation; holes with an accepted edge, and new contacts, get no such starts."""
    born, old = ev.Track(birth=(7.5, 0.0)), ev.Track([4.3], [7.4])
    centre = ev.Trial(False, np.array([0.04, 4.3]), [born, old])
    starts = ev.wider_starts(centre)
    assert [y[0] for y in starts] == pytest.approx([0.08, 0.16, 0.32])
    assert all(y[1] == 4.3 for y in starts)
    late = ev.Trial(False, np.array([2.0, 4.3]), [born, old])  # bounded by 0.7 x 4.3
    assert [y[0] for y in ev.wider_starts(late)] == pytest.approx([3.01])
    t1, t2 = ev.Track(birth=(7.5, 2.0)), ev.Track(birth=(7.5, 2.0))
    ring = ev.Trial(True, np.array([1.9, 2.1, 3.0]), [t1, t2, old])
    lo, hi = zip(*[(y[0], y[1]) for y in ev.wider_starts(ring)])
    assert lo == pytest.approx([1.8, 1.6, 1.2]) and hi == pytest.approx([2.2, 2.4, 2.7])
    assert ev.wider_starts(ev.Trial(False, np.array([0.04, 4.3]), [old, old])) == []
    inside = ev.Trial(True, np.array([0.5, 1.0, 1.2, 4.3]), [old, t1, t2, old])  # in a hole
    in_centre = ev.Trial(False, np.array([0.1, 0.2, 0.5, 4.3]), [t1, t2, old, old])
    assert ev.wider_starts(inside) == [] and ev.wider_starts(in_centre) == []


def test_negative_pressure_at_an_inner_edge_closes_a_closing_hole():
    """The hole (0, 0.3) narrowed over the last levels: the centre closes."""
    r = np.linspace(0.3, 3.0, 200)
    p = np.where(r < 0.4, -1e-3, 1e-2)
    v = ev.find_violation(_check([(r, p)]), 1e-6, 1e-6)
    assert v.at_left and not v.at_right
    tracks = [ev.Track([0.35, 0.3], [1.0, 1.1]), ev.Track([3.1, 3.0], [1.0, 1.1])]
    new, kind, _ = ev.open_separation(ev.Trial(False, np.array([0.3, 3.0]), tracks), v, 4.5)
    assert kind == "centre-closes" and new.central and new.x == pytest.approx([3.0])


def test_negative_pressure_at_the_edge_of_an_opening_hole_widens_it():
    """A hole born in this step whose smooth-edge root still pulls next to its edge is
    widened past the negative zone (same topology, not an event)."""
    r = np.linspace(0.3, 3.0, 200)
    p = np.where(r < 0.4, -1e-3, 1e-2)
    v = ev.find_violation(_check([(r, p)]), 1e-6, 1e-6)
    tracks = [ev.Track(birth=(4.4, 0.0)), ev.Track([3.1], [4.3])]
    new, kind, _ = ev.open_separation(ev.Trial(False, np.array([0.3, 3.0]), tracks), v, 4.4)
    assert kind == "widen" and not new.central and new.x[0] > v.hi and new.x[1] == 3.0


def test_new_contact_in_a_hole_and_on_the_axis():
    trial = ev.Trial(False, np.array([1.0, 3.0]), [ev.Track(), ev.Track()])
    v = ev.Violation("gap", 0, 0.0, 0.2, -1e-5, 0.0)
    new, kind, r0 = ev.open_contact(trial, v, 5.0)
    assert kind == "contact-appears" and r0 == 0.0 and new.central
    assert new.x == pytest.approx([0.2, 1.0, 3.0])
    v = ev.Violation("gap", 0, 3.5, 3.7, -1e-5, 3.6)
    new, _, r0 = ev.open_contact(trial, v, 5.0)
    assert r0 == pytest.approx(3.6) and new.x == pytest.approx([1.0, 3.0, 3.5, 3.7])


def test_features_and_removal():
    t = ev.Trial(True, np.array([1.0, 1.5, 3.0]), [ev.Track(), ev.Track(), ev.Track()])
    assert ev.features(t) == [("interval", -1, 0), ("hole", 0, 1), ("interval", 1, 2)]
    new, kind, r = ev.remove_feature(t, "interval", -1, 0)
    assert kind == "interval-vanishes" and not new.central and new.x == pytest.approx([1.5, 3.0])
    new, kind, r = ev.remove_feature(t, "hole", 0, 1)
    assert kind == "merge" and r == pytest.approx(1.25) and new.x == pytest.approx([3.0])


def test_collapse_is_located_on_the_square_width():
    """A hole whose square width falls linearly reaches zero 0.5 steps into the next."""
    t = ev.Trial(False, np.array([0.1, 3.0]), [ev.Track(), ev.Track()])
    older, prev = np.array([math.sqrt(0.03), 3.0]), np.array([math.sqrt(0.01), 3.0])
    out = ev.collapsing(t, prev, older, t.x)
    assert len(out) == 1
    frac, kind, i, j = out[0]
    assert (kind, i, j) == ("hole", -1, 0) and frac == pytest.approx(0.5)


def test_crossing_interpolates_inside_the_step():
    assert ev.crossing(1.0, 2e-3, 1.1, -2e-3) == pytest.approx(1.05)
    assert ev.crossing(1.0, -1.0, 1.1, -2.0) == 1.0  # already violated at the start


def _fail_once_at(stepper, n_fail: int):
    """Make the stepper's step ``n_fail`` unresolved on its first attempt only (after it
    has written a trial of that level, as a real failed attempt does)."""
    from bie_solver.fast_stepper import _Unresolved

    real, calls = stepper._step, []

    def flaky():
        if stepper.n + 1 == n_fail and not calls:
            calls.append(stepper.M)
            # what a failed attempt writes: a trial of level n in the history transforms
            stepper.hist.store(n_fail, stepper.level)
            raise _Unresolved("fast: the contact region cycles (forced)")
        real()

    stepper._step = flaky
    return calls


def test_unresolved_step_is_retried_with_a_larger_basis_when_rings_is_free():
    """rings=None: the step is solved again with RING_INCREMENT more functions, the run
    keeps them and records [t, rings]; the failed attempt leaves no trace in the levels
    (the run equals one that had the larger basis from that step on)."""
    from bie_solver import fast

    st, nsteps, dt = fast.make_stepper(5.0, 0.5, 0.05, None)
    M0 = st.M
    calls = _fail_once_at(st, 4)
    for _ in range(nsteps):
        st.step()
    assert calls == [M0]
    assert st.M == M0 + fast.RING_INCREMENT
    assert st.stats()["ring_increases"] == [[4 * dt, M0 + fast.RING_INCREMENT]]
    ref, _, _ = fast.make_stepper(5.0, 0.5, 0.05, None)
    for k in range(nsteps):
        if k == 3:
            ref.use_basis(ref.M + fast.RING_INCREMENT)
        ref.step()
    assert st.level.edges[-1] == ref.level.edges[-1]


def test_unresolved_step_raises_when_rings_is_given():
    """An explicit rings is never changed (a ladder in the basis size keeps its meaning)."""
    from bie_solver import fast
    from bie_solver.errors import SolverError

    st, nsteps, _ = fast.make_stepper(5.0, 0.5, 0.05, 14)
    _fail_once_at(st, 2)
    st.step()
    with pytest.raises(SolverError, match="cycles"):
        st.step()
    assert st.M == 14 and st.stats()["ring_increases"] == []
