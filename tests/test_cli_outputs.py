"""Output paths and files of the ``crosscheck`` commands (the rough edges a newcomer hits).

A path that cannot be written, and an ``--a0`` outside the scenes' range, is bad input:
exit status 2, one line on stderr naming the option, no traceback, and no solve started
(the solvers are tripwires here; the unprivileged case runs in a child process with the
same tripwires). Files the commands write get the mode the user's umask gives.
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import bie_solver
import fem_reference
from comparison import convergence, runner, workprecision
from comparison.cli import main
from comparison.errors import SceneError
from comparison.scenes import A0_RANGE, parse_scene


class SolveStarted(Exception):
    """A tripwire fired: the command got past its input checks."""


@pytest.fixture
def tripwires(monkeypatch):
    """Every expensive entry point raises SolveStarted."""

    def trip(*args, **kwargs):
        raise SolveStarted()

    for owner, name in (
        (bie_solver, "solve"),
        (fem_reference, "solve"),
        (runner, "run_scene"),
        (convergence, "run_study"),
        (workprecision, "run_workprecision"),
    ):
        monkeypatch.setattr(owner, name, trip)


def rejected(argv, option, capsys) -> str:
    """``main(argv)`` exits 2 with one line naming ``option`` before any solve."""
    try:
        rc = main(argv)
    except SolveStarted:
        pytest.fail(f"{argv}: a solve started before the bad input was rejected")
    except SystemExit as exc:  # argparse's own one-line errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2, (argv, rc, err)
    assert "Traceback" not in err and err.endswith("\n")
    lines = err.splitlines()
    assert len(lines) == 1 and option in lines[0], err
    return lines[0]


@pytest.fixture
def paths(tmp_path):
    f = tmp_path / "file"
    f.write_text("not a folder")
    d = tmp_path / "dir"
    d.mkdir()
    return f, d


def test_run_out_under_a_regular_file(paths, tripwires, capsys):
    f, _ = paths
    line = rejected(["run", "bie-only", "--out", str(f / "sub"), "--quiet"], "--out", capsys)
    assert "exists and is not a directory" in line
    assert not (f.parent / "bie-only").exists()


@pytest.mark.parametrize(
    "make, why",
    [
        (lambda f, d: d, "is a directory"),
        (lambda f, d: f / "x.json", "exists and is not a directory"),
        (lambda f, d: f / "deeper" / "x.json", "exists and is not a directory"),
    ],
)
@pytest.mark.parametrize("command", ["bie", "fem"])
def test_json_path_that_cannot_be_a_file(paths, tripwires, capsys, make, why, command):
    f, d = paths
    argv = [command, "--a0", "5", "--t-end", "0.2", "--json", str(make(f, d))]
    assert why in rejected(argv + (["--level", "0"] if command == "fem" else []), "--json", capsys)
    assert list(d.iterdir()) == [] and f.read_text() == "not a folder"


def test_fem_vtk_is_an_existing_file(paths, tripwires, capsys):
    f, _ = paths
    line = rejected(["fem", "--t-end", "0.2", "--level", "0", "--vtk", str(f)], "--vtk", capsys)
    assert "exists and is not a directory" in line and f.read_text() == "not a folder"


@pytest.mark.parametrize(
    "argv",
    [
        ["converge", "bie-only", "--out", "{f}"],
        ["bench", "--quick", "--no-fem", "--out", "{f}/b"],
    ],
)
def test_study_out_under_a_regular_file(paths, tripwires, capsys, argv):
    f, _ = paths
    rejected([a.format(f=f) for a in argv], "--out", capsys)


def test_bench_stored_code_without_resume_keeps_the_store(tmp_path, tripwires, capsys):
    """Rejected before the store of the earlier bench is cleared."""
    rec = tmp_path / "b" / "store" / "a0=5" / "runs" / "x.json"
    rec.parent.mkdir(parents=True)
    rec.write_text("{}")
    rejected(["bench", "--out", str(tmp_path / "b"), "--stored-code"], "--stored-code", capsys)
    assert rec.is_file()


# --------------------------------------------------------------------------- --a0 range
@pytest.mark.parametrize("command", ["bie", "fem"])
@pytest.mark.parametrize("a0", [A0_RANGE[0], A0_RANGE[0] / 2, A0_RANGE[1] * 1.001, 1000.0])
def test_a0_outside_the_scene_range(tmp_path, tripwires, capsys, command, a0):
    line = rejected([command, "--a0", repr(a0), "--t-end", "0.1"], "--a0", capsys)
    assert f"({A0_RANGE[0]:g}, {A0_RANGE[1]:g}]" in line
    with pytest.raises(SceneError, match=r"\[physics\]\.a0"):  # the same bound
        parse_scene(f"[physics]\na0 = {a0!r}\n[time]\nt_end = 1.0\n", "x.toml")


@pytest.mark.parametrize("command", ["bie", "fem"])
@pytest.mark.parametrize("a0", [A0_RANGE[0] * 1.001, A0_RANGE[1]])
def test_a0_inside_the_range_reaches_the_solver(tripwires, capsys, command, a0):
    with pytest.raises(SolveStarted):
        main([command, "--a0", repr(a0), "--t-end", "0.1"])


# ----------------------------------------------------------------- unwritable folders
CHILD = """
import sys
import bie_solver, fem_reference

