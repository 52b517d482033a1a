"""Convergence machinery on a manufactured solver with known orders (cheap, exact)."""

import csv
import math

import pytest

from comparison.convergence import (
    Ladder,
    LadderPlan,
    agreement,
    analyse,
    build_ladders,
    quantities,
    run_case,
    run_study,
    write_outputs,
)
from comparison.convergence.analysis import FORMAL_ORDER, formal_order
from comparison.convergence.study import ladder_formal_order
from comparison.executor import make_executor


def _study(tmp_path, executor=None, n_levels=4):
    plan = LadderPlan(n_levels=n_levels)
    lads = build_ladders(5.0, 3.0, ["synthetic"], plan, times=[1.0, 3.0], pressure_times=[1.0])
    return lads, run_study(
        lads, tmp_path / "store", executor or make_executor("serial"), code="test"
    )


def test_ladders_have_four_levels_and_refine_by_the_ratio():
    plan = LadderPlan(n_levels=4, bie={"bie-paper": (0.1, 10, 2.0)})
    lads = build_ladders(5.0, 3.0, ["bie-paper", "fem"], plan)
    labels = [lad.label for lad in lads]
    assert labels == [
        "bie-paper:dt",
        "bie-paper:rings",
        "bie-paper:dt+rings",
        "fem:dt",
        "fem:level",
        "fem:dt+level",
    ]
    for lad in lads:
        assert len(lad.specs) == 4
        ratios = [lad.h[k] / lad.h[k + 1] for k in range(3)]
        assert all(r == pytest.approx(2.0, rel=0.05) for r in ratios), (lad.label, ratios)
    dt_lad = lads[0]
    assert {s["rings"] for s in dt_lad.specs} == {80}  # others at their finest
    assert [s["level"] for s in lads[4].specs] == [0, 1, 2, 3]
    assert {s["level"] for s in lads[3].specs} == {3} and {s["dt"] for s in lads[4].specs} == {
        lads[3].specs[-1]["dt"]
    }
    fast = build_ladders(5.0, 3.0, ["bie-fast"], LadderPlan())[1]
    assert [s["rings"] for s in fast.specs] == [5, 7, 10, 14]  # sqrt(2) for spectral M
    for s in dt_lad.specs:  # t_end on the step grid
        assert 3.0 / s["dt"] == pytest.approx(round(3.0 / s["dt"]), abs=1e-9)


def test_observed_order_of_manufactured_solver(tmp_path):
    lads, st = _study(tmp_path)
    assert st.failures == {}
    seen = set()
    for r in st.rows:
        if r["quantity"] == "max_t a":  # a(0) = a0 on every level: nothing to converge
            assert r["behaviour"] == "unchanged" and r["gci21"] == 0.0
            continue
        seen.add((r["vary"], r["quantity"]))
        msg = f"{r['vary']} {r['quantity']}: p_ls={r['p_ls']:.4f} p_celik={r['p_celik']:.4f}"
        print(msg)
        assert 1.9 < r["p_ls"] < 2.1, msg
        assert 1.9 < r["p_celik"] < 2.1, msg
        assert r["behaviour"] == "monotone", msg
        assert abs(r["asymptotic"] - 1.0) < 0.02, msg
        assert r["gci21"] > 0 and r["e_ext21"] < r["gci21"] * 1.25, msg
    assert ("dt", "a(t=1)") in seen and ("rings", "T(0,t_end)") in seen
    assert ("dt+rings", "p_peak(t=1)") in seen


