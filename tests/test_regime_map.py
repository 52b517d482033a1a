"""Regime map (crosscheck map): topology names, settling, thresholds, store/resume, outputs."""

import math

import numpy as np
import pytest

from comparison import regime_map as rm
from comparison.executor import make_executor

DISK, ANNULUS = ((0.0, 1.0),), ((0.3, 1.0),)


# ------------------------------------------------------------------ pure functions
@pytest.mark.parametrize(
    "region, name",
    [
        (DISK, "disk"),
        (ANNULUS, "annulus"),
        (((0.0, 1.0), (1.5, 2.0)), "disk+1 ring"),
        (((0.0, 1.0), (1.2, 1.5), (2.0, 3.0)), "disk+2 rings"),
        (((0.1, 1.0), (1.5, 2.0)), "2 annuli"),
        (((0.1, 1.0), (1.5, 2.0), (3.0, 4.0)), "3 annuli"),
        ((), "no contact"),
        (((1e-15, 1.0),), "disk"),  # FE edge back from metres with round-off
    ],
)
def test_topology_names(region, name):
    assert rm.topology(region) == name


def test_segments_run_length():
    t = [0.0, 0.1, 0.2, 0.3, 0.4]
    regs = [DISK, DISK, ANNULUS, ANNULUS, DISK]
    segs = rm.segments(t, regs)
    assert [s["topology"] for s in segs] == ["disk", "annulus", "disk"]
    assert [(s["t_start"], s["t_stop"]) for s in segs] == [(0.0, 0.2), (0.2, 0.4), (0.4, 0.4)]
    assert [s["central"] for s in segs] == [True, False, True]


def test_settle_time_needs_a_disk_within_tol_until_the_end():
    t = np.linspace(0.0, 10.0, 101)
    a_s = 1.0
    a = a_s * (1.0 + 0.1 / (0.55 + t))  # within 1% from t = 9.45 on
    regs = [DISK] * t.size
    assert rm.settle_time(t, regs, a, a_s, 0.01) == pytest.approx(9.5)
    regs[95] = ANNULUS  # a late annulus resets the settle time
    assert rm.settle_time(t, regs, a, a_s, 0.01) == pytest.approx(9.6)
    assert rm.settle_time(t, [DISK] * t.size, a, a_s, 0.001) is None  # never within 0.1%


def test_predict_settle_from_a_power_law_tail():
    t = np.linspace(0.0, 3.0, 181)
    a_s = 0.9
    a = a_s * (1.0 + 0.05 / np.maximum(t, 1e-3))  # |dev| = 0.05/t: 1% at t = 5
    assert rm.predict_settle(t, a, a_s, 0.01) == pytest.approx(5.0, rel=1e-6)
    wobble = a_s * (1.0 + 0.01 * np.sin(8 * t))  # changes sign: no prediction
    assert rm.predict_settle(t, wobble, a_s, 0.001) is None


def test_first_t_end_is_capped_and_scales_with_tol():
    assert rm.first_t_end(50.0, 10.0) == 10.0
    assert rm.first_t_end(0.3, 40.0) < 1.0
    assert rm.first_t_end(3.0, 100.0, 0.005) > rm.first_t_end(3.0, 100.0, 0.01)
    assert rm.first_t_end(3.0, 40.0) / 0.25 == int(rm.first_t_end(3.0, 40.0) / 0.25)


@pytest.mark.parametrize(
    "has, expect",
    [
        ([False, False, True, True, True], {"lo": 2.0, "hi": 4.0, "failed_between": []}),
        ([False, False, None, True, True], {"lo": 2.0, "hi": 8.0, "failed_between": [4.0]}),
        ([False] * 5, {"lo": 16.0, "hi": None}),
        ([True] * 5, {"lo": None, "hi": 1.0}),
        ([False, True, False, True, True], {"lo": 1.0, "hi": 2.0, "absent_above": [4.0]}),
    ],
)
def test_bracket_on_synthetic_flags(has, expect):
    b = rm.bracket([16.0, 1.0, 4.0, 2.0, 8.0], [has[i] for i in (4, 0, 2, 1, 3)])
    for k, v in expect.items():
        assert b[k] == v, (k, b)


