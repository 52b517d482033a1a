"""``crosscheck fem`` end to end (coarse) and its bad-input exit status."""

from __future__ import annotations

import json

import numpy as np
import pytest

from comparison.cli import main


def test_fem_command_writes_dimensionless_and_physical_series(tmp_path, capsys):
    out = tmp_path / "fem.json"
    rc = main(["fem", "--a0", "5", "--t-end", "0.6", "--level", "0", "--json", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    for key in (
        "solver",
        "a0",
        "time_unit",
        "length_unit",
        "t",
        "a",
        "b",
        "delta0",
        "T_center",
        "regions",
        "events",
        "stats",
        "physical",
    ):
        assert key in d, key
    assert d["solver"] == "fem" and d["a0"] == 5.0 and d["time_unit"] == "k t / a_cr^2"
    t, a = np.array(d["t"]), np.array(d["a"])
    assert t[0] == 0.0 and abs(t[-1] - 0.6) < 1e-12
    assert abs(a[0] / 5.0 - 1) < 0.01 and a[-1] < a[0]
    # the dimensionless series are the physical ones over independently computed scales
    s = d["scales"]
    assert np.allclose(np.array(d["physical"]["a_m"]) / s["a_cr"], a, rtol=1e-12)
    assert np.allclose(np.array(d["physical"]["t_s"]) / s["time_scale"], t, rtol=1e-12)
    assert "0.5" in d["pressure"]
    # regions per level in a_cr (the outer edge is a), events as [t, kind, r]
    assert len(d["regions"]) == len(t)
    assert all(reg[-1][1] == pytest.approx(x, rel=1e-12) for reg, x in zip(d["regions"], a))
    assert np.allclose(np.array(d["physical"]["regions_m"])[:, -1, 1] / s["a_cr"], a)
    assert d["events"] == d["stats"]["events"] and d["events"] == []  # a0 = 5: a disk
    assert d["stats"]["steps"] == len(t) - 1
    assert "fem: a0 = 5" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, option",
    [
        (["fem", "--a0", "-2"], "--a0"),
        (["fem", "--t-end", "zero"], "--t-end"),
        (["fem", "--level", "7"], "--level"),
        (["fem", "--dt", "0"], "--dt"),
        (["fem", "--scheme", "rk4"], "--scheme"),
    ],
)
def test_fem_command_bad_input_exits_2_naming_the_option(argv, option, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert option in err and len(err.splitlines()) == 1


def test_fem_json_events_are_dimensionless(tmp_path):
    """a0 = 10 opens its centre near k t/a_cr^2 = 3.7: the event is reported in that unit
    (and in seconds under "physical"), with the annulus in a_cr after it."""
    out = tmp_path / "fem.json"
    assert main(["fem", "--a0", "10", "--t-end", "4", "--level", "0", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    ((te, kind, r),) = d["events"]
    assert kind == "centre-opens" and r == 0.0 and 3.3 < te < 4.0
    te_s = d["physical"]["events_s_m"][0][0]
    assert te == pytest.approx(te_s / d["scales"]["time_scale"], rel=1e-12)
    assert d["stats"]["events"] == d["events"]
    i = int(np.searchsorted(d["t"], te))
    assert d["regions"][i][0][0] > 0.0 and d["regions"][i - 1][0][0] == 0.0


def test_fem_command_scheme_takes_its_own_default_step(tmp_path, capsys):
    """--scheme bdf3 runs BDF3 at its default step (twice BDF2's: 0.08 at level 0)."""
    out = tmp_path / "b3.json"
    argv = ["fem", "--t-end", "0.32", "--level", "0", "--scheme", "bdf3", "--json", str(out)]
    assert main(argv) == 0
    d = json.loads(out.read_text())
    assert d["stats"]["scheme"] == "bdf3" and d["stats"]["steps"] == 4
    assert "level 0  bdf3" in capsys.readouterr().out
