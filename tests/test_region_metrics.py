"""Contact regions of any shape: metrics, fallback, JSON, validator, figure, scenes.

Synthetic series follow the a0 = 15 story (physics measured by the fast scheme): a disk,
a separated ring from t = 5.3, the inner disk lost at t = 6.7 (an annulus), a disk again
from t = 11. Their differences are put in by construction, so every expected number below
is known without the code under test.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from comparison import mapping
from comparison.errors import SceneError
from comparison.metrics import (
    Series,
    check_region,
    compare,
    edge_name,
    regions_from_radii,
    regions_on_grid,
    transition,
)
from comparison.scenes import TOLERANCE_KEYS, parse_scene, resolve_scene, shipped_scenes

#: topology switch times of the synthetic story [k t/a_cr^2]
T_RING, T_ANNULUS, T_DISK = 5.3, 6.7, 11.0
TIGHT = {"region_count": 0, "edge_abs": 1e-12, "event_time_steps": 1.0}


def story(label, dt, t_end=12.0, shift=0.0, d_a=0.0, d_gap=(0.0, 0.0), d_b=0.0, extra=None):
    """Series with the a0 = 15 topology; switch times moved by ``shift`` (the events are
    timed inside the step, as the FE times them; the region switches at the next level),
    edges offset by the given constants [a_cr]; ``extra = (t0, t1)`` adds an outer ring
    in that window (with its contact-appears / interval-vanishes events)."""
    t = np.linspace(0.0, t_end, round(t_end / dt) + 1)
    a = 15.0 * np.exp(-t / 4.0) + 1.0 + d_a
    regions = []
    for ti, ai in zip(t, a):
        if ti < T_RING + shift:
            reg = ((0.0, ai),)
        elif ti < T_ANNULUS + shift:
            reg = ((0.0, 2.6 + d_gap[0]), (3.3 + d_gap[1], ai))
        elif ti < T_DISK + shift:
            reg = ((0.4 + d_b, ai),)
        else:
            reg = ((0.0, ai),)
        if extra and extra[0] <= ti < extra[1]:
            reg = reg + ((ai + 1.0, ai + 1.5),)
        regions.append(reg)
    events = [
        (T_RING + shift, "ring-separates", 2.95),
        (T_ANNULUS + shift, "centre-opens", 0.0),
        (T_ANNULUS + shift, "interval-vanishes", 1.3),
        (T_DISK + shift, "centre-closes", 0.0),
    ]
    if extra:
        events += [(extra[0], "contact-appears", 9.0), (extra[1], "interval-vanishes", 9.0)]
    return Series(
        label,
        t,
        a,
        np.array([r[0][0] for r in regions]),
        regions=regions,
        stats={"events": sorted(events)},
    )


def test_identical_regions_pass_and_are_judged():
    out = compare(story("bie", 0.05), story("fem", 0.05), TIGHT)
    g = out["metrics"]["regions"]
    assert g["count_mismatch"] == 0 and g["first_mismatch"] is None
    assert g["edge_max_abs"] == 0.0 and g["sequence_ok"] and g["event_max_steps"] == 0.0
    assert set(g["edges"]) == {edge_name(k) for k in range(4)}
    assert out["verdict"]["overall"] == "pass"
    assert {"region_count", "edge_abs", "event_time_steps"} <= set(out["verdict"]["checks"])


def test_edge_names():
    assert edge_name(0) == "edge 1 (inner edge of interval 1)"
    assert edge_name(1) == "edge 2 (outer edge of interval 1)"
    assert edge_name(3) == "edge 4 (outer edge of interval 2)"


def test_edge_differences_match_the_offsets_put_in():
    ref = story("bie", 0.05)
    test = story("fem", 0.05, d_a=0.03, d_gap=(-0.02, 0.015), d_b=0.04)
    g = compare(ref, test, {})["metrics"]["regions"]
    e = {k: v["max_abs"] for k, v in g["edges"].items()}
    # edge 1: r_in, 0 on a disk, b during the annulus; edge 2: a on one interval, the gap's
    # inner edge on two; edges 3, 4: the gap's outer edge and a on two intervals
    assert e[edge_name(0)] == pytest.approx(0.04, abs=1e-12)
    assert e[edge_name(1)] == pytest.approx(0.03, abs=1e-12)
    assert e[edge_name(2)] == pytest.approx(0.015, abs=1e-12)
    assert e[edge_name(3)] == pytest.approx(0.03, abs=1e-12)
    assert g["edge_max_abs"] == pytest.approx(0.04, abs=1e-12)
    assert g["edges"][edge_name(0)]["t_at_max"] >= T_ANNULUS
    n_two = int(np.sum((ref.t >= T_RING) & (ref.t < T_ANNULUS)))
    assert g["edges"][edge_name(3)]["levels"] == n_two
    v = compare(ref, test, {"edge_abs": 0.02})["verdict"]["checks"]["edge_abs"]
    assert v["pass"] is False and v["excess"] == pytest.approx(1.0, rel=1e-9)
    assert v["where"].startswith("edge 1 (inner edge of interval 1), t = ")


def test_edge_difference_next_to_an_event_is_flagged():
    """An inner edge born at the event: 0.2 off at the first level after it, 0.01 later."""
    ref = story("bie", 0.05)
    test = story("fem", 0.05)
    i = int(np.searchsorted(test.t, T_ANNULUS - 1e-9))
    test.regions[i] = ((0.6, test.regions[i][0][1]),)
    for j in range(i + 1, len(test.t)):
        if test.t[j] < T_DISK:
            test.regions[j] = ((0.41, test.regions[j][0][1]),)
    out = compare(ref, test, {"edge_abs": 0.1})
    g = out["metrics"]["regions"]
    assert g["edge_max_abs"] == pytest.approx(0.2, abs=1e-12)
    assert g["edge_max_abs_away"] == pytest.approx(0.01, abs=1e-12)
    c = out["verdict"]["checks"]["edge_abs"]
    assert c["pass"] is False and "within one step of an event; away from events 0.01" in c["where"]


def test_edges_on_nested_grids_are_exact_at_shared_levels():
    g = compare(story("bie", 0.01), story("fem", 0.05, d_a=0.03), {})["metrics"]["regions"]
    assert g["edge_max_abs"] == pytest.approx(0.03, abs=1e-12)
    assert g["count_mismatch"] == 0 and g["event_max_steps"] == pytest.approx(0.0, abs=1e-9)


def test_count_disagreement_is_counted_away_from_events():
    """An extra outer ring in the FE for 2.0 <= t < 2.5 (dt 0.05): ten levels differ, of
    which those within one step of its two events (2.0, 2.05 and 2.45) are not judged."""
    ref, test = story("bie", 0.05), story("fem", 0.05, extra=(2.0, 2.5))
    out = compare(ref, test, TIGHT)
    g = out["metrics"]["regions"]
    assert g["count_mismatch"] == 7
    assert g["first_mismatch"] == {"t": pytest.approx(2.1), "count_ref": 1, "count_test": 2}
    c = out["verdict"]["checks"]["region_count"]
    assert c["pass"] is False and c["excess"] is None
    assert "7 where at most 0 is allowed" in c["note"] and "t = 2.1" in c["note"]
    # the unmatched events: the sequences differ, whatever their times
    assert not g["sequence_ok"] and g["event_max_steps"] == float("inf")
    e = out["verdict"]["checks"]["event_time_steps"]
    assert e["pass"] is False and "event sequences differ" in e["where"]
    assert compare(ref, test, {"region_count": 7})["verdict"]["checks"]["region_count"]["pass"]


@pytest.mark.parametrize("steps, ok", [(0.5, True), (2.0, False)])
def test_event_offset_in_steps(steps, ok):
    dt = 0.05
    ref, test = story("bie", dt), story("fem", dt, shift=steps * dt)
    out = compare(ref, test, TIGHT)
    g = out["metrics"]["regions"]
    assert g["sequence_ok"] and len(g["event_pairs"]) == 4
    assert g["event_max_steps"] == pytest.approx(steps, rel=1e-6)
    assert g["event_max_dt"] == pytest.approx(steps * dt, rel=1e-6)
    c = out["verdict"]["checks"]["event_time_steps"]
    assert c["pass"] is ok
    if not ok:
        assert c["excess"] == pytest.approx(steps - 1.0, rel=1e-6)
    # the count check forgives the levels within one step of each solver's events, so a
    # two-step offset shows in the event check alone
    assert g["count_mismatch"] == 0


def test_event_kinds_must_match_in_order():
    ref = story("bie", 0.05)
    test = story("fem", 0.05)
    test.events = [(t, "merge" if k == "ring-separates" else k, r) for t, k, r in test.events]
    g = compare(ref, test, {})["metrics"]["regions"]
    assert not g["sequence_ok"] and g["event_max_steps"] == float("inf")
    assert g["event_pairs"][0]["kind_test"] == "merge"


def test_events_of_one_step_are_compared_by_kind_not_listing_order():
    """One solver lists a step's two events by name, the other by time inside the step."""
    ref, test = story("bie", 0.05), story("fem", 0.05)
    i = [k for _, k, _ in ref.events].index("centre-opens")
    ref.events[i : i + 2] = [
        (T_ANNULUS + 0.01, "interval-vanishes", 1.3),
        (T_ANNULUS + 0.02, "centre-opens", 0.0),
    ]
    g = compare(ref, test, {})["metrics"]["regions"]
    assert g["sequence_ok"], (g["events_ref"], g["events_test"])
    assert g["event_max_steps"] == pytest.approx(0.4, rel=1e-6)
    # a step apart they are two steps' events: the listing order then counts
    ref.events[i : i + 2] = [
        (T_ANNULUS - 0.1, "interval-vanishes", 1.3),
        (T_ANNULUS, "centre-opens", 0.0),
    ]
    assert not compare(ref, test, {})["metrics"]["regions"]["sequence_ok"]