def _seg(name, central, k, t0=0.0, t1=1.0):
    return {"topology": name, "central": central, "intervals": k, "t_start": t0, "t_stop": t1}


def test_thresholds_from_segments():
    disk = [_seg("disk", True, 1)]
    opens = disk + [_seg("annulus", False, 1)]
    ring = disk + [_seg("disk+1 ring", True, 2)]
    two = opens + [_seg("2 annuli", False, 2)]
    pts = [
        {"a0": a0, "result": None if segs is None else {"segments": segs}}
        for a0, segs in ((1.0, disk), (3.0, opens), (5.0, None), (10.0, ring), (20.0, two))
    ]
    th = rm.thresholds(pts)
    assert (th["centre opens"]["lo"], th["centre opens"]["hi"]) == (1.0, 3.0)
    assert th["centre opens"]["absent_above"] == [10.0]  # a0 = 10 only has a ring
    assert (th["separated ring"]["lo"], th["separated ring"]["hi"]) == (3.0, 10.0)
    assert th["separated ring"]["failed_between"] == [5.0]
    assert (th["two annuli"]["lo"], th["two annuli"]["hi"]) == (10.0, 20.0)


def _run(segs, events, dt, t_end):
    return {"segments": segs, "events": events, "dt": dt, "t": [0.0, t_end]}


def test_compare_fem_within_one_step():
    segs = [
        _seg("disk", True, 1, 0, 3.7),
        _seg("annulus", False, 1, 3.7, 4.5),
        _seg("disk", True, 1, 4.5, 6),
    ]
    bie = _run(segs, [[3.70, "centre-opens", 0.0], [4.51, "centre-closes", 0.0]], 1 / 60, 40)
    fem = _run(segs, [[3.73, "centre-opens", 0.0], [4.48, "centre-closes", 0.0]], 0.04, 6.0)
    ok = rm.compare_fem(bie, fem)
    assert ok["agree"] and ok["sequence_agree"] and ok["step"] == 0.04
    late = _run(segs, [[3.80, "centre-opens", 0.0], [4.48, "centre-closes", 0.0]], 0.04, 6.0)
    assert not rm.compare_fem(bie, late)["agree"]  # 0.1 > one FE step
    disk_only = _run([_seg("disk", True, 1, 0, 6)], [], 0.04, 6.0)
    bad = rm.compare_fem(bie, disk_only)
    assert not bad["agree"] and bad["sequence_fem"] == ["disk"]
    assert [e["t_fem"] for e in bad["events"]] == [None, None]


def test_compare_fem_excuses_a_topology_shorter_than_the_coarser_step():
    """a0 = 11.86 as the map measured it: the BIE's inner disk, left by a ring separation,
    vanishes 0.009 later, so its disk-plus-ring level lasts one BIE step (1/60); the FE,
    at 0.02, goes from the disk to the annulus.  That is a resolution difference, not a
    disagreement; the same ring lasting 0.1 is one."""

    def bie_run(t_ring):
        segs = [
            _seg("disk", True, 1, 0, t_ring),
            _seg("disk+1 ring", True, 2, t_ring, 4.4),
            _seg("annulus", False, 1, 4.4, 6.75),
            _seg("disk", True, 1, 6.75, 8),
        ]
        events = [
            [t_ring - 0.0005, "ring-separates", 0.88],
            [4.392, "centre-opens", 0.0],
            [4.392, "interval-vanishes", 0.4],
            [6.754, "centre-closes", 0.0],
        ]
        return _run(segs, events, 1 / 60, 8)

    fem_segs = [
        _seg("disk", True, 1, 0, 4.4),
        _seg("annulus", False, 1, 4.4, 6.76),
        _seg("disk", True, 1, 6.76, 8),
    ]
    fem = _run(fem_segs, [[4.398, "centre-opens", 0.0], [6.759, "centre-closes", 0.0]], 0.02, 8)
    c = rm.compare_fem(bie_run(4.3833), fem)
    assert c["agree"] and c["sequence_bie"] == ["disk", "annulus", "disk"], c
    assert [t["topology"] for t in c["transients"]] == ["disk+1 ring"]
    excused = sorted(e["kind"] for e in c["events"] if e.get("unresolved"))
    assert excused == ["interval-vanishes", "ring-separates"]
    long_ring = rm.compare_fem(bie_run(4.3), fem)
    assert not long_ring["agree"] and not long_ring["sequence_agree"]
    assert not any(e.get("unresolved") for e in long_ring["events"])


