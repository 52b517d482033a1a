"""The quick scene's report: figures present and not blank, numbers equal to results.json.

Rendered twice: with the fake solvers of ``test_runner`` and with the real solvers. Then
the report's rules one by one: the rounding rule, "by how much" on a pass, the claims'
neutral marks, and what the figures must show (every line visible, legends outside the
data, one colour per radius, each pressure snapshot on its own scale, renderings with a
length scale whose pixels land where the field is).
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
from comparison.report.claims import AGREES, DIFFERS, NOT_MEASURED, claim_mark
from comparison.report.numbers import ROUNDING_RULE, fmt, pct
from comparison.report.tables import by_how_much, verdict_table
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
    nums = [fmt(c["value"], "error") for c in v.values() if c["value"] is not None]
    nums += [fmt(c["tolerance"], "given") for c in v.values()]
    m = res["metrics"]
    nums += [fmt(m["radius"]["max_rel"], "error"), fmt(m["radius"]["rms_rel"], "error")]
    nums += [fmt(e["rel_l2"], "error") for e in m["pressure"]["times"].values()]
    nums += [fmt(e["max_rel"], "error") for e in m["temperature"]["radii"].values()]
    g = m["regions"]
    nums += [fmt(g["count_mismatch"]), fmt(g["event_max_steps"], "error")]
    nums += [fmt(e["max_abs"], "error") for e in g["edges"].values()]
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
    assert "FAIL" in page and f"{pct(c['excess'])} above the tolerance" in page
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


# --------------------------------------------------------------------------- rounding rule
def test_rounding_rule_digits_per_kind():
    # values: 4 significant digits, trailing zeros kept (the 0.78 / 0.7826 mismatch)
    assert fmt(0.7800270964659124) == "0.7800" and fmt(0.7826) == "0.7826"
    assert fmt(2.8959201854654766) == "2.896" and fmt(-2.055096) == "-2.055"
    assert fmt(9.99996) == "10.00" and fmt(29864.0) == "29860" and fmt(8.626e-5) == "8.626e-05"
    # errors and ratios: 2 significant digits
    assert fmt(0.002431, "error") == "0.0024" and fmt(0.006019, "error") == "0.0060"
    assert fmt(1.0, "error") == "1.0" and fmt(6.782e-5, "error") == "6.8e-05"
    assert pct(0.1234) == "12%" and pct(1.0) == "100%" and pct(0.0012) == "0.12%"
    # given numbers as written, without round-off
    assert fmt(0.9700000000000001, "given") == "0.97" and fmt(1e-9, "given") == "1e-09"
    assert fmt(0.02, "given") == "0.02" and fmt(5.0, "given") == "5"
    # exact things
    assert fmt(0.0) == "0" and fmt(0.0, "error") == "0" and fmt(6) == "6"
    assert fmt(np.int64(3)) == "3" and fmt(np.float64(0.5)) == "0.5000"
    assert fmt(None) == "–" and fmt(True) == "yes" and fmt(float("inf"), "error") == "inf"
    assert fmt("same events") == "same events"
    with pytest.raises(ValueError, match="kind"):
        fmt(1.0, "digits")


@pytest.mark.parametrize("name", ["report.html", "report.md"])
def test_rounding_rule_is_stated_and_kept(quick_run, name):
    outcome, res = quick_run
    text = html.unescape((outcome.out_dir / name).read_text())
    assert ROUNDING_RULE in text
    # every claim's measured value with exactly 4 significant digits
    for c in res["claims"]:
        if isinstance(c["measured"], float) and c["measured"] != 0:
            digits = fmt(c["measured"]).lstrip("-0.").replace(".", "")
            assert len(digits) == 4, (c["claim"], fmt(c["measured"]))


# --------------------------------------------------------------------------- by how much
def test_by_how_much_is_filled_on_a_pass(quick_run):
    _, res = quick_run
    checks = res["verdict"]["checks"]
    _, head, rows = verdict_table(res)
    col = head.index("by how much")
    for row in rows:
        c = checks[row[0]]
        assert c["pass"] is not None
        assert row[col], f"{row[0]}: empty 'by how much' on a run check"
        if c["pass"] and c["tolerance"] > 0:
            assert row[col].startswith(f"{pct(c['value'] / c['tolerance'])} of the tolerance used")


def test_by_how_much_is_empty_only_where_not_run():
    not_run = {"value": None, "tolerance": 0.05, "pass": None, "note": "not measured (no p)"}
    assert by_how_much(not_run) == ""
    res = {"verdict": {"overall": "pass", "checks": {"pressure_rel_l2": not_run}}}
    row = verdict_table(res)[2][0]
    assert row[4] == "not measured (no p)" and row[5] == ""
    ok = {"value": 0.01, "tolerance": 0.02, "pass": True, "excess": 0.0, "where": "t = 1"}
    assert by_how_much(ok) == "50% of the tolerance used (worst at t = 1)"
    exact = {"value": 0, "tolerance": 0, "pass": True, "excess": 0.0, "where": ""}
    assert by_how_much(exact) == "exact, as required"
    words = {"value": "2 vs 2 events", "tolerance": "same events", "pass": True, "excess": 0.0}
    assert by_how_much(words) == "within: same events"
    bad = {"value": 0.03, "tolerance": 0.02, "pass": False, "excess": 0.5, "where": "t = 2"}
    assert by_how_much(bad) == "50% above the tolerance (worst at t = 2)"
    inf = {"value": float("inf"), "tolerance": 1.0, "pass": False, "excess": None, "note": "x"}
    assert by_how_much(inf) == "x"


# --------------------------------------------------------------------------- claims
def _claim(claim, paper, measured):
    return {"claim": claim, "paper": paper, "measured": measured, "source": "s", "note": ""}


def test_claim_marks():
    assert claim_mark(_claim("radius at t_end = 1", 1.0, 2.896)) == DIFFERS
    assert claim_mark(_claim("limit radius (t -> inf)", 1.0, 0.9927)) == AGREES
    assert claim_mark(_claim("Hertz-shape steady radius", 0.783, 0.7800)) == AGREES
    assert claim_mark(_claim("linear law slope da/dt", -1.7, -2.055)) == DIFFERS
    assert claim_mark(_claim("linear law slope da/dt", -1.7, -1.703)) == AGREES
    # "five suffice": an upper bound
    assert claim_mark(_claim("active-set iterations per step (max)", 5, 6)) == DIFFERS
    assert claim_mark(_claim("active-set iterations per step (FE, mean)", 5, 1.7)) == AGREES
    assert claim_mark(_claim("linear law slope da/dt", -1.7, None)) == NOT_MEASURED


def test_claims_table_is_marked_in_a_neutral_style(quick_run):
    outcome, res = quick_run
    page = (outcome.out_dir / "report.html").read_text()
    table = page.split("The paper&#x27;s claims")[1].split("</table>")[0]
    marks = re.findall(r'<td class="mark">([^<]*)</td>', table)
    assert marks == [html.escape(claim_mark(c)) for c in res["claims"]]
    assert "PASS" not in table and "FAIL" not in table  # a claim is not a check
    md = (outcome.out_dir / "report.md").read_text()
    for c in res["claims"]:
        assert f"| {fmt(c['measured'])} | {claim_mark(c)} |" in md, c["claim"]


# --------------------------------------------------------------------------- figures
def _res_series(t, a, temperature=None, pressure=None, b=None):
    return {"t": list(t), "a": list(a), "b": b, "temperature": temperature, "pressure": pressure}


def _synthetic(times=(1.0, 6.0), peaks=(0.007, 0.37), radii=(0.0, 0.5)):
    """Results with a BIE and an FE series whose pressure peaks differ by ``peaks``."""
    t = np.linspace(0, 6, 61)
    a = 10 - 1.45 * t
    r = np.linspace(0, 10, 201)

    def snaps(scale):
        out = {}
        for tq, pk in zip(times, peaks):
            at = float(np.interp(tq, t, a))
            out[str(tq)] = {
                "r": list(r),
                "p": list(scale * pk * np.sqrt(np.clip(1 - (r / at) ** 2, 0, 1))),
            }
        return out

    temps = {str(x): list((1 - 0.3 * x) * np.sqrt(t)) for x in radii}
    series = {
        "bie": _res_series(t, a, temps, snaps(1.0)),
        "hertz_shape": _res_series(t, 10 - 1.7 * t),
        "fem": _res_series(t, 1.001 * a, temps, snaps(1.002)),
    }
    claims = [
        {
            "claim": "limit radius",
            "paper": 1,
            "measured": 0.99,
            "source": "bie_solver.steady_radius",
            "note": "",
        }
    ]
    return {
        "parameters": {"a0": 10.0, "t_end": 6.0},
        "plan": {"pressure_times": list(times)},
        "series": series,
        "claims": claims,
    }


def _outside(fig, ax, legend) -> bool:
    """Whether ``legend`` lies wholly outside ``ax``'s data area (in display pixels)."""
    fig.canvas.draw()
    lb, ab = legend.get_window_extent(), ax.get_window_extent()
    return lb.x0 >= ab.x1 or lb.x1 <= ab.x0 or lb.y0 >= ab.y1 or lb.y1 <= ab.y0