def test_extrapolation_beats_the_finest_level(tmp_path):
    # reference: the manufactured solver far beyond the ladder
    _, st = _study(tmp_path)
    ref_spec = {
        "solver": "synthetic",
        "a0": 5.0,
        "t_end": 3.0,
        "dt": 3.0 / 3072,
        "rings": 4096,
        "times": [3.0],
        "pressure_times": [],
        "temperature": True,
    }
    ref = quantities(run_case(ref_spec), ref_spec)["a(t=3)"]
    row = next(r for r in st.rows if r["vary"] == "dt+rings" and r["quantity"] == "a(t=3)")
    err_fine = abs(row["phi_fine"] - ref)
    err_ext = abs(row["phi_ext21"] - ref)
    print(err_fine, err_ext, row["band"])
    assert err_ext < 0.05 * err_fine
    assert err_fine <= row["band"]  # the GCI band covers the true error


def test_study_resumes_and_runs_on_the_pool(tmp_path):
    _, st1 = _study(tmp_path, make_executor("pool", workers=2))
    assert st1.sweep_summary.startswith("10 runs: 0 already done, 10 run now")
    _, st2 = _study(tmp_path)
    assert st2.sweep_summary.startswith("10 runs: 10 already done, 0 run now")
    assert [r["p_ls"] for r in st1.rows] == [r["p_ls"] for r in st2.rows]


def test_outputs_written(tmp_path):
    _, st = _study(tmp_path)
    paths = write_outputs(st, tmp_path / "out")
    with open(paths["csv"]) as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(st.rows) == 15
    md = paths["md"].read_text()
    assert "| synthetic | dt | a(t=1) |" in md and "Celik" in md
    figs = sorted((tmp_path / "out" / "figures").glob("convergence_*.png"))
    assert len(figs) == 4 and all(f.stat().st_size > 5000 for f in figs)


def test_analyse_flags_oscillation():
    h = [0.1, 0.2, 0.4, 0.8]
    phi = [1.0 + 0.3 * (-1) ** k * x**2 for k, x in enumerate(h)]
    row = analyse(h, phi)
    assert row["behaviour"] == "oscillatory" and row["p_celik"] == pytest.approx(2.0)


def _row(solver, vary, q, value, band, rule="GCI"):
    return {
        "solver": solver,
        "vary": vary,
        "quantity": q,
        "value": value,
        "band": band,
        "band_rule": rule,
    }


def test_agreement_statement():
    rows = [
        _row("bie-fast", "dt", "a(t=1)", 2.0, 1e-1),  # superseded by together
        _row("bie-fast", "dt+rings", "a(t=1)", 2.000, 1e-3),
        _row("fem", "dt+level", "a(t=1)", 2.003, 3e-3, "range"),
        _row("fem", "dt", "a(t=1)", 2.5, 1e-6),  # not the together ladder
        _row("bie-fast", "dt+rings", "T(0,t_end)", 0.10, 1e-4),
        _row("fem", "dt+level", "T(0,t_end)", 0.11, 1e-3),
        _row("fem", "dt+level", "max_t a", 5.0, math.nan),
    ]
    ag = {a["quantity"]: a for a in agreement(rows)}
    assert set(ag) == {"a(t=1)", "T(0,t_end)"}
    assert ag["a(t=1)"]["agree"] and ag["a(t=1)"]["bie_ladder"] == "bie-fast:dt+rings"
    assert ag["a(t=1)"]["fem_ladder"] == "fem:dt+level" and ag["a(t=1)"]["fem_rule"] == "range"
    assert ag["a(t=1)"]["allowed"] == pytest.approx(4e-3)
    assert not ag["T(0,t_end)"]["agree"]
    # no together ladder: the separate error sources add up
    rows2 = [
        _row("bie-fast", "dt+rings", "q", 1.0, 1e-3),
        _row("fem", "dt", "q", 1.004, 1e-3),
        _row("fem", "level", "q", 1.0045, 2e-3, "range"),
    ]
    a2 = agreement(rows2)[0]
    assert a2["fem_band"] == pytest.approx(3e-3) and a2["fem"] == 1.0045
    assert a2["fem_ladder"] == "fem:dt+fem:level" and not a2["agree"]  # 4.5e-3 > 4e-3


