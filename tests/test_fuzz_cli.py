"""Bad CLI options (issue 6, "Bad input"): exit status 2, one line naming the option, no
traceback, nothing computed and nothing written.

The expensive entry points (``run_scene``, the convergence study, the work-precision
study, the solvers) are replaced by tripwires: a bad option must be rejected before any of
them is called.  A few cases run through a real subprocess (the console entry point).
Output paths that cannot be written are in ``tests/test_cli_outputs.py``.
"""

from __future__ import annotations

import contextlib
import io
import shutil
import subprocess
import sys
from unittest import mock

import pytest

from comparison.cli import main


class Reached(Exception):
    """Raised by a tripwire: the command got past its input validation."""


def _trip(*args, **kwargs):
    raise Reached()


TRIPWIRES = (
    "comparison.runner.run_scene",
    "comparison.convergence.run_study",
    "comparison.workprecision.run_workprecision",
    "bie_solver.solve",
    "bie_solver.hertz_shape",
    "fem_reference.solve",
)
#: for `bie` / `fem` the solvers validate their own arguments, so they stay real (the
#: runs asked for are tiny: t_end = 0.1, FE level 0)
HARNESS_TRIPWIRES = TRIPWIRES[:3]


def run_cli(argv, tripwires=TRIPWIRES):
    """In-process CLI call with the expensive entry points replaced by tripwires.

    Returns (exit status or "reached", stdout, stderr); an uncaught exception propagates
    (that is a traceback for the user, and fails the test).
    """
    out, err = io.StringIO(), io.StringIO()
    with contextlib.ExitStack() as stack:
        stack.enter_context(contextlib.redirect_stdout(out))
        stack.enter_context(contextlib.redirect_stderr(err))
        for target in tripwires:
            stack.enter_context(mock.patch(target, _trip))
        try:
            rc = main(argv)
        except Reached:
            rc = "reached"
        except SystemExit as exc:  # argparse's own errors
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def assert_rejected(argv, name, tripwires=TRIPWIRES):
    rc, out, err = run_cli(argv, tripwires)
    assert rc == 2, f"{argv}: exit {rc!r}, stderr {err!r}"
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1 and err.endswith("\n"), f"{argv}: not one line: {err!r}"
    names = {name, name.lstrip("-"), name.lstrip("-").replace("-", "_")}
    assert any(n in lines[0] for n in names), f"{argv}: {name!r} not named in {err!r}"
    return lines[0]


# ------------------------------------------------------------------------------ converge
CONVERGE_BAD = [
    ("--levels", "3"),
    ("--levels", "0"),
    ("--levels", "-4"),
    ("--levels", "four"),
    ("--levels", "4.5"),
    ("--bie-dt0", "0"),
    ("--bie-dt0", "-0.1"),
    ("--bie-dt0", "abc"),
    ("--bie-rings0", "0"),
    ("--bie-rings0", "-3"),
    ("--bie-rings0", "2.5"),
    ("--fem-dt0", "0"),
    ("--fem-dt0", "-1e-3"),
    ("--fem-dt0", "x"),
    ("--fem-level0", "-1"),
    ("--fem-level0", "one"),
    ("--solvers", "bie-nope"),
    ("--solvers", "fem,warp"),
    ("--jobs", "0"),
    ("--jobs", "-2"),
    ("--jobs", "many"),
]

CONVERGE_BAD_NONFINITE_OR_HUGE = [
    ("--bie-dt0", "nan"),
    ("--fem-dt0", "nan"),
    ("--bie-dt0", "inf"),
    ("--bie-rings0", "1"),
    ("--bie-rings0", "100000"),
    ("--levels", "100000"),
]


@pytest.mark.parametrize("opt, value", CONVERGE_BAD + CONVERGE_BAD_NONFINITE_OR_HUGE)
def test_converge_bad_option(tmp_path, opt, value):
    assert_rejected(["converge", "bie-only", opt, value, "--out", str(tmp_path / "c")], opt)
    assert not any(tmp_path.iterdir()), "a rejected command wrote output"


def test_converge_valid_options_reach_the_study(tmp_path):
    """The tripwire does fire for good options (so the rejections above mean something)."""
    for extra in (
        [],
        ["--bie-dt0", "0.1", "--bie-rings0", "8", "--levels", "5"],
        ["--solvers", "bie-fast", "--serial"],
        ["--fem-level0", "1"],
    ):
        rc, _, err = run_cli(["converge", "bie-only", "--out", str(tmp_path / "c")] + extra)
        assert rc == "reached", (extra, rc, err)


def test_converge_accepts_fem_level_zero(tmp_path):
    rc, _, err = run_cli(
        ["converge", "bie-only", "--fem-level0", "0", "--out", str(tmp_path / "c")]
    )
    assert rc == "reached", err


def test_converge_bad_scene_names_it(tmp_path):
    assert_rejected(["converge", str(tmp_path / "absent.toml")], "absent.toml")
    assert_rejected(["converge", "no-such-scene"], "no-such-scene")