def test_transition_kinds():
    disk, ring = ((0.0, 5.0),), ((0.0, 2.6), (3.3, 5.0))
    assert transition(disk, ring) == [("ring-separates", pytest.approx(2.95))]
    assert transition(ring, disk) == [("merge", pytest.approx(2.95))]
    assert transition(disk, ((0.4, 5.0),)) == [("centre-opens", 0.0)]
    assert transition(((0.4, 5.0),), disk) == [("centre-closes", 0.0)]
    # a central disk lost beside the outer ring: both conditions hold
    assert transition(ring, ((3.2, 4.9),)) == [
        ("centre-opens", 0.0),
        ("interval-vanishes", pytest.approx(1.3)),
    ]
    assert transition(disk, ((0.0, 5.0), (6.0, 6.5))) == [("contact-appears", pytest.approx(6.25))]
    assert transition(((0.0, 1.0),), ((0.0, 1.1),)) == []  # moved only


def test_fallback_regions_from_a_and_b():
    t = np.linspace(0, 1, 11)
    a, b = 5.0 - t, np.where((t > 0.35) & (t < 0.65), 0.2, 0.0)
    s = Series("old", t, a, b)
    assert s.provenance == {"regions": "derived from a, b", "events": "derived from the regions"}
    assert s.regions[0] == ((0.0, 5.0),) and s.regions[5] == ((0.2, 4.5),)
    assert [k for _, k, _ in s.events] == ["centre-opens", "centre-closes"]
    assert s.events[0][0] == pytest.approx(0.4) and s.events[1][0] == pytest.approx(0.7)
    # the fast scheme's separated ring splits the disk
    ring = np.zeros((11, 2))
    ring[8:] = (2.0, 2.5)
    s = Series("old", t, a, np.zeros_like(t), stats={"separated_ring": ring.tolist()})
    assert s.regions[8] == ((0.0, 2.0), (2.5, a[8])) and s.regions[7] == ((0.0, a[7]),)
    assert s.provenance["regions"] == "derived from a, b and stats['separated_ring']"
    assert regions_from_radii([1.0, 2.0])[0] == [((0.0, 1.0),), ((0.0, 2.0),)]


