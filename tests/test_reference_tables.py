"""The reference benchmark tables (benchmarks/tables/, comparison.reference_tables).

Reference: the tables are the BIE fast scheme's own Richardson values with GCI bands
(benchmarks/make_tables.py, docs/benchmark-tables.md).  The tests check that the files are
complete and self-consistent, that the loader's comparison judges correctly, that the
solver at its default resolution stays within its documented accuracy of the tables, and
(slow) that a row recomputed at a finer resolution than the table's finest falls inside
its band.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import bie_solver
from bie_solver.regions import topology
from comparison import reference_tables as rt

A0S = (2.0, 5.0, 10.0, 15.0, 20.0)
#: bie_solver.fast's documented accuracy of its defaults: max relative error of a(t) on
#: t in [0, 3] for a0 = 5 below 1e-4 (module docstring, "Defaults")
DEFAULT_A_RTOL = 1e-4


def test_every_a0_has_a_table_of_at_least_ten_times():
    assert set(A0S) <= set(rt.available())
    for a0 in A0S:
        tab = rt.load(a0)
        assert tab.t.size >= 10
        assert np.all(np.diff(tab.t) > 0)
        for q in rt.QUANTITIES:
            v, b = tab.values[q], tab.bands[q]
            assert np.all(np.isfinite(v)) and np.all(np.isfinite(b)) and np.all(b >= 0)
            # a zero band only for an exact zero (b of a disk, p(0) of an annulus)
            assert np.all((b > 0) | (v == 0.0)), q


def test_tables_of_large_a0_visit_other_topologies():
    for a0 in (10.0, 15.0, 20.0):
        tab = rt.load(a0)
        assert len(set(tab.topology)) >= 2, tab.topology
        assert any(t != "disk" for t in tab.topology)


def test_regions_agree_with_a_and_b():
    for a0 in A0S:
        tab = rt.load(a0)
        assert len(tab.regions) == tab.t.size
        for i, (reg, band) in enumerate(zip(tab.regions, tab.region_bands)):
            assert reg[-1][1] == tab.values["a"][i] and band[-1][1] == tab.bands["a"][i]
            assert reg[0][0] == tab.values["b"][i] and band[0][0] == tab.bands["b"][i]
            edges = [e for iv in reg for e in iv]
            assert edges == sorted(edges)
            assert topology(reg) == tab.topology[i]


def _decimals(s: str) -> int:
    return len(s.split(".")[1]) if "." in s else 0


def test_digit_rule_rounds_at_the_band_and_widens_the_band_by_the_rounding():
    vs, bs, band = rt.format_value(0.96668371234, 6.13e-6)
    assert (vs, bs) == ("0.9666837", "6.2e-06")  # 6.13e-6 + 0.5e-7 rounded up
    assert abs(float(vs) - 0.96668371234) + 6.13e-6 <= band
    assert rt.format_value(0.0, 0.0)[:2] == ("0", "0")
    assert rt.format_value(-1e-9, 3e-4)[0] == "0.00000"  # no "-0.00000"
    assert rt.significant_digits("0.0012300") == 5 and rt.significant_digits("-12.5") == 3


def test_printed_digits_are_those_the_band_supports():
    """Each value ends at the band's second significant digit (two digits of band)."""
    for a0 in A0S:
        with (rt.TABLES_DIR / f"a0-{a0:g}.csv").open() as fh:
            rows = list(csv.DictReader(fh))
        for row in rows:
            for q in rt.QUANTITIES:
                vs, bs = row[rt.COLUMNS[q]], row[rt.BAND_COLUMNS[q]]
                if float(bs) == 0.0:
                    assert float(vs) == 0.0
                    continue
                assert _decimals(vs) == 1 - math.floor(math.log10(float(bs))), (a0, q, vs, bs)


def _table_as_result(tab: rt.Table, shift: float = 0.0) -> dict:
    """A run dict holding the table values (plus ``shift`` on a) at the table times."""
    return {
        "t": tab.t,
        "a": tab.values["a"] + shift,
        "b": tab.values["b"],
        "delta0": tab.values["delta0"],
        "T_center": tab.values["T_center"],
        "pressure": {
            float(t): (np.array([0.0, 0.5]), np.array([p, p]))
            for t, p in zip(tab.t, tab.values["p_center"])
        },
        "regions": [
            tuple((lo, hi + shift if j == len(reg) - 1 else hi) for j, (lo, hi) in enumerate(reg))
            for reg in tab.regions
        ],
    }


def test_compare_passes_the_table_itself_and_fails_a_shifted_radius():
    tab = rt.load(10.0)
    rows = rt.compare(_table_as_result(tab), tab)
    assert rows and all(r.passed for r in rows)
    shift = 2.0 * float(tab.bands["a"].max())
    bad = rt.compare(_table_as_result(tab, shift), tab)
    failed = {r.quantity for r in bad if r.passed is False}
    assert "a" in failed and any(q.startswith("r_out") for q in failed)
    assert all(r.passed for r in bad if r.quantity in ("b", "delta0", "T_center", "p_center"))
    # the run's own allowance on top of the band
    assert all(r.passed for r in rt.compare(_table_as_result(tab, shift), tab, atol=shift))
    s = rt.summary(bad)
    assert s["failed"] >= tab.t.size and s["worst"]["a"].passed is False


def test_compare_reports_what_a_run_does_not_hold():
    tab = rt.load(2.0)
    run = _table_as_result(tab)
    run["pressure"], run["T_center"] = {}, None
    rows = rt.compare(run, tab, regions=False)
    idle = [r for r in rows if r.passed is None]
    assert {r.quantity for r in idle} == {"p_center", "T_center"}
    assert all(r.note for r in idle)
    with pytest.raises(FileNotFoundError, match="no reference table for a0 = 7"):
        rt.load(7.0)


def test_default_resolution_within_its_documented_accuracy_of_the_table():
    """bie_solver.fast's defaults (dt = 1/60, 14 functions) for a0 = 5: a(t) on [0, 3]
    within 1e-4 relative (its documented target) plus the table's band."""
    tab = rt.load(5.0)
    times = tab.t[tab.t <= 3.0]
    res = bie_solver.solve(5.0, float(times[-1]), method="fast")
    rows = rt.compare(res, tab, quantities=("a",), rtol=DEFAULT_A_RTOL, regions=False)
    judged = [r for r in rows if r.passed is not None]
    assert len(judged) == times.size
    assert all(r.passed for r in judged), [(r.t, r.rel_error) for r in judged if not r.passed]


@pytest.mark.slow
@pytest.mark.parametrize("a0", [2.0, 5.0])
def test_rows_recomputed_finer_than_the_table_fall_inside_their_bands(a0):
    """Half the table's finest dt, the basis ladder's finest rings and a far grid twice the
    table's check:
    every quantity of the first rows inside its band, with no extra allowance."""
    tab = rt.load(a0)
    times = tab.t[:3]
    res = bie_solver.solve(
        a0,
        float(times[-1]),
        method="fast",
        dt=min(tab.meta["dts"]) / 2.0,
        rings=max(tab.meta["rings"]),
        xi_far=2.0 * tab.meta["xi_far_check"],
        pressure_times=times,
        temperature_radii=(0.0,),
    )
    rows = [r for r in rt.compare(res, tab) if r.t <= times[-1] + 1e-9]
    judged = [r for r in rows if r.passed is not None]
    assert len(judged) >= 3 * len(rt.QUANTITIES)
    bad = [(r.t, r.quantity, r.computed, r.reference, r.band) for r in judged if not r.passed]
    assert not bad, bad