def test_compare_fem_pairs_by_nearest_time_when_one_solver_has_an_extra_event():
    """As measured at a0 = 21.3 (FE level 1): the FE's central disk vanishes at 8.19 (an
    event the BIE has not); the outer ring's vanishing must still pair 9.39 with 9.36."""
    segs = [
        _seg("disk", True, 1, 0, 6.7),
        _seg("disk+1 ring", True, 2, 6.7, 7.9),
        _seg("2 annuli", False, 2, 7.9, 9.4),
        _seg("annulus", False, 1, 9.4, 14),
    ]
    bie = _run(segs, [[6.71, "ring-separates", 6.8], [9.39, "interval-vanishes", 6.6]], 1 / 60, 20)
    fem = _run(
        segs,
        [
            [6.68, "ring-separates", 6.8],
            [8.19, "interval-vanishes", 0.2],
            [9.36, "interval-vanishes", 6.6],
        ],
        0.04,
        12.0,
    )
    c = rm.compare_fem(bie, fem)
    got = [(e["kind"], e["t_bie"], e["t_fem"], e["agree"]) for e in c["events"]]
    assert got == [
        ("ring-separates", 6.71, 6.68, True),
        ("interval-vanishes", None, 8.19, False),
        ("interval-vanishes", 9.39, 9.36, True),
    ]
    assert not c["agree"] and c["sequence_agree"]


def test_short_error_drops_the_tried_regions_only():
    cyc = (
        "SolverError: fast: the contact region cycles at t = 10.63 (disk+1 ring: pressure "
        "-8.4e-06 at r = 10.89; disk: pressure -8.6e-05 at r = 10.15): each topology "
        "violates the contact conditions of the other"
    )
    assert rm._short(cyc) == (
        "SolverError: fast: the contact region cycles at t = 10.63: each "
        "topology violates the contact conditions of the other"
    )
    gap = "SolverError: fast: interpenetration (gap -7.27e-05) at t = 6.15"
    assert rm._short(gap) == gap


def test_failure_time_read_off_the_solver_message():
    assert (
        rm._failure_time(
            "SolverError: fast: no admissible contact region at t = 6.35 "
            "(tried disk: pressure -1.2e-05 at r = 0)"
        )
        == 6.35
    )
    assert rm._failure_time("SolverError: interpenetration (gap -7e-05) at t = 6.15") == 6.15
    assert rm._failure_time("worker lost: BrokenProcessPool") is None


# ------------------------------------------------------------- the study, real BIE
A0S = [0.3, 0.6, 1.2]


def test_map_run_extends_a_run_that_has_not_settled():
    """A first t_end far too short (0.25; a0 = 0.57 settles at t = 0.77): the tail fit
    predicts the settle time and one more attempt settles, at the time a single long run
    finds."""
    spec = {"a0": 0.5687, "t_max": 5.0, "tol": 0.01, "strategy": rm.STRATEGY}
    short = rm.map_run(dict(spec, t_first=0.25))
    assert [x["settled"] for x in short["attempts"]] == [False, True]
    assert short["t_end"] < 2.0  # predicted, not t_max
    once = rm.map_run(dict(spec, t_first=2.0))
    assert len(once["attempts"]) == 1
    assert short["settle_t"] == pytest.approx(once["settle_t"], abs=1e-9)
    assert abs(short["rel_final"]) <= 0.01