def test_radius_figure_every_line_visible_and_legend_outside():
    from comparison.report.figures import draw_radius

    fig = draw_radius(_synthetic())
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    law = next(ln for k, ln in lines.items() if k.startswith("paper's law"))
    hz = lines["Hertz-shape model: a(t)"]
    # the law runs on the Hertz-shape curve: it is drawn above it, with markers
    assert law.get_zorder() > hz.get_zorder() and law.get_marker() not in ("None", "", None)
    looks = [
        (str(ln.get_color()), str(ln.get_linestyle()), ln.get_marker()) for ln in lines.values()
    ]
    assert len(set(looks)) == len(looks), looks
    # the FE is narrower than the BIE and drawn on top, so a coinciding pair shows both
    bie, fe = lines["BIE: a(t)"], lines["FE: a(t)"]
    assert fe.get_zorder() > bie.get_zorder() and fe.get_linewidth() < bie.get_linewidth()
    assert _outside(fig, ax, ax.get_legend())


def test_temperature_colours_per_radius_and_title():
    from comparison.report.figures import draw_temperature

    fig = draw_temperature(_synthetic())
    ax = fig.axes[0]
    title = ax.get_title()
    assert "centre" not in title and "r = 0, 0.5" in title
    col = {ln.get_label(): ln.get_color() for ln in ax.get_lines()}
    assert col["BIE, r = 0"] != col["BIE, r = 0.5"] and col["FE, r = 0"] != col["FE, r = 0.5"]
    assert col["BIE, r = 0"] != col["FE, r = 0"]  # the FE's dashes in a darker shade
    # coinciding radii stay visible: the later solid line is narrower, its dashes shifted
    ln = {x.get_label(): x for x in ax.get_lines()}
    assert ln["BIE, r = 0"].get_linewidth() > ln["BIE, r = 0.5"].get_linewidth()
    assert ln["FE, r = 0"].get_linestyle() != ln["FE, r = 0.5"].get_linestyle() or (
        ln["FE, r = 0"]._dash_pattern != ln["FE, r = 0.5"]._dash_pattern
    )
    assert _outside(fig, ax, ax.get_legend())