def trip(*a, **k):
    print("SOLVE STARTED", file=sys.stderr)
    sys.exit(99)
bie_solver.solve = fem_reference.solve = trip
from comparison.cli import main
sys.exit(main(sys.argv[1:]))
"""


#: capabilities that let root write where the mode bits say no (linux/capability.h):
#: CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER
_DAC_CAPS = (1, 2, 3)
_PR_CAPBSET_DROP = 24


def _subject_to_modes():
    """preexec_fn: as root, drop the capabilities that bypass the mode bits from the
    bounding set, so the child (still root, still able to read the venv) cannot write
    into a 0o555 folder; as another user the mode bits apply anyway."""
    if os.geteuid() != 0:
        return
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    for cap in _DAC_CAPS:
        if libc.prctl(_PR_CAPBSET_DROP, cap, 0, 0, 0) != 0:
            os._exit(77)  # cannot drop them here: the test is skipped


@pytest.fixture
def readonly_dir(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    yield ro
    ro.chmod(0o755)


@pytest.mark.parametrize(
    "argv, option",
    [
        (["bie", "--t-end", "0.2", "--json", "{ro}/o.json"], "--json"),
        (["bie", "--t-end", "0.2", "--json", "{ro}/new/o.json"], "--json"),
        (["fem", "--t-end", "0.2", "--level", "0", "--json", "{ro}/o.json"], "--json"),
        (["fem", "--t-end", "0.2", "--level", "0", "--vtk", "{ro}/vtk"], "--vtk"),
        (["run", "bie-only", "--out", "{ro}", "--quiet"], "--out"),
    ],
)
def test_unwritable_folder_is_rejected_before_the_solve(readonly_dir, argv, option):
    cp = subprocess.run(
        [sys.executable, "-c", CHILD, *[a.format(ro=readonly_dir) for a in argv]],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
        cwd=readonly_dir.parent,
        preexec_fn=_subject_to_modes,
    )
    if cp.returncode == 77:
        pytest.skip("cannot drop CAP_DAC_OVERRIDE here: root would write anyway")
    assert cp.returncode == 2, cp.stderr
    assert "SOLVE STARTED" not in cp.stderr and "Traceback" not in cp.stderr
    lines = cp.stderr.splitlines()
    assert len(lines) == 1 and option in lines[0] and "cannot write into" in lines[0], cp.stderr
    assert list(readonly_dir.iterdir()) == []


# --------------------------------------------------------------------------- the umask
@pytest.fixture
def umask027():
    old = os.umask(0o027)
    yield
    os.umask(old)


def _modes(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): stat.S_IMODE(p.stat().st_mode) for p in folder.rglob("*")}


def _assert_umask_modes(folder: Path, expect_files: set[str]) -> None:
    modes = _modes(folder)
    assert expect_files <= set(modes), sorted(modes)
    for name, m in modes.items():
        want = 0o750 if (folder / name).is_dir() else 0o640
        assert m == want, f"{name}: {oct(m)} under umask 027 (want {oct(want)})"


def test_bie_and_fem_outputs_respect_the_umask(tmp_path, umask027, capsys):
    assert main(["bie", "--t-end", "0.2", "--json", str(tmp_path / "b" / "bie.json")]) == 0
    assert (
        main(
            [
                "fem",
                "--t-end",
                "0.2",
                "--level",
                "0",
                "--json",
                str(tmp_path / "f.json"),
                "--vtk",
                str(tmp_path / "vtk"),
            ]
        )
        == 0
    )
    _assert_umask_modes(
        tmp_path,
        {
            "b",
            "b/bie.json",
            "f.json",
            "vtk",
            "vtk/fields.pvd",
            "vtk/fields_0000.vtu",
            "vtk/fields_0004.vtu",
        },
    )


def test_scene_outputs_respect_the_umask(tmp_path, umask027):
    """results.json, the report, its figures, the renderings and the VTK of a scene."""
    from test_runner import FakeSolvers, scene

    out = tmp_path / "o"
    runner.run_scene(
        scene(vtk="true", report="true"), out, quiet=True, backends=FakeSolvers().backends()
    )
    _assert_umask_modes(
        out,
        {
            "results.json",
            "report.html",
            "report.md",
            "figures",
            "figures/radius.png",
            "vtk",
            "vtk/fields.pvd",
        },
    )


def test_sweep_records_respect_the_umask(tmp_path, umask027):
    from comparison.sweep import run_sweep

    run_sweep(abs, [-1.0, 2.0], tmp_path / "s", code="c", task="abs")
    _assert_umask_modes(tmp_path / "s", {"runs", "failed"})
    assert len(list((tmp_path / "s" / "runs").glob("*.json"))) == 2
