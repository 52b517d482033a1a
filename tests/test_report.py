"""The quick scene's report: figures present and not blank, numbers equal to results.json.

Rendered twice: with the fake solvers of ``test_runner`` and with the real solvers.
"""

from __future__ import annotations

import base64
import html
import json
import re

import numpy as np
import pytest
from test_runner import FakeSolvers

from comparison.metrics import T_TINY
from comparison.report.tables import fmt
from comparison.runner import Backends, run_scene
from comparison.scenes import resolve_scene


@pytest.fixture(scope="module", params=["fake", "real"])
def quick_run(request, tmp_path_factory):
    be = FakeSolvers(fem_factor=1.004).backends() if request.param == "fake" else Backends.real()
    out = tmp_path_factory.mktemp(f"quick-{request.param}")
    outcome = run_scene(resolve_scene("quick"), out, quiet=True, backends=be)
    return outcome, json.loads((out / "results.json").read_text())


def test_report_files_and_figures(quick_run):
    outcome, res = quick_run
    out = outcome.out_dir
    keys = {f["key"] for f in res["report"]["figures"]}
    assert {"radius", "pressure", "temperature", "radius_error", "contact_map"} <= keys
    import matplotlib.image as mpimg

    for f in res["report"]["figures"]:
        img = mpimg.imread(out / f["file"])
        assert img.shape[0] > 200 and img.shape[1] > 300
        assert float(np.std(img[..., :3])) > 0.05, f"{f['file']} looks blank"
    for name in ("report.html", "report.md", "results.json"):
        assert name in res["files"] or name == "results.json"
        assert (out / name).is_file()


def test_html_is_self_contained_and_embeds_every_figure(quick_run):
    outcome, res = quick_run
    page = (outcome.out_dir / "report.html").read_text()
    srcs = re.findall(r'src="([^"]*)"', page)
    assert len(srcs) == len(res["report"]["figures"])
    assert all(s.startswith("data:image/png;base64,") for s in srcs)
    assert "<link" not in page and "<script" not in page
    for s, f in zip(srcs, res["report"]["figures"]):
        assert base64.b64decode(s.split(",", 1)[1]) == (outcome.out_dir / f["file"]).read_bytes()


def _numbers(res):
    """The numbers a reader checks, as the report must print them."""
    v = res["verdict"]["checks"]
    nums = [fmt(c["value"]) for c in v.values() if c["value"] is not None]
    nums += [fmt(c["tolerance"]) for c in v.values()]
    m = res["metrics"]
    nums += [fmt(m["radius"]["max_rel"]), fmt(m["radius"]["rms_rel"])]
    nums += [fmt(e["rel_l2"]) for e in m["pressure"]["times"].values()]
    nums += [fmt(e["max_rel"]) for e in m["temperature"]["radii"].values()]
    g = m["regions"]
    nums += [fmt(g["count_mismatch"]), fmt(g["event_max_steps"])]
    nums += [fmt(e["max_abs"]) for e in g["edges"].values()]
    nums += [fmt(res["stats"][lab]["wall_s"]) for lab in ("bie", "fem")]
    nums += [fmt(res["stats"][lab]["steps"]) for lab in ("bie", "fem")]
    nums += [fmt(c["measured"]) for c in res["claims"] if c["measured"] is not None]
    nums += [fmt(res["parameters"]["scales"][k]) for k in ("a_cr", "T0", "time_scale")]
    return nums


@pytest.mark.parametrize("name", ["report.html", "report.md"])
def test_report_numbers_match_results_json(quick_run, name):
    outcome, res = quick_run
    text = (outcome.out_dir / name).read_text()
    missing = [n for n in _numbers(res) if n not in text]
    assert not missing, f"{name} lacks {missing}"
    assert res["verdict"]["overall"].upper() in text
    assert "a0 - 1.7 t" in text  # the paper's law in our time unit is stated
    assert f"T_ref| >= {T_TINY:g}" in text.replace("&gt;", ">")  # the T rule is stated
    assert "edge 2 (outer edge of interval 1)" in text  # every edge has its row
    assert "derived from a, b" in text or "regions solver" in text  # the regions' source
    assert "Contact map" in text  # the figure's caption
    for c in res["claims"]:  # every claim row is there
        assert html.escape(c["claim"]) in text if name.endswith("html") else c["claim"] in text


def test_markdown_links_resolve(quick_run):
    outcome, res = quick_run
    md = (outcome.out_dir / "report.md").read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(links) == len(res["report"]["figures"])
    assert all((outcome.out_dir / link).is_file() for link in links)


def test_failed_check_is_named_with_its_excess(tmp_path):
    fk = FakeSolvers(fem_factor=1.08)  # quick tolerates 5% in a(t)
    out = run_scene(resolve_scene("quick"), tmp_path, quiet=True, backends=fk.backends())
    assert out.exit_code == 1
    c = out.results["verdict"]["checks"]["radius_rel"]
    page = (tmp_path / "report.html").read_text()
    assert "FAIL" in page and f"{100 * c['excess']:.3g}% above the tolerance" in page
    assert out.results["verdict"]["failed"] == ["radius_rel"]


def _real(quick_run):
    outcome, res = quick_run
    if res["series"].get("fem", {}).get("stats", {}).get("unknowns") == 1234:
        pytest.skip("fake solvers")
    return outcome, res


def test_real_quick_scene_radius_and_pressure_agree(quick_run):
    """With the real solvers the default scene meets its a(t) and p(r) tolerances."""
    _, res = _real(quick_run)
    checks = res["verdict"]["checks"]
    assert set(checks) == {"radius_rel", "temperature_rel", "pressure_rel_l2", "a0_consistency"}
    assert checks["radius_rel"]["pass"] and checks["pressure_rel_l2"]["pass"], checks
    assert checks["a0_consistency"]["pass"], checks


def test_real_quick_scene_temperature_agrees(quick_run):
    """... and its T(0,t) tolerance, so `crosscheck run` exits 0."""
    outcome, res = _real(quick_run)
    assert res["verdict"]["checks"]["temperature_rel"]["pass"], res["verdict"]["checks"]
    assert outcome.exit_code == 0 and res["verdict"]["overall"] == "pass"