def test_present_regions_are_used_not_rederived():
    """A result with regions keeps them even where a and b alone would say a disk."""
    t = np.array([0.0, 0.1])
    regs = [((0.0, 5.0),), ((0.0, 2.0), (3.0, 4.9))]
    s = Series.from_result(
        "new",
        {
            "t": t,
            "a": [5.0, 4.9],
            "b": [0.0, 0.0],
            "regions": regs,
            "stats": {"events": [[0.05, "ring-separates", 2.5]]},
        },
    )
    assert s.regions == regs and s.provenance == {"regions": "solver", "events": "solver"}
    assert s.events == [(0.05, "ring-separates", 2.5)]


def test_bad_regions_and_events_are_named_errors():
    t = np.array([0.0, 0.1])
    with pytest.raises(ValueError, match=r"x: regions\[1\]: .*disjoint"):
        Series("x", t, np.ones(2), regions=[((0.0, 1.0),), ((0.0, 2.0), (1.5, 3.0))])
    with pytest.raises(ValueError, match=r"2 regions for 3 time levels"):
        Series("x", np.arange(3.0), np.ones(3), regions=[((0.0, 1.0),)] * 2)
    with pytest.raises(ValueError, match=r"unknown event kind 'splits'"):
        Series("x", t, np.ones(2), stats={"events": [(0.05, "splits", 1.0)]})
    with pytest.raises(ValueError, match=r"r_in < r_out"):
        check_region([(1.0, 0.5)], "level 3")
    assert check_region([(0, 0)], "axis") == ((0.0, 0.0),)  # a lone axis point