# --------------------------------------------------------------------------- bench / run
@pytest.mark.parametrize(
    "argv, name",
    [
        (["bench", "--cases", "a0=7"], "--cases"),
        (["bench", "--cases", "a0=5,nope"], "--cases"),
        (["bench", "--bogus"], "--bogus"),
        (["run", "--bogus"], "--bogus"),
        (["run", "bie-only", "--quiet=yes"], "--quiet"),
        (["scenes", "--bogus"], "--bogus"),
        (["warp"], "warp"),
    ],
)
def test_bad_options_of_bench_run_scenes(tmp_path, argv, name):
    assert_rejected(argv + (["--out", str(tmp_path / "o")] if argv[0] == "bench" else []), name)
    assert not any(tmp_path.iterdir())


def test_bench_valid_cases_reach_the_study(tmp_path):
    rc, _, err = run_cli(
        ["bench", "--quick", "--cases", "a0=5", "--no-fem", "--out", str(tmp_path / "b")]
    )
    assert rc == "reached", err


def test_run_out_is_a_file(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    assert_rejected(["run", "bie-only", "--out", str(f)], "--out")


# ----------------------------------------------------------------------------- bie / fem
BIE_BAD = [
    ("--a0", "-1"),
    ("--a0", "0"),
    ("--a0", "nan"),
    ("--a0", "inf"),
    ("--a0", "five"),
    ("--t-end", "0"),
    ("--t-end", "-3"),
    ("--t-end", "nan"),
    ("--dt", "0"),
    ("--dt", "-0.02"),
    ("--dt", "nan"),
    ("--dt", "x"),
    ("--rings", "0"),
    ("--rings", "1"),
    ("--rings", "2.5"),
    ("--rings", "many"),
    ("--method", "slow"),
    ("--method", ""),
]


@pytest.mark.parametrize("opt, value", BIE_BAD)
def test_bie_bad_option(tmp_path, opt, value):
    args = {"--a0": "5", "--t-end": "0.1", "--json": str(tmp_path / "o.json")}
    args[opt] = value
    argv = ["bie"] + [x for kv in args.items() for x in kv]
    assert_rejected(argv, opt, HARNESS_TRIPWIRES)
    assert not (tmp_path / "o.json").exists()


FEM_BAD = [
    ("--a0", "-1"),
    ("--a0", "nan"),
    ("--a0", "abc"),
    ("--t-end", "-1"),
    ("--t-end", "inf"),
    ("--level", "-1"),
    ("--level", "7"),
    ("--level", "1.5"),
    ("--dt", "0"),
    ("--dt", "nan"),
    ("--dt", "-1"),
]


@pytest.mark.parametrize("opt, value", FEM_BAD)
def test_fem_bad_option(tmp_path, opt, value):
    args = {"--a0": "5", "--t-end": "0.1", "--level": "0", "--json": str(tmp_path / "o.json")}
    args[opt] = value
    argv = ["fem"] + [x for kv in args.items() for x in kv]
    assert_rejected(argv, opt, HARNESS_TRIPWIRES)
    assert not (tmp_path / "o.json").exists()


# ------------------------------------------------------------------------ real processes
def _cli():
    exe = shutil.which("crosscheck", path=str(__import__("pathlib").Path(sys.executable).parent))
    return [exe] if exe else [sys.executable, "-m", "comparison.cli"]


@pytest.mark.parametrize(
    "argv, name",
    [
        (["converge", "bie-only", "--levels", "two"], "--levels"),
        (["bench", "--cases", "nope"], "--cases"),
        (["run", "no-such-scene"], "no-such-scene"),
    ],
)
def test_subprocess_bad_option_one_line_no_traceback(tmp_path, argv, name):
    cp = subprocess.run(
        _cli() + argv + ["--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert cp.returncode == 2, cp.stderr
    assert "Traceback" not in cp.stderr
    assert len(cp.stderr.splitlines()) == 1, cp.stderr
    assert name in cp.stderr
    assert not (tmp_path / "o").exists()


def _limited():
    """Child-process limits: 4 GB of address space, so a missing bound cannot eat the box."""
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (4 * 2**30, 4 * 2**30))


def _run_limited(argv, tmp_path):
    return subprocess.run(
        _cli() + argv,
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
        preexec_fn=_limited,
    )


def test_bie_absurd_step_count_exits_2(tmp_path):
    cp = _run_limited(
        ["bie", "--a0", "5", "--t-end", "100", "--dt", "1e-7", "--json", str(tmp_path / "o.json")],
        tmp_path,
    )
    assert cp.returncode == 2, cp.stderr[-300:]
    assert "Traceback" not in cp.stderr and len(cp.stderr.splitlines()) == 1
    assert "dt" in cp.stderr


@pytest.mark.parametrize("a0", ["1000", "300", "0.05"])
def test_fem_a0_beyond_range_exits_2(tmp_path, a0):
    cp = _run_limited(
        ["fem", "--a0", a0, "--t-end", "0.1", "--level", "0", "--json", str(tmp_path / "o.json")],
        tmp_path,
    )
    assert cp.returncode == 2, cp.stderr[-300:]
    assert "Traceback" not in cp.stderr and len(cp.stderr.splitlines()) == 1
    assert "a0" in cp.stderr
