"""Runner: skips what a scene does not need, atomic results, exit codes, CLI.

Most tests use small fake solvers with the public result contracts (docs/index.md, "Results"), so
the
machinery is tested independently of the solvers' numerics; ``test_real_solvers_*`` use
the real packages when they are there.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from comparison import mapping
from comparison.runner import Backends, run_scene
from comparison.scenes import parse_scene

SCENE = """
[scene]
name = "fake"
description = "fake solvers"
[physics]
a0 = 5.0
[time]
t_end = 1.0
[solvers]
bie = { method = "fast" }
fem = { level = 1, dt = 0.05 }
hertz_shape = HS
[outputs]
pressure_times = PT
temperature_radii = TR
vtk = VTK
report = REPORT
[tolerances]
radius_rel = TOL
"""


def scene(
    pt="[0.5, 1.0]", tr="[0.0]", vtk="false", report="false", tol="0.05", hs="true", fem=True
):
    text = (
        SCENE.replace("PT", pt)
        .replace("TR", tr)
        .replace("VTK", vtk)
        .replace("REPORT", report)
        .replace("TOL", tol)
        .replace("HS", hs)
    )
    if not fem:
        text = text.replace("fem = { level = 1, dt = 0.05 }", "")
    return parse_scene(text, "fake.toml")


def law(t, a0):
    return np.maximum(a0 - 1.7 * t, 1.0)


def hertz(r, a):
    return np.where(r < a, 1.5 / (np.pi * a * a) * np.sqrt(np.clip(1 - (r / a) ** 2, 0, None)), 0)


class FakeSolvers:
    """Dimensionless BIE and SI FE fakes that count what they were asked to evaluate."""

    def __init__(self, fem_factor=1.01, fail_fem=False):
        self.fem_factor, self.fail_fem = fem_factor, fail_fem
        self.calls = []

    def bie(self, a0, t_end, method, dt, rings, pressure_times, temperature_radii, progress=None):
        self.calls.append(
            ("bie", dict(pressure_times=pressure_times, temperature_radii=temperature_radii))
        )
        t = np.linspace(0, t_end, 51)
        for i, ti in enumerate(t):
            if progress:
                progress(i, ti, law(ti, a0))
        r = np.linspace(0, 5, 201)
        return SimpleNamespace(
            t=t,
            a=law(t, a0),
            b=np.zeros_like(t),
            delta0=1 + 0.1 * t,
            temperature={x: 0.1 * t for x in temperature_radii},
            pressure={tp: (r, hertz(r, law(tp, a0))) for tp in pressure_times},
            stats={
                "wall_s": 0.01,
                "steps": 50,
                "unknowns": 40,
                "radius_iterations": 100,
                "temperature_evaluations": 51 * len(temperature_radii),
                "snapshots": len(pressure_times),
            },
        )

    def hertz_shape(self, a0, t_end):
        self.calls.append(("hertz_shape", {}))
        t = np.linspace(0, t_end, 21)
        return SimpleNamespace(
            t=t, a=law(t, a0), b=np.zeros_like(t), delta0=1 + t, stats={"steps": 20}
        )

    def steady_radius(self, a0):
        self.calls.append(("steady_radius", {}))
        return 0.9927

    def fem_solve(
        self, prm, t_end, level, dt, pressure_times, temperature_radii, fields_at, progress=None
    ):
        self.calls.append(
            (
                "fem",
                dict(
                    pressure_times=pressure_times,
                    temperature_radii=temperature_radii,
                    fields_at=fields_at,
                    t_end=t_end,
                    dt=dt,
                ),
            )
        )
        if self.fail_fem:
            raise RuntimeError("FE blew up mid-way")
        s = mapping.scales(prm.__dict__)
        ts, acr = s["time_scale"], s["a_cr"]
        t = np.linspace(0, t_end, 21)
        a = law(t / ts, prm.a0) * acr * self.fem_factor
        for i in range(1, len(t)):
            if progress:
                progress(i, t[i], a[i])  # fem_reference: (step, t [s], a [m])
        r = np.linspace(0, 5 * acr, 101)
        res = SimpleNamespace(
            t=t,
            a=a,
            b=np.zeros_like(t),
            approach=(1 + 0.1 * t / ts) * s["delta_hertz"],
            temperature={x: 0.1 * (t / ts) * s["T0"] for x in temperature_radii},
            pressure={
                tp: (r, hertz(r / acr, law(tp / ts, prm.a0)) * s["pressure_scale"])
                for tp in pressure_times
            },
            fields={tf: {} for tf in fields_at},
            stats={"wall_s": 0.02, "steps": 20, "unknowns": 1234, "iterations": 44},
        )

        def write_vtk(folder):
            folder.mkdir(parents=True, exist_ok=True)
            (folder / "fields.pvd").write_text("<VTKFile/>")

        res.write_vtk = write_vtk
        return res

    def render(self, res, t, folder, window=None):
        self.calls.append(("render", {"t": t, "window": window}))
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt

        folder.mkdir(parents=True, exist_ok=True)
        out = []
        for name in ("T", "von_mises"):
            fig = plt.figure(figsize=(2, 2))
            p = folder / f"{name}_t{t:.4g}.png"
            fig.savefig(p)
            plt.close(fig)
            out.append(p)
        return out

    def backends(self):
        import fem_reference

        return Backends(
            bie=self.bie,
            hertz_shape=self.hertz_shape,
            steady_radius=self.steady_radius,
            fem_parameters=fem_reference.Parameters,
            fem_solve=self.fem_solve,
            render=self.render,
        )

    def called(self, name):
        return [kw for n, kw in self.calls if n == name]


def skipped(res):
    return {s["what"] for s in res["skipped"]}


def test_full_run_writes_complete_results(tmp_path):
    fk = FakeSolvers(fem_factor=1.01)
    out = run_scene(scene(), tmp_path, quiet=True, backends=fk.backends())
    assert out.exit_code == 0
    res = json.loads((tmp_path / "results.json").read_text())
    assert res["complete"] is True and res["verdict"]["overall"] == "pass"
    assert res["metrics"]["radius"]["max_rel"] == pytest.approx(0.01, rel=1e-6)
    assert set(res["series"]) == {"bie", "fem", "hertz_shape"}
    assert res["tolerances"] == {"radius_rel": 0.05}
    assert res["scene"]["name"] == "fake" and "a0 = 5.0" in res["scene"]["text"]
    assert "numpy" in res["versions"] and "scikit-fem" in res["versions"]
    assert res["stats"]["fem"]["unknowns"] == 1234
    # FE called in SI: times scaled by a_cr^2/k, radii by a_cr
    fem = fk.called("fem")[0]
    sc = mapping.scales(mapping.parameters_for_a0(5.0))
    assert fem["t_end"] == pytest.approx(sc["time_scale"])
    assert fem["pressure_times"] == pytest.approx([0.5 * sc["time_scale"], sc["time_scale"]])
    # FE series came back dimensionless, keyed by the requested values
    assert set(res["series"]["fem"]["pressure"]) == {"0.5", "1.0"}
    assert res["series"]["fem"]["temperature"]["0.0"][-1] == pytest.approx(0.1, rel=1e-9)
    assert res["metrics"]["temperature"]["max_rel"] == pytest.approx(0.0, abs=1e-9)


def test_missed_tolerance_exits_1_and_says_by_how_much(tmp_path):
    fk = FakeSolvers(fem_factor=1.06)
    out = run_scene(scene(tol="0.02"), tmp_path, quiet=True, backends=fk.backends())
    assert out.exit_code == 1
    c = out.results["verdict"]["checks"]["radius_rel"]
    assert c["pass"] is False and c["value"] == pytest.approx(0.06, rel=1e-6)
    assert c["excess"] == pytest.approx(2.0, rel=1e-5)


def test_skip_temperature_when_none_asked(tmp_path):
    fk = FakeSolvers()
    out = run_scene(scene(tr="[]"), tmp_path, quiet=True, backends=fk.backends())
    assert fk.called("bie")[0]["temperature_radii"] == ()
    assert fk.called("fem")[0]["temperature_radii"] == []
    assert out.results["stats"]["bie"]["temperature_evaluations"] == 0
    assert out.results["series"]["fem"]["temperature"] == {}
    assert "temperature" in skipped(out.results) and "temperature" not in out.results["metrics"]


def test_skip_pressure_snapshots_when_unused(tmp_path):
    fk = FakeSolvers()
    out = run_scene(scene(pt="[]"), tmp_path, quiet=True, backends=fk.backends())
    assert fk.called("bie")[0]["pressure_times"] == ()
    assert fk.called("fem")[0]["pressure_times"] == []
    assert out.results["stats"]["bie"]["snapshots"] == 0
    assert "pressure snapshots" in skipped(out.results)


def test_skip_fem_for_bie_only(tmp_path):
    fk = FakeSolvers()
    out = run_scene(scene(fem=False), tmp_path, quiet=True, backends=fk.backends())
    assert fk.called("fem") == [] and "fem" not in out.results["series"]
    assert out.results["verdict"]["overall"] == "no comparison" and out.exit_code == 0
    assert {"fem", "comparison"} <= skipped(out.results)
    assert "si" not in out.results["parameters"]


def test_skip_fields_unless_vtk(tmp_path):
    fk = FakeSolvers()
    out = run_scene(scene(), tmp_path / "a", quiet=True, backends=fk.backends())
    assert fk.called("fem")[0]["fields_at"] == [] and "fields/vtk" in skipped(out.results)
    assert not (tmp_path / "a" / "vtk").exists() and fk.called("render") == []
    fk = FakeSolvers()
    out = run_scene(
        scene(vtk="true", report="true"), tmp_path / "b", quiet=True, backends=fk.backends()
    )
    ts = mapping.scales(mapping.parameters_for_a0(5.0))["time_scale"]
    assert fk.called("fem")[0]["fields_at"] == pytest.approx([ts])
    assert (tmp_path / "b" / "vtk" / "fields.pvd").is_file()
    assert fk.called("render")[0]["t"] == pytest.approx(ts)
    acr = mapping.scales(mapping.parameters_for_a0(5.0))["a_cr"]
    assert fk.called("render")[0]["window"] == pytest.approx(3 * 3.3 * 1.01 * acr)
    figs = [f["file"] for f in out.results["report"]["figures"]]
    assert f"figures/T_t{ts:.4g}.png" in figs
    assert "vtk" in out.results["files"]


def test_skip_figures_when_no_report(tmp_path):
    fk = FakeSolvers()
    out = run_scene(scene(report="false"), tmp_path, quiet=True, backends=fk.backends())
    assert not (tmp_path / "figures").exists() and not (tmp_path / "report.html").exists()
    assert fk.called("steady_radius") == [] and out.results["claims"] == []
    assert "report" in skipped(out.results)
    fk = FakeSolvers()
    out = run_scene(scene(report="true"), tmp_path, quiet=True, backends=fk.backends())
    assert (tmp_path / "figures" / "radius.png").is_file() and (tmp_path / "report.html").is_file()
    assert len(fk.called("steady_radius")) == 1
    assert "report" not in skipped(out.results)
    assert fk.called("hertz_shape")
    fk = FakeSolvers()
    out = run_scene(scene(hs="false"), tmp_path, quiet=True, backends=fk.backends())
    assert fk.called("hertz_shape") == [] and "hertz_shape" in skipped(out.results)


def test_failed_run_leaves_no_results_json(tmp_path):
    run_scene(scene(), tmp_path, quiet=True, backends=FakeSolvers().backends())
    assert (tmp_path / "results.json").is_file()
    with pytest.raises(RuntimeError, match="mid-way"):
        run_scene(scene(), tmp_path, quiet=True, backends=FakeSolvers(fail_fem=True).backends())
    assert not (tmp_path / "results.json").exists()  # the stale one is gone too
    assert not list(tmp_path.glob(".results.json.*"))


def test_cli_exit_codes_and_output_folder(tmp_path, monkeypatch):
    from comparison import cli, runner

    fk = FakeSolvers(fem_factor=1.06)
    monkeypatch.setattr(runner.Backends, "real", classmethod(lambda cls: fk.backends()))
    good = tmp_path / "good.toml"
    good.write_text(scene().text.replace('name = "fake"', 'name = "good"'))
    assert cli.main(["run", str(good), "--out", str(tmp_path / "o"), "--quiet"]) == 1
    assert (tmp_path / "o" / "good" / "results.json").is_file()
    bad = tmp_path / "bad.toml"
    bad.write_text(scene().text.replace("a0 = 5.0", "a0 = -5.0"))
    assert cli.main(["run", str(bad), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert cli.main(["run", str(good), str(good), "--out", str(tmp_path / "o")]) == 2
    (tmp_path / "file").write_text("x")
    assert cli.main(["run", str(good), "--out", str(tmp_path / "file"), "--quiet"]) == 2
    with pytest.raises(SystemExit) as ex:  # argparse: one line, status 2
        cli.main(["run", str(good), "--bogus"])
    assert ex.value.code == 2


def test_cli_default_is_quick_into_crosscheck_out(tmp_path, monkeypatch):
    from comparison import cli, runner

    fk = FakeSolvers(fem_factor=1.0)
    monkeypatch.setattr(runner.Backends, "real", classmethod(lambda cls: fk.backends()))
    monkeypatch.chdir(tmp_path)
    assert cli.main(["run", "--quiet"]) == 0
    res = json.loads((tmp_path / "crosscheck-out" / "quick" / "results.json").read_text())
    assert res["scene"]["name"] == "quick"


class _Tty:
    """A stderr stand-in that claims to be a terminal."""

    def __init__(self):
        self.parts = []

    def isatty(self):
        return True

    def write(self, s):
        self.parts.append(s)

    def flush(self):
        pass


def test_progress_shows_step_t_a_on_a_tty_and_is_quiet_otherwise(tmp_path, monkeypatch):
    import sys

    tty = _Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    run_scene(scene(), tmp_path / "loud", quiet=False, backends=FakeSolvers().backends())
    text = "".join(tty.parts)
    assert "bie:fast" in text and "fem:L1" in text
    assert "step=50 a=3.3000" in text  # last BIE step, a in a_cr
    assert "step=20 a=3.3330" in text and "t=1.000/1.000" in text  # FE: dimensionless
    tty.parts.clear()
    run_scene(scene(), tmp_path / "quiet", quiet=True, backends=FakeSolvers().backends())
    assert "".join(tty.parts) == ""
    monkeypatch.setattr(tty, "isatty", lambda: False)
    run_scene(scene(), tmp_path / "pipe", quiet=False, backends=FakeSolvers().backends())
    assert "".join(tty.parts) == ""


def test_real_bie_only_skips_fem_and_temperature(tmp_path):
    """The shipped bie-only scene with the real BIE: no FE, no T, only the asked snapshots."""
    import fem_reference
    from comparison.scenes import resolve_scene

    calls = []
    real = Backends.real()

    def no_fem(*a, **k):
        calls.append(1)
        raise AssertionError("FE must not run for bie-only")

    real.fem_solve = no_fem
    sc = resolve_scene("bie-only")
    out = run_scene(sc, tmp_path, quiet=True, backends=real)
    assert calls == [] and "fem" not in out.results["series"]
    assert out.results["series"]["bie"]["temperature"] == {}
    assert sorted(map(float, out.results["series"]["bie"]["pressure"])) == list(
        sc.outputs.pressure_times
    )
    assert tuple(out.results["calls"]["bie"]["temperature_radii"]) == ()
    assert {"fem", "temperature", "comparison"} <= skipped(out.results)
    assert out.exit_code == 0 and out.results["verdict"]["overall"] == "no comparison"
    assert fem_reference  # imported: the skip is the runner's decision, not a missing package


@pytest.mark.slow
@pytest.mark.parametrize(
    "name", ["quick", "bie-only", "a0-2", "paper-a0-5", "a0-10", "a0-15", "a0-20"]
)
def test_shipped_scene_runs_end_to_end(name, tmp_path):
    """Every shipped scene runs with the real solvers to a complete results.json.

    Prints the verdict; asserts completeness, not agreement (a missed tolerance is a
    finding the report shows), except that the annulus of a0-10 must be seen by both.
    """
    from comparison.scenes import resolve_scene

    out = run_scene(resolve_scene(name), tmp_path, quiet=True)
    res = json.loads((tmp_path / "results.json").read_text())
    print(
        name,
        res["verdict"]["overall"],
        {k: c["value"] for k, c in res["verdict"]["checks"].items()},
        f"{res['timing']['total_wall_s']:.1f} s",
    )
    assert res["complete"] and out.exit_code in (0, 1)
    assert (tmp_path / "report.html").is_file()
    if name == "a0-10":
        ir = res["metrics"]["inner_radius"]
        assert ir["b_max_ref"] > 0.5 and ir["b_max_test"] > 0.5
        assert ir["timing_ok"], ir["event_pairs"]
    if name in ("a0-15", "a0-20"):  # the region scenes: every tolerance met
        assert out.exit_code == 0, res["verdict"]
        assert res["metrics"]["regions"]["count_mismatch"] == 0


def test_fem_scales_must_reproduce_the_scene_a0(tmp_path):
    """A mapping/FE mismatch in the derived scales fails the run instead of passing silently."""
    import dataclasses

    import fem_reference

    fk = FakeSolvers(fem_factor=1.0)
    be = fk.backends()

    def shifted(**kw):
        prm = fem_reference.Parameters(**kw)
        ns = SimpleNamespace(**dataclasses.asdict(prm))
        for k in ("hertz_radius", "hertz_approach", "a_cr", "T0", "time_scale"):
            setattr(ns, k, getattr(prm, k))
        ns.a0 = prm.a0 * (1 + 1e-6)
        return ns

    out = run_scene(scene(), tmp_path / "ok", quiet=True, backends=be)
    assert out.results["verdict"]["checks"]["a0_consistency"]["pass"] is True
    be.fem_parameters = shifted
    out = run_scene(scene(), tmp_path / "bad", quiet=True, backends=be)
    c = out.results["verdict"]["checks"]["a0_consistency"]
    assert c["pass"] is False and c["value"] == pytest.approx(1e-6, rel=1e-3)
    assert out.exit_code == 1 and "a0_consistency" in out.results["verdict"]["failed"]


def test_stale_outputs_of_an_earlier_run_are_removed(tmp_path):
    run_scene(
        scene(report="true", vtk="true"), tmp_path, quiet=True, backends=FakeSolvers().backends()
    )
    assert (tmp_path / "figures" / "radius.png").is_file() and (
        tmp_path / "vtk" / "fields.pvd"
    ).is_file()
    (tmp_path / "figures" / "mine.png").write_text("user file")
    run_scene(scene(report="false"), tmp_path, quiet=True, backends=FakeSolvers().backends())
    assert not (tmp_path / "figures" / "radius.png").exists()
    assert (
        not (tmp_path / "vtk" / "fields.pvd").exists() and not (tmp_path / "report.html").exists()
    )
    assert (tmp_path / "figures" / "mine.png").is_file()  # not ours: left alone


def test_radius_output_off_skips_radius_metrics(tmp_path):
    sc = parse_scene(
        scene().text.replace("pressure_times =", "radius = false\npressure_times ="), "fake.toml"
    )
    out = run_scene(sc, tmp_path, quiet=True, backends=FakeSolvers(fem_factor=1.5).backends())
    assert "radius" not in out.results["metrics"] and "radius metrics" in skipped(out.results)
    assert out.results["verdict"]["checks"]["radius_rel"]["pass"] is None  # not measured


def test_progress_shows_the_fe_step_in_dimensionless_units(monkeypatch):
    """The FE reports (step, t [s], a [m]); the bar shows t in k t/a_cr^2 and a in a_cr."""
    import sys

    from comparison.adapters import run_fem
    from comparison.runner import progress_bar

    tty = _Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    sc = mapping.scales(mapping.parameters_for_a0(5.0))

    def solve(prm, progress, **kw):
        progress(10, 0.5 * sc["time_scale"], 2.5 * sc["a_cr"])
        raise RuntimeError("stop after one report")

    cb, close = progress_bar("fem:L1", 1.0, quiet=False)
    with pytest.raises(RuntimeError, match="stop"):
        run_fem(1.0, a0=5.0, level=1, progress=cb, solve=solve)
    close()
    text = "".join(tty.parts)
    assert "step=10 a=2.5000" in text and "t=0.500/1.000" in text