def test_json_round_trip_keeps_regions_events_and_provenance():
    for s in (
        story("bie", 0.1),
        Series("old", np.linspace(0, 1, 5), np.linspace(5, 4, 5), np.array([0, 0, 0.2, 0.3, 0.0])),
    ):
        d = json.loads(json.dumps(s.to_json()))
        assert d["regions"][0] == [[r_in, r_out] for r_in, r_out in s.regions[0]]
        back = Series.from_result(s.label, d)
        assert back.regions == s.regions and back.events == s.events
        assert back.provenance == s.provenance


def test_regions_on_grid_interpolate_only_within_one_topology():
    t = np.array([0.0, 1.0, 2.0])
    regs = [((0.0, 4.0),), ((0.0, 2.0),), ((0.0, 1.0), (1.5, 1.8))]
    g = regions_on_grid(np.array([0.5, 1.0, 1.4, 1.6]), t, regs)
    assert g[0] == ((0.0, 3.0),) and g[1] == regs[1]
    assert g[2] == regs[1] and g[3] == regs[2]  # nearest level across the change


def test_mapping_scales_regions_and_events():
    si = mapping.parameters_for_a0(15.0)
    sc = mapping.scales(si)
    acr, ts = sc["a_cr"], sc["time_scale"]
    res = SimpleNamespace(
        t=np.array([0.0, ts]),
        a=np.array([5, 4.9]) * acr,
        b=np.zeros(2),
        approach=np.ones(2) * sc["delta_hertz"],
        temperature={},
        pressure={},
        regions=[((0.0, 5 * acr),), ((0.0, 2 * acr), (3 * acr, 4.9 * acr))],
        stats={"events": [(0.5 * ts, "ring-separates", 2.5 * acr)]},
    )
    d = mapping.fem_to_dimensionless(res, si)
    assert d["regions"][1] == (pytest.approx((0.0, 2.0)), pytest.approx((3.0, 4.9)))
    t_e, kind, r_e = d["events"][0]
    assert (t_e, kind, r_e) == (pytest.approx(0.5), "ring-separates", pytest.approx(2.5))
    del res.regions, res.stats
    assert "regions" not in mapping.fem_to_dimensionless(res, si)  # fallback applies


def test_runner_keeps_fe_regions_and_events_dimensionless(tmp_path):
    """An FE result with regions and SI events reaches results.json in a_cr and k t/a_cr^2."""
    from test_runner import FakeSolvers, scene

    class WithRegions(FakeSolvers):
        def fem_solve(self, prm, **kw):
            res = super().fem_solve(prm, **kw)
            s = mapping.scales(prm.__dict__)
            res.regions = [((0.0, float(a)),) for a in res.a]
            res.stats["events"] = [(0.5 * s["time_scale"], "centre-opens", 0.0)]
            return res

    out = run(tmp_path, WithRegions(fem_factor=1.0), scene())
    fem = out.results["series"]["fem"]
    assert fem["provenance"] == {"regions": "solver", "events": "solver"}
    assert fem["regions"][-1][0][1] == pytest.approx(fem["a"][-1], rel=1e-12)
    assert fem["events"] == [[pytest.approx(0.5), "centre-opens", 0.0]]
    assert fem["stats"]["events"] == fem["events"]
    assert out.results["series"]["bie"]["provenance"]["regions"] == "derived from a, b"


def run(tmp_path, fakes, sc):
    from comparison.runner import run_scene

    return run_scene(sc, tmp_path, quiet=True, backends=fakes.backends())