def test_pressure_snapshots_each_on_their_own_scale():
    from comparison.report.pressure import draw_pressure

    res = _synthetic()
    fig = draw_pressure(res)
    panels = fig.axes[1:]
    assert len(panels) == 2
    for ax, tq, pk in zip(panels, (1.0, 6.0), (0.007, 0.37)):
        a = float(np.interp(tq, res["series"]["bie"]["t"], res["series"]["bie"]["a"]))
        hertz_peak = 1.5 / (np.pi * a * a)
        top = ax.get_ylim()[1]
        assert max(pk, hertz_peak) * 1.002 <= top <= 1.2 * max(pk * 1.002, hertz_peak), (tq, top)
        assert ax.get_xlim()[1] <= 1.15 * a  # zoomed on this snapshot's contact
        assert ax.get_title().startswith(f"t = {fmt(tq, 'given')}")


# --------------------------------------------------------------------------- renderings
def test_rendering_pixels_land_on_the_length_scale(tmp_path):
    """A field that is 1 for r < a and 0 outside: its edge falls on the pixel column that
    the a_cr axis gives r = a, and the PNG has the length scale and the contact marked."""
    pytest.importorskip("pyvista")
    from types import SimpleNamespace

    from fem_reference.render import _raster, _section, metric_unit, render_views

    a_cr, a = 2e-3, 3e-3
    r = np.linspace(0, 20e-3, 81)
    z = np.linspace(0, 20e-3, 41)
    R, Z = np.meshgrid(r, z, indexing="ij")
    pts = np.column_stack([R.ravel(), Z.ravel()])
    idx = np.arange(len(pts)).reshape(len(r), len(z))
    cells = np.array(
        [
            [idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]]
            for i in range(len(r) - 1)
            for j in range(len(z) - 1)
        ]
    )
    step = (pts[:, 0] < a).astype(float)
    res = SimpleNamespace(
        mesh_points=pts,
        mesh_cells=cells,
        fields={0.5: {"T": step, "von_mises": 1e6 * step}},
        params=SimpleNamespace(a_cr=a_cr, time_scale=0.25, hertz_radius=4e-3),
        t=np.array([0.0, 0.5]),
        a=np.array([4e-3, a]),
        regions=[((0.0, 4e-3),), ((0.0, a),)],
    )
    window = 3 * a
    img = _raster(
        _section(res, res.fields[0.5], "T", 1.0, window), "T", "inferno", (0.0, 1.0), window
    )
    h, w = img.shape[:2]
    assert w == 2 * h
    row = img[h // 2, :, :3].astype(float).sum(axis=1)
    bright = np.nonzero(row > row.max() / 2)[0]
    # r = -a .. a maps to columns (1 -+ a/window) w/2 (one cell of 0.25 mm either way)
    cell = 0.25e-3 / window * w / 2
    assert abs(bright[0] - (1 - a / window) * w / 2) <= cell + 2
    assert abs(bright[-1] - (1 + a / window) * w / 2) <= cell + 2
    assert metric_unit(window) == (1e3, "mm") and metric_unit(5e-6) == (1e6, "µm")
    paths = render_views(res, 0.5, tmp_path, names=("T",))  # window: three contact radii
    assert [p.name for p in paths] == ["T_t0.5.png"]