def test_non_monotone_ladder_uses_the_data_range():
    # quantised values (an FE radius read off nodes): no extrapolation, range band
    row = analyse([0.125, 0.25, 0.5, 1.0], [1.134979, 1.134501, 1.135739, 1.119725])
    assert row["behaviour"] == "oscillatory" and row["band_rule"] == "range"
    assert row["value"] == 1.134979
    assert row["band"] >= 1.25 * (1.135739 - 1.134501) - 1e-12
    mono = analyse([0.1, 0.2, 0.4, 0.8], [1.0 + x**2 for x in (0.1, 0.2, 0.4, 0.8)])
    assert mono["band_rule"] == "GCI" and mono["value"] == pytest.approx(1.0, rel=1e-9)


# --------------------------------------------------------------- work-precision machinery
from comparison.order_fit import loglog_slope  # noqa: E402
from comparison.workprecision import (  # noqa: E402
    WPPlan,
    envelope,
    ratio_at_equal_error,
    run_workprecision,
    time_at_error,
    write_bench,
)


def test_time_at_error_and_ratio_on_known_curves():
    # err = 1/t for "fast", err = 4/t for "slow": at equal error slow takes 4x the time
    t = [0.1, 1.0, 10.0, 100.0]
    fast = (t, [1 / x for x in t])
    slow = (t, [4 / x for x in t])
    assert time_at_error(*fast, 0.05) == pytest.approx(20.0, rel=1e-12)
    assert time_at_error(*fast, 1e-4) is None  # never that accurate
    r = ratio_at_equal_error(slow, fast)
    assert r["ratio"] == pytest.approx(4.0, rel=1e-12) and r["interpolated"]
    # a point that costs more but is no better is not on the envelope
    # disjoint ranges, fast better everywhere: a lower bound, not an interpolated ratio
    far = ratio_at_equal_error(([10.0, 20.0], [0.5, 0.2]), ([1.0, 2.0], [0.01, 0.001]))
    assert far["ratio"] is None and far["ratio_lower_bound"] == pytest.approx(20.0)
    te, ee = envelope([1, 2, 3], [0.1, 0.2, 0.05])
    assert te.tolist() == [1, 3] and ee.tolist() == [0.1, 0.05]


def test_work_precision_on_manufactured_solver(tmp_path):
    lad = [(0.2 / 2**k, 8 * 2**k) for k in range(5)]
    plan = WPPlan(
        5.0,
        3.0,
        ref=(0.01, 64),
        ref_rings_factor=2.0,
        ref_rings_check=32,
        fast=lad,
        paper=lad,
        steps_scan=(32, [0.1, 0.05, 0.025]),
        rings_scan=(0.05, [8, 16, 32]),
        solver_prefix="synthetic",
    )
    out = run_workprecision(plan, tmp_path / "s", with_fem=False, code="t")
    ref = out["reference"]
    assert 1.9 < ref["p"] < 2.1 and ref["est_rel_error"] < 1e-4
    assert 0 < ref["rings_check_diff"] < 1e-3
    for solver, p_expected in (("bie-fast", 2.0), ("bie-paper", 1.0)):
        rows = [r for r in out["rows"] if r["solver"] == solver]
        dts, errs = [r["dt"] for r in rows], [r["error"] for r in rows]
        p, _ = loglog_slope(dts[-3:], errs[-3:])
        print(solver, p, errs)
        assert abs(p - p_expected) < 0.1, (solver, p)
        # every measured error is far above the reference's own error
        assert min(errs) > 3 * ref["est_rel_error"]
    # the ratios rest on microsecond timings here (noise): only their presence is checked;
    # their arithmetic is tested on known curves above
    assert set(out["ratios"]) == {
        "paper_over_fast_equal_error",
        "fem_over_fast_at_1pct",
        "paper_over_fast_at_1pct",
    }
    assert out["ratios"]["fem_over_fast_at_1pct"]["ratio"] is None  # no FE here
    assert "bie_fast_wall_vs_steps" in out["scaling"]
    paths = write_bench([out], tmp_path / "o")
    assert "| bie-fast |" in paths["md"].read_text() and paths["figure"].stat().st_size > 5000


