"""crosscheck verify: judging quantities, the rounding rule, case selection, the stored
results a rerun reuses, the exit status, and the dossier's pages (comparison.verify)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from comparison.cli import main
from comparison.commands.verify import select
from comparison.errors import SceneError
from comparison.executor import SerialExecutor
from comparison.verify import engine
from comparison.verify import numbers as fmt
from comparison.verify.case import Case, CaseRun, result
from comparison.verify.catalogue import all_cases
from comparison.verify.dossier import write_dossier
from comparison.verify.quantity import q_abs, q_bound, q_match, q_rel, q_window


# ------------------------------------------------------------------ quantities, numbers
def test_quantities_are_judged_by_their_kind():
    assert q_abs("x", 1.0, 1.0004, 5e-4).passed
    assert not q_abs("x", 1.0, 1.0006, 5e-4).passed
    q = q_rel("x", 2.0, 2.03, 0.01)
    assert q.error == pytest.approx(0.015) and not q.passed
    assert q_bound("e", 0.0, 0.0).passed and not q_bound("e", 1e-300, 0.0).passed
    assert not q_bound("e", math.nan, 1.0).passed
    w = q_window("order", 2.1, 1.8, 2.2, design=2.0)
    assert w.passed and w.error is None and w.ratio == pytest.approx(0.5)
    assert not q_window("order", 2.3, 1.8, 2.2).passed
    assert not q_window("order", math.nan, 1.8, 2.2).passed
    assert q_match("events", True, "same").passed and q_match("e", False, "same").ratio == math.inf
    # a non-finite computed value fails instead of raising
    assert not q_rel("x", 1.0, math.inf, 1.0).passed


def test_one_rounding_rule():
    """The reports' rule (comparison.report.numbers): values 4 significant digits, errors
    2, given numbers (tolerances, published constants) as given."""
    assert fmt.value(1.5660051) == "1.566" and fmt.value(2.0) == "2.000"
    assert fmt.value(0.0024307) == "0.002431" and fmt.error(0.0024307) == "0.0024"
    assert fmt.value(12345.6) == "12350" and fmt.error(7.3e-10) == "7.3e-10"
    assert fmt.value(None) == "–" and fmt.value(0.0) == "0" and fmt.given(6.1685) == "6.1685"
    assert fmt.tolerance(0.01) == "≤ 0.01" and fmt.tolerance([1.3, 2.6]) == "in [1.3, 2.6]"
    assert fmt.tolerance("same events") == "same events"
    assert "4 significant digits" in fmt.RULE and "case.json" in fmt.RULE


def test_governing_quantity_is_the_headline_unless_one_fails():
    c = Case("k", "t", "g", "r", "s", "u", "m", run=lambda root: {})
    ok = [q_bound("head", 0.1, 1.0).to_json(), q_bound("other", 0.9, 1.0).to_json()]
    assert CaseRun(c, {"quantities": ok}).governing.name == "head"
    bad = ok + [q_bound("bad1", 2.0, 1.0).to_json(), q_bound("bad2", 5.0, 1.0).to_json()]
    run = CaseRun(c, {"quantities": bad})
    assert run.verdict == "fail" and run.governing.name == "bad2"
    assert CaseRun(c, {"quantities": []}).verdict == "not judged"
    assert CaseRun(c, None, error="boom").verdict == "fail"


# ----------------------------------------------------------------------------- selection
def test_catalogue_has_every_scene_and_the_closed_form_cases():
    keys = [c.key for c in all_cases()]
    assert len(keys) == len(set(keys))
    from comparison.scenes import shipped_scenes

    assert {f"scene-{n}" for n in shipped_scenes()} <= set(keys)
    for k in ("fe-hertz", "fe-carslaw-jaeger", "fe-kummer-bulge", "bie-eigenvalue", "gci-celik"):
        assert k in keys


def test_select_by_keys_and_patterns():
    cases = all_cases()
    assert [c.key for c in select(cases, "gci-celik")] == ["gci-celik"]
    fe = [c.key for c in select(cases, "fe-*")]
    assert fe and all(k.startswith("fe-") for k in fe)
    with pytest.raises(SceneError, match="--cases: no case matches nope"):
        select(cases, "gci-celik,nope")
    with pytest.raises(SceneError, match="--cases"):
        select(cases, " , ")


@pytest.mark.parametrize(
    "argv, needle",
    [(["--cases", "nope"], "--cases"), (["--jobs", "0", "--cases", "gci-celik"], "--jobs")],
)
def test_bad_input_is_one_line_and_status_2(argv, needle, tmp_path, capsys):
    code = main(["verify", "--out", str(tmp_path / "d"), *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and needle in err[0], err
    assert not (tmp_path / "d" / "store").exists()  # caught before any work


def test_out_that_is_a_file_is_bad_input(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["verify", "--out", str(f), "--cases", "gci-celik"]) == 2
    assert "--out" in capsys.readouterr().err


# ------------------------------------------------------------ running, storing, rerunning
CALLS: list[str] = []


def _good(root: Path) -> dict:
    CALLS.append("good")
    return result([q_rel("x [1]", 1.0, 1.001, 0.01)], {"x": [1, 2]})


def _bad(root: Path) -> dict:
    CALLS.append("bad")
    return result([q_rel("y [1]", 1.0, 1.5, 0.01), q_abs("z", 0.0, 0.0, 1.0)])


def _scene(root: Path) -> dict:
    CALLS.append("scene")
    folder = Path(root) / "scenes" / "fake"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "results.json").write_text("{}")
    return {"quantities": [], "series": {}, "scene": {"folder": "scenes/fake", "report": None}}


def _raises(root: Path) -> dict:
    raise RuntimeError("the solver exploded")


FAKES = [
    Case("good", "a good case", "harness", "one", "made up", "none", "by hand", run=_good),
    Case("bad", "a failing case", "harness", "one", "made up", "none", "by hand", run=_bad),
    Case("sc", "a scene", "scene", "none", "made up", "none", "by hand", run=_scene),
    Case("boom", "a broken case", "harness", "one", "made up", "none", "by hand", run=_raises),
]


@pytest.fixture
def fakes(monkeypatch):
    monkeypatch.setattr(engine, "all_cases", lambda: FAKES)
    monkeypatch.setattr("comparison.commands.verify.all_cases", lambda: FAKES)
    CALLS.clear()
    return FAKES


def test_rerun_reuses_stored_results_and_a_missing_scene_folder_reruns(fakes, tmp_path):
    runs = engine.run_cases(fakes[:3], tmp_path, SerialExecutor())
    assert sorted(CALLS) == ["bad", "good", "scene"] and not any(r.reused for r in runs)
    CALLS.clear()
    runs = engine.run_cases(fakes[:3], tmp_path, SerialExecutor())
    assert CALLS == [] and all(r.reused for r in runs)
    assert [r.verdict for r in runs] == ["pass", "fail", "not judged"]
    (tmp_path / "scenes" / "fake" / "results.json").unlink()
    engine.run_cases(fakes[:3], tmp_path, SerialExecutor())
    assert CALLS == ["scene"]


def test_editing_a_case_source_reruns_it(fakes, tmp_path, monkeypatch):
    src = tmp_path / "src"
    (src / "pkg").mkdir(parents=True)
    (src / "pkg" / "m.py").write_text("A = 1\n")
    monkeypatch.setattr(engine, "_SOURCE_ROOT", src)
    engine.case_code.cache_clear()
    case = Case("good", "t", "harness", "r", "s", "u", "m", run=_good, code=("pkg/*.py",))
    monkeypatch.setattr(engine, "all_cases", lambda: [case])
    engine.run_cases([case], tmp_path / "d", SerialExecutor())
    (src / "pkg" / "m.py").write_text("A = 2\n")
    engine.case_code.cache_clear()
    engine.run_cases([case], tmp_path / "d", SerialExecutor())
    engine.case_code.cache_clear()
    assert CALLS == ["good", "good"]


def test_code_files_add_and_leave_out(tmp_path):
    for f in ("a/x.py", "a/b/y.py", "a/b/z.py", "a/__pycache__/x.py"):
        (tmp_path / f).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / f).write_text("")
    got = engine.code_files(("a/**/*.py", "!a/b/*", "a/b/z.py"), root=tmp_path)
    assert [p.relative_to(tmp_path).as_posix() for p in got] == ["a/b/z.py", "a/x.py"]


def test_exit_status_and_dossier_of_a_failing_run(fakes, tmp_path, capsys):
    out = tmp_path / "dossier"
    assert main(["verify", "--out", str(out), "--serial", "--quiet", "--cases", "good"]) == 0
    assert main(["verify", "--out", str(out), "--serial", "--quiet", "--cases", "good,sc"]) == 0
    code = main(["verify", "--out", str(out), "--serial", "--quiet"])
    text = capsys.readouterr().out
    assert code == 1, text
    assert re.search(r"^bad\s+FAIL", text, re.M) and re.search(r"^boom\s+FAIL", text, re.M)
    assert "failed: bad, boom" in text and re.search(r"^good\s+PASS \(stored\)", text, re.M)
    index = (out / "index.md").read_text()
    assert "Overall: FAIL. 4 cases: 1 pass, 2 fail, 1 not judged" in index
    # the failing row shows the quantity that failed, rounded by the one rule
    row = next(line for line in index.splitlines() if line.startswith("| [bad]"))
    assert "y [1]" in row and "| 1.000 | 1.500 | 0.50 (rel.) | ≤ 0.01 | FAIL |" in row
    page = (out / "cases" / "boom.md").read_text()
    assert "RuntimeError: the solver exploded" in page
    stored = json.loads((out / "cases" / "bad" / "case.json").read_text())
    assert stored["result"]["quantities"][0]["computed"] == 1.5  # full precision kept


def test_pages_have_the_validation_manual_sections_and_links_resolve(fakes, tmp_path):
    runs = engine.run_cases(fakes[:2], tmp_path, SerialExecutor())
    write_dossier(runs, tmp_path)
    for kind in ("html", "md"):
        index = (tmp_path / f"index.{kind}").read_text()
        for key in ("good", "bad"):
            assert f"cases/{key}.{kind}" in index
            page = (tmp_path / "cases" / f"{key}.{kind}").read_text()
            for i, head in enumerate(
                [
                    "Purpose",
                    "Reference solution",
                    "Source",
                    "Uncertainty of the reference",
                    "Method",
                    "Results",
                    "Figures",
                ],
                start=1,
            ):
                assert f"{i}. {head}" in page, (key, kind, head)
            assert fmt.RULE.split(";")[0] in page.replace("&#x27;", "'")
        links = re.findall(r'href="([^"#]+)"', index) + re.findall(r"\]\(([^)#]+)\)", index)
        for link in links:
            assert (tmp_path / link).is_file(), link


def test_small_real_run_passes(tmp_path, capsys):
    """Two cheap real cases end to end (the whole suite is measured in docs/verification.md)."""
    out = tmp_path / "d"
    code = main(
        [
            "verify",
            "--out",
            str(out),
            "--serial",
            "--quiet",
            "--cases",
            "gci-celik,bie-carslaw-jaeger",
        ]
    )
    text = capsys.readouterr().out
    assert code == 0, text
    assert "Overall: PASS. 2 cases: 2 pass, 0 fail" in (out / "index.md").read_text()
    assert (out / "cases" / "gci-celik" / "figure1.png").stat().st_size > 1000