def test_map_stores_resumes_and_records_failures(tmp_path, monkeypatch):
    import bie_solver

    ex = make_executor("serial")
    st = rm.run_map(A0S, tmp_path, ex, t_max=0.5, fem=False, code="test")
    assert st.summary.endswith("3 run now, 0 failed")
    r = {p["a0"]: p["result"] for p in st.points}
    assert r[0.3]["settle_t"] is not None and r[0.3]["t_end"] <= 0.5
    assert r[1.2]["settle_t"] is None and r[1.2]["t_end"] == pytest.approx(0.5)
    assert all(s["topology"] == "disk" for x in r.values() for s in x["segments"])
    again = rm.run_map(A0S, tmp_path, ex, t_max=0.5, fem=False, code="test")
    assert again.summary.startswith("3 runs: 3 already done, 0 run now")
    assert [p["result"]["a_final"] for p in again.points] == [x["a_final"] for x in r.values()]
    real = bie_solver.solve

    def fails_at_08(a0, t_end, **kw):
        if a0 == 0.8:
            raise bie_solver.SolverError("synthetic: no admissible region at t = 0.2")
        return real(a0, t_end, **kw)

    monkeypatch.setattr(bie_solver, "solve", fails_at_08)
    st = rm.run_map([0.3, 0.8], tmp_path, ex, t_max=0.5, fem=False, code="test")
    bad = next(p for p in st.points if p["a0"] == 0.8)
    assert bad["result"] is None and "no admissible region" in bad["error"]
    assert bad["a_steady"] == pytest.approx(bie_solver.steady_radius(0.8))
    assert st.thresholds["centre opens"]["hi"] is None


def _synthetic_point(a0, opens=None):
    """A map point as map_run returns it: a disk, or disk > annulus > disk."""
    t = np.linspace(0.0, 20.0, 201)
    segs = [_seg("disk", True, 1, 0.0, 20.0)]
    events = []
    if opens:
        segs = [
            _seg("disk", True, 1, 0.0, opens),
            _seg("annulus", False, 1, opens, opens + 1),
            _seg("disk", True, 1, opens + 1, 20.0),
        ]
        events = [[opens, "centre-opens", 0.0], [opens + 1, "centre-closes", 0.0]]
    res = {
        "a0": a0,
        "a_steady": 0.99,
        "t": t.tolist(),
        "a": (0.99 + 0.1 / (1 + t)).tolist(),
        "segments": segs,
        "events": events,
        "settle_t": 9.0,
        "t_end": 20.0,
        "a_final": 0.9948,
        "rel_final": 0.0048,
        "dt": 0.1,
        "attempts": [{"t_end": 20.0, "wall_s": 1.0, "settled": True}],
        "wall_s": 1.0,
    }
    return {"a0": a0, "result": res, "error": "", "wall_s": 1.0, "a_steady": 0.99}


def test_write_map_figure_tables_and_pages(tmp_path):
    import matplotlib.image as mpimg

    pts = [
        _synthetic_point(1.0),
        _synthetic_point(5.0, opens=4.0),
        {
            "a0": 20.0,
            "result": None,
            "error": "SolverError: synthetic failure",
            "wall_s": 0.1,
            "a_steady": 0.9999,
        },
    ]
    settings = {
        "a0": [1.0, 5.0, 20.0],
        "t_max": 40.0,
        "tol": 0.01,
        "fem": True,
        "fem_targets": [5.0],
        "fem_level": 1,
        "refine": 0,
        "strategy": rm.STRATEGY,
        "code": "test",
        "executor": "serial",
    }
    fem = _run(
        pts[1]["result"]["segments"],
        [[4.02, "centre-opens", 0.0], [4.97, "centre-closes", 0.0]],
        0.04,
        6.0,
    )
    fem.update(regions_source="fem regions", a=[1.0, 0.99], b=[0.0, 0.0])
    st = rm.MapStudy(
        settings,
        pts,
        rm.thresholds(pts),
        summary="3 runs: synthetic",
        fem=[
            {
                "a0": 5.0,
                "spec": {"a0": 5.0, "t_end": 6.0, "level": 1},
                "result": fem,
                "error": "",
                "check": rm.compare_fem(pts[1]["result"], fem),
                "wall_s": 2.0,
            }
        ],
    )
    paths = rm.write_map(st, tmp_path / "out")
    img = mpimg.imread(paths["figure"])
    assert img.shape[0] > 400 and img.shape[1] > 1000
    csv = paths["csv"].read_text().splitlines()
    assert csv[0].startswith("a0,status,topologies,centre-opens") and len(csv) == 1 + 3
    assert csv[2].startswith("5,settled,disk > annulus > disk,4.000,5.000,")
    md, page = paths["md"].read_text(), paths["html"].read_text()
    assert "synthetic failure" in md and "synthetic failure" in page
    assert "| centre opens | 1 < a0* <= 5 |" in md and "1 &lt; a0* &lt;= 5" in page
    assert "| separated ring | not seen up to a0 = 5 |" in md
    row = "| 5 | 1 | 6 | fem regions | disk > annulus > disk | disk > annulus > disk |"
    (line,) = [x for x in md.splitlines() if x.startswith(row)]
    assert line.endswith("| yes |")
    assert "data:image/png;base64," in page and "figures/regime_map.png" in md