# ------------------------------------------------------------------------------ commands
def test_converge_command_on_synthetic_solver(tmp_path, capsys):
    from comparison.cli import main

    out = tmp_path / "c"
    argv = [
        "converge",
        "paper-a0-5",
        "--solvers",
        "synthetic",
        "--quick",
        "--serial",
        "--out",
        str(out),
        "--no-plots",
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "0 already done" in text and "dt+rings" in text
    assert (out / "convergence.csv").is_file() and (out / "convergence.md").is_file()
    assert main(argv) == 0  # resumed: nothing recomputed
    assert "0 run now" in capsys.readouterr().out


@pytest.mark.parametrize("bad", [["--levels", "3"], ["--solvers", "nope"], ["--bie-dt0", "-1"]])
def test_converge_command_bad_input_exit_2(tmp_path, bad, capsys):
    from comparison.cli import main

    try:  # argparse rejects option values itself (SystemExit 2), scene checks return 2
        code = main(["converge", "paper-a0-5", "--serial", "--out", str(tmp_path), *bad])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert "error:" in err and len(err.strip().splitlines()) == 1


# ------------------------------------------------------------------- real solver, cheap
def test_bie_fast_dt_ladder_is_second_order(tmp_path):
    """The fast scheme is documented second order in time (trapezoidal product integration):
    a 4-level dt ladder (dt = 0.2 ... 0.025, M = 6, a0 = 5 to t = 1) must show it on the
    smooth quantities, by the least-squares fit and by Celik's three finest levels."""
    from comparison.convergence import Ladder

    pytest.importorskip("bie_solver.fast")
    plan = LadderPlan(n_levels=4, bie={"bie-fast": (0.2, 6, 2.0)})
    lad = next(
        lad
        for lad in build_ladders(5.0, 1.0, ["bie-fast"], plan, times=[1.0], pressure_times=[1.0])
        if lad.vary == "dt"
    )
    lad = Ladder(lad.solver, lad.vary, [dict(s, rings=6) for s in lad.specs], lad.h)
    assert [round(s["dt"], 6) for s in lad.specs] == [0.2, 0.1, 0.05, 0.025]
    st = run_study([lad], tmp_path, make_executor("serial"), code="t")
    assert st.failures == {}
    rows = {r["quantity"]: r for r in st.rows}
    for q in ("T(0,t_end)", "p_peak(t=1)"):
        r = rows[q]
        msg = f"{q}: p_ls={r['p_ls']:.3f} p_celik={r['p_celik']:.3f} {r['behaviour']}"
        print(msg)
        assert r["behaviour"] == "monotone", msg
        assert 1.7 < r["p_ls"] < 2.3, msg
        assert 1.7 < r["p_celik"] < 2.3, msg
    assert rows["a(t=1)"]["behaviour"] == "monotone"


def test_order_far_above_the_formal_one_widens_the_band():
    """A first-order quantity whose error changes sign inside the ladder (an FE radius a(t=X)
    on the level ladder) can look monotone with a fitted order of 6, which makes Celik's
    band 1e-7 wide: Roy's rule (observed order bounded by the formal 1, factor of safety 3)
    gives a band of the size of the finest difference, and a value 1.6e-4 away (the BIE's in
    the measured paper-a0-5 study) agrees."""
    h = [0.25, 0.5, 1.0]
    phi = [1.000003, 1.0002, 1.0128]  # differences 2e-4 and 1.26e-2: p = log2(63) ~ 6
    plain = analyse(h, phi)
    assert plain["behaviour"] == "monotone" and plain["p_celik"] == pytest.approx(6.0, abs=0.01)
    assert plain["band"] < 1e-5 and abs(plain["value"] - 1.00016) > plain["band"]
    roy = analyse(h, phi, p_formal=1.0)
    assert roy["band_rule"] == "GCI-Roy" and roy["p_gci"] == 1.0 and roy["value"] == phi[0]
    assert roy["band"] == pytest.approx(3.0 * abs(phi[1] - phi[0]) / (2.0 - 1.0), rel=1e-9)
    assert abs(roy["value"] - 1.00016) < roy["band"]
    # an order within 10% of the formal one keeps Celik's band and the extrapolation
    sq = [1.0 + x**2 for x in (0.1, 0.2, 0.4)]
    kept = analyse([0.1, 0.2, 0.4], sq, p_formal=2.0)
    assert kept["band_rule"] == "GCI" and kept["value"] == pytest.approx(1.0, rel=1e-9)
    assert kept["band"] == pytest.approx(analyse([0.1, 0.2, 0.4], sq)["band"])
    # an order below the formal one (0.7 of 2): factor 3 with the observed order
    low = [1.0 + x**0.7 for x in (0.1, 0.2, 0.4)]
    r = analyse([0.1, 0.2, 0.4], low, p_formal=2.0)
    assert r["band_rule"] == "GCI-Roy" and r["p_gci"] == pytest.approx(0.7, rel=1e-6)


def test_ladder_without_a_power_law_uses_the_data_range():
    """The FE together ladder of paper-a0-5's a(t = 1) (measured, surface mesh, levels 0-3):
    the three finest look monotone with an order of 10.2 and a finest difference of 3e-6,
    while the four levels fit no power law (least-squares order on its bound).  Celik's and
    Roy's bands (1e-9 and 9e-6) are far below the error (the BIE's value, 2.895962, lies
    3.9e-4 away); the data range of the three finest is the band."""
    h = [0.008928571428571428, 0.017857142857142856, 0.03571428571428571, 0.07142857142857142]
    phi = [2.895575287414473, 2.8955721588987906, 2.8919001445129613, 2.9042686810075096]
    row = analyse(h, phi, p_formal=1.0)
    assert row["behaviour"] == "monotone" and row["p_celik"] > 10
    assert row["note"].startswith("p_ls on its search bound")
    assert row["band_rule"] == "range" and row["value"] == phi[0]
    assert row["band"] == pytest.approx(1.25 * (phi[0] - phi[2]), rel=1e-9)
    assert abs(row["value"] - 2.895962) < row["band"]


def test_fe_dt_ladder_formal_order_follows_its_scheme():
    """The FE dt ladder's formal order (Roy's bound) is its runs' time scheme's order; the
    level ladders and the BIE keep theirs, and a run that names no scheme keeps BDF2's."""
    assert formal_order("fem", "dt", "bdf3") == 3.0
    assert formal_order("fem", "dt", "bdf2") == 2.0
    assert formal_order("fem", "dt", "backward_euler") == 1.0
    assert formal_order("fem", "dt", None) == FORMAL_ORDER[("fem", "dt")] == 2.0
    assert formal_order("fem", "level", "bdf3") == 1.0
    assert formal_order("bie-fast", "dt", "bdf3") == 2.0
    assert formal_order("bie-fast", "rings") is None


def test_study_reads_the_formal_order_from_the_ladders_runs():
    """``run_study`` bounds the FE dt ladder by the scheme its finest run reports."""
    fe_dt = Ladder("fem", "dt", [], [])
    runs = [{"stats": {"scheme": "bdf2"}}, {"stats": {"scheme": "bdf3"}}]
    assert ladder_formal_order(fe_dt, runs) == 3.0
    assert ladder_formal_order(fe_dt, [{"stats": {}}]) == 2.0  # a run naming no scheme
    assert ladder_formal_order(Ladder("fem", "level", [], []), runs) == 1.0