def test_contact_map_figure_is_written_and_not_blank(tmp_path):
    import matplotlib.image as mpimg

    from comparison.report.figures import contact_map_figure, make_figures

    res = {
        "parameters": {"a0": 15.0, "t_end": 12.0},
        "series": {
            "bie": story("bie", 0.05).to_json(),
            "fem": story("fem", 0.1, shift=0.03, d_a=0.05).to_json(),
        },
    }
    p = contact_map_figure(res, tmp_path / "contact_map.png")
    img = mpimg.imread(p)
    assert p.stat().st_size > 10_000 and img.shape[0] > 300 and img.shape[1] > 600
    assert float(np.std(img[..., :3])) > 0.05
    keys = [
        k for k, _, _ in make_figures({**res, "plan": {"pressure_times": []}}, tmp_path / "all")
    ]
    assert "contact_map" in keys
    assert (
        contact_map_figure({"parameters": res["parameters"], "series": {}}, tmp_path / "none.png")
        is None
    )


@pytest.mark.parametrize(
    "line, key",
    [
        ("region_count = -1", "region_count"),
        ("region_count = 1.5", "region_count"),
        ("region_count = 1000000000000", "region_count"),
        ('region_count = "0"', "region_count"),
        ("edge_abs = 0.0", "edge_abs"),
        ("edge_abs = 11.0", "edge_abs"),
        ("edge_abs = nan", "edge_abs"),
        ("event_time_steps = 0.0", "event_time_steps"),
        ("event_time_steps = 101.0", "event_time_steps"),
        ("event_time_steps = true", "event_time_steps"),
    ],
)
def test_validator_range_checks_region_tolerances(line, key):
    with pytest.raises(SceneError) as err:
        parse_scene(SCENE + line + "\n", "r.toml")
    msg = str(err.value)
    assert msg.startswith(f"r.toml: [tolerances].{key}: ") and "\n" not in msg
    assert "[" in msg.split(": ", 2)[2] or "(" in msg.split(": ", 2)[2]  # the range is named


def test_validator_accepts_region_tolerances():
    sc = parse_scene(SCENE + "region_count = 0\nedge_abs = 0.1\nevent_time_steps = 1.0\n", "r.toml")
    assert sc.tolerances.values == {"region_count": 0, "edge_abs": 0.1, "event_time_steps": 1.0}
    assert {"region_count", "edge_abs", "event_time_steps"} <= set(TOLERANCE_KEYS)


SCENE = """
[physics]
a0 = 15.0
[time]
t_end = 1.0
[solvers]
bie = { method = "fast" }
[tolerances]
"""


def test_shipped_region_scenes_load_with_region_tolerances():
    sc = shipped_scenes()
    for name, a0, t_end in (("a0-15", 15.0, 12.0), ("a0-20", 20.0, 10.0)):
        s = sc[name]
        assert s.physics.a0 == a0 and s.t_end == t_end
        assert s.solvers.bie is not None and s.solvers.fem is not None
        assert {"region_count", "edge_abs", "event_time_steps"} <= set(s.tolerances.values)
        assert resolve_scene(name).name == name


def test_real_bie_annulus_against_itself_at_half_the_step():
    """The real fast scheme, a0 = 10 (an annulus for t ~ 3.7-4.5) at dt = 0.04 and 0.02:
    one topology story in both, events within a step, edges within the dt error."""
    import bie_solver

    runs = [
        Series.from_result(lab, bie_solver.solve(a0=10.0, t_end=5.0, dt=dt))
        for lab, dt in (("fine", 0.02), ("coarse", 0.04))
    ]
    out = compare(*runs, {"region_count": 0, "edge_abs": 0.05, "event_time_steps": 1.0})
    g = out["metrics"]["regions"]
    print(
        {
            k: g[k]
            for k in (
                "count_mismatch",
                "edge_max_abs",
                "edge_max_abs_away",
                "worst_edge",
                "event_pairs",
            )
        }
    )
    assert [e[1] for e in g["events_ref"]] == ["centre-opens", "centre-closes"]
    assert out["verdict"]["overall"] == "pass", out["verdict"]
    # measured: 0.028 at the first level after the opening (b grows like sqrt(t - t_e) and
    # the two runs put the opening 0.004 apart), 0.014 one step later, where the dt error
    # of b (about 0.007 between dt 0.05 and 0.025, bie_solver/fast.py) takes over
    assert g["edge_max_abs_away"] < 0.02 < g["edge_max_abs"]
    # the annulus' inner edge reaches 0.64 a_cr (README, "What has been measured")
    assert max(r[0][0] for r in runs[0].regions) == pytest.approx(0.64, abs=0.01)