# ------------------------------------------------------------------------ the CLI
def test_map_command_tiny_and_resumed(tmp_path, capsys, monkeypatch):
    import comparison.convergence
    from comparison.cli import main

    # a fixed code version: a solver source edited between the two calls (by someone else
    # working in the tree) would otherwise make the second call recompute
    monkeypatch.setattr(comparison.convergence, "case_code_version", lambda: "cli-test")
    argv = [
        "map",
        "--points",
        "3",
        "--a0-max",
        "1",
        "--t-max",
        "0.5",
        "--no-fem",
        "--serial",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "3 run now" in out and "centre opens: not seen up to a0 = 1" in out
    for name in (
        "map.html",
        "map.md",
        "events.csv",
        "events.md",
        "map.json",
        "figures/regime_map.png",
    ):
        assert (tmp_path / name).is_file(), name
    assert main(argv) == 0
    assert "3 already done, 0 run now" in capsys.readouterr().out


@pytest.mark.parametrize(
    "bad, option",
    [
        (["--points", "1"], "--points"),
        (["--points", "x"], "--points"),
        (["--a0-min", "0"], "--a0-min"),
        (["--a0-max", "200"], "--a0-max"),
        (["--t-max", "-1"], "--t-max"),
        (["--t-max", "nan"], "--t-max"),
        (["--a0-min", "5", "--a0-max", "2"], "--a0-min"),
        (["--jobs", "0"], "--jobs"),
        (["--refine", "9"], "--refine"),
        (["--dask-local", "0"], "--dask-local"),
    ],
)
def test_map_command_bad_input_exit_2(tmp_path, bad, option, capsys):
    from comparison.cli import main

    try:  # argparse rejects option values itself (SystemExit 2), cross-checks return 2
        code = main(["map", "--out", str(tmp_path / "out"), *bad])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error:" in err[0] and option in err[0]
    assert not (tmp_path / "out").exists()  # rejected before any work


# ---------------------------------------------------------------------- slow: real map
@pytest.mark.slow
def test_small_real_map_with_fe_spot_check(tmp_path):
    """a0 = 2 stays a disk; a0 = 10 opens the centre at t ~ 3.70 and closes it at ~ 4.51
    (the solvers' documented values) and settles within 1% after the ring phase; one
    bisection round halves the bracket; the FE (level 1) agrees within one step."""
    st = rm.run_map(
        [2.0, 10.0],
        tmp_path,
        make_executor("pool", workers=2),
        t_max=40.0,
        fem_targets=(10.0,),
        refine=1,
        code="slow-test",
    )
    r = {p["a0"]: p["result"] for p in st.points}
    assert [s["topology"] for s in r[2.0]["segments"]] == ["disk"] and not r[2.0]["events"]
    assert [s["topology"] for s in r[10.0]["segments"]] == ["disk", "annulus", "disk"]
    ev = {e[1]: e[0] for e in r[10.0]["events"]}
    assert ev["centre-opens"] == pytest.approx(3.70, abs=0.05)
    assert ev["centre-closes"] == pytest.approx(4.51, abs=0.05)
    for a0, x in r.items():
        assert x["settle_t"] is not None and abs(x["rel_final"]) <= 0.01, (a0, x["attempts"])
    b = st.thresholds["centre opens"]
    assert len(st.refined) == 1 and math.isclose(st.refined[0]["a0"], math.sqrt(20), rel_tol=1e-3)
    assert (b["lo"], b["hi"]) in ((2.0, st.refined[0]["a0"]), (st.refined[0]["a0"], 10.0))
    (fe,) = st.fem
    assert fe["a0"] == 10.0 and fe["check"] is not None, fe["error"]
    print(fe["check"])
    assert fe["check"]["sequence_agree"], fe["check"]
    assert fe["check"]["agree"], fe["check"]
