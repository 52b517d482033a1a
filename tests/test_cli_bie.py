"""``crosscheck bie``: JSON contract, summary, and one-line exit-2 errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from comparison.cli import main


def test_bie_paper_writes_json_and_summary(tmp_path, capsys):
    out = tmp_path / "sub" / "bie.json"
    rc = main(
        [
            "bie",
            "--a0",
            "5",
            "--t-end",
            "0.4",
            "--method",
            "paper",
            "--dt",
            "0.05",
            "--rings",
            "10",
            "--json",
            str(out),
        ]
    )
    assert rc == 0
    data = json.loads(out.read_text())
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
        "stats",
    ):
        assert key in data, key
    assert data["solver"] == "bie:paper" and data["a0"] == 5.0
    assert data["time_unit"] == "k t / a_cr^2" and data["length_unit"] == "a_cr"
    n = len(data["t"])
    assert n == 9 and len(data["a"]) == n and len(data["b"]) == n and len(data["T_center"]) == n
    assert data["T_center"][0] == 0.0 and data["T_center"][-1] > 0.0
    assert data["stats"]["steps"] == 8 and data["stats"]["rings"] == 10
    text = capsys.readouterr().out
    assert "bie:paper" in text and "run time" in text and "T(0,t)" in text
    assert "steps 8" in text and "rings 10" in text


@pytest.mark.parametrize(
    "argv,option",
    [
        (["--a0", "0"], "--a0"),
        (["--a0", "-3"], "--a0"),
        (["--t-end", "0"], "--t-end"),
        (["--dt", "-0.1"], "--dt"),
        (["--dt", "nan"], "--dt"),
        (["--rings", "1"], "--rings"),
        (["--rings", "2.5"], "--rings"),
        (["--method", "exact"], "--method"),
        (["--a0", "five"], "--a0"),
    ],
)
def test_bad_values_exit_2_with_one_line(argv, option, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bie", "--method", "paper", *argv] if "--method" not in argv else ["bie", *argv])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and option in err, err
    assert "Traceback" not in err


def test_bad_value_via_subprocess():
    proc = subprocess.run(
        [sys.executable, "-m", "comparison.cli", "bie", "--rings", "1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--rings" in lines[0] and "Traceback" not in proc.stderr


def test_summary_reports_a_basis_enlargement():
    """A rings=None run that enlarged its basis says so in the summary (and in the JSON
    stats, ``ring_increases``)."""
    from types import SimpleNamespace

    import bie_solver
    from comparison.commands.bie import _summary

    res = bie_solver.solve(2.0, 0.2, dt=0.05)
    res.stats["ring_increases"] = [[0.1, 22]]  # what a step that cycled would leave
    text = _summary(res, SimpleNamespace(json_file=None))
    assert "basis enlarged to 22 functions at t = 0.1000" in text
