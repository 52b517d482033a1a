"""BIE surface fields as VTK, and the revolved 3-D copies of either solver's series.

The fields run is the solve run (same Result), the fields obey the contact conditions
they come from, the files carry both time units and the unit names and read back with
meshio and pyvista, and revolving keeps every value while producing the expected points,
cells and (Pappus) volume.
"""

from __future__ import annotations

import math

import meshio
import numpy as np
import pytest

import bie_solver
from bie_solver.errors import InputError
from bie_solver.fields import radial_grid, solve_with_fields
from bie_solver.vtk import read_field_data, write_series
from comparison.cli import main
from comparison.mapping import parameters_for_a0, scales
from comparison.revolve import revolve_mesh, revolve_series
from fem_reference.vtk import read_pvd

#: level times (dt = 1/60) and, at index 2, a time half way between the two levels beside it
A0, T_END, TIMES = 5.0, 0.25, (0.0, 7 / 60, 0.125, 8 / 60, 0.25)
ON_LEVELS = (0, 1, 3, 4)
SCALES = scales(parameters_for_a0(A0))


@pytest.fixture(scope="module")
def run():
    return solve_with_fields(A0, T_END, TIMES, temperature_radii=(0.0,))


def test_fields_run_is_the_solve_run(run):
    res, sf = run
    ref = bie_solver.solve(A0, T_END, temperature_radii=(0.0,), pressure_times=(T_END,))
    for name in ("t", "a", "b", "delta0"):
        np.testing.assert_array_equal(getattr(res, name), getattr(ref, name))
    np.testing.assert_array_equal(res.temperature[0.0], ref.temperature[0.0])
    levels = [int(np.argmin(np.abs(res.t - TIMES[i]))) for i in ON_LEVELS]
    np.testing.assert_array_equal(sf.t, TIMES)
    np.testing.assert_allclose(res.t[levels], np.take(TIMES, ON_LEVELS), rtol=1e-14)
    # T(0) of the fields is the Result's centre temperature at those levels
    T0 = sf.T[list(ON_LEVELS), 0]
    np.testing.assert_allclose(T0, res.temperature[0.0][levels], rtol=1e-13, atol=0)
    # between two levels the fields are interpolated linearly in time, as the FE's
    for name in ("p", "T", "u_z", "gap"):
        f = getattr(sf, name)
        np.testing.assert_allclose(f[2], 0.5 * (f[1] + f[3]), rtol=1e-12, atol=1e-15)
    # the pressure is the solver's own snapshot, evaluated on the snapshot's radii
    tp = TIMES[-1]
    r_snap, p_snap = ref.pressure[tp]
    _, sf2 = solve_with_fields(A0, T_END, (tp,), r=r_snap)
    np.testing.assert_allclose(sf2.p[0], p_snap, rtol=1e-13, atol=1e-16)


def test_fields_obey_the_contact_conditions(run):
    res, sf = run
    r = sf.r
    for i in ON_LEVELS:
        region = sf.regions[i]
        inside = np.zeros(r.size, bool)
        for lo, hi in region:
            inside |= (r >= lo) & (r <= hi)
        # the gap is zero in the contact (to the contact equation's residual), >= 0 outside
        assert np.max(np.abs(sf.gap[i][inside])) < 1e-5
        assert np.min(sf.gap[i][~inside]) > -1e-5 and np.max(sf.gap[i][~inside]) > 1e-3
        assert np.all(sf.p[i][~inside] == 0.0) and np.all(sf.p[i][inside] >= 0.0)
        # the load: 2 pi int p r dr = 1 (trapezoid on the grid; the square-root edge costs
        # a few 1e-4 at 301 points)
        assert 2 * np.pi * np.trapezoid(sf.p[i] * r, r) == pytest.approx(1.0, abs=1e-3)
        # u_z(0) is the approach: the gap vanishes on the axis
        k = int(np.argmin(np.abs(res.t - sf.t[i])))
        assert sf.u_z[i, 0] == pytest.approx(res.delta0[k], abs=1e-5)
    # t = 0: the Hertz contact, no heat; inside, u_z = 1 - r^2 / (2 a0^2) in Delta(0)
    hz = r <= A0
    np.testing.assert_allclose(
        sf.p[0][hz], 3 / (2 * np.pi * A0**2) * np.sqrt(1 - (r[hz] / A0) ** 2)
    )
    np.testing.assert_allclose(sf.u_z[0][hz], 1 - r[hz] ** 2 / (2 * A0**2), atol=1e-9)
    assert np.all(sf.T[0] == 0.0) and np.all(sf.T[1:, 0] > 0.0)
    # heating: the centre temperature grows, the bulge lowers the displacement at the axis
    assert np.all(np.diff(sf.T[:, 0]) > 0) and np.all(np.diff(sf.u_z[:, 0]) < 0)


def test_bad_field_inputs_name_the_field():
    with pytest.raises(InputError, match="field radii must lie in"):
        solve_with_fields(A0, T_END, (T_END,), r=[0.0, 1.6 * A0])
    with pytest.raises(InputError, match="field times"):
        solve_with_fields(A0, T_END, (T_END + 0.1,))
    with pytest.raises(InputError, match="rings"):
        solve_with_fields(A0, T_END, (T_END,), rings=1)


def test_series_in_si_reads_back_with_meshio(run, tmp_path):
    _, sf = run
    pvd = write_series(sf, tmp_path, scales=SCALES)
    entries = read_pvd(pvd)
    ts = SCALES["time_scale"]
    assert [t for t, _ in entries] == pytest.approx([x * ts for x in TIMES], rel=1e-14)
    assert "time t in s" in pvd.read_text() and f"t / {ts:.6g} s" in pvd.read_text()
    for i, (t, vtu) in enumerate(entries):
        m = meshio.read(vtu)
        np.testing.assert_allclose(m.points[:, 0], sf.r * SCALES["a_cr"], rtol=1e-15)
        assert np.all(m.points[:, 1:] == 0.0) and m.cells[0].type == "line"
        for name, key in (("p", "pressure_scale"), ("T", "T0"), ("u_z", "delta_hertz")):
            np.testing.assert_allclose(m.point_data[f"{name}_star"], getattr(sf, name)[i])
            np.testing.assert_allclose(m.point_data[name], getattr(sf, name)[i] * SCALES[key])
        np.testing.assert_allclose(m.point_data["gap"], sf.gap[i] * SCALES["delta_hertz"])
        fd = read_field_data(vtu)
        assert fd["TimeValue"] == fd["time_s"] == pytest.approx(t, rel=1e-15)
        assert fd["time_k_t_per_a_cr2"] == pytest.approx(TIMES[i], abs=1e-15)
        assert fd["time_scale_s"] == pytest.approx(ts, rel=1e-15)
        assert "p: Pa; T: K; u_z: m; gap: m" in fd["units"] and "T_star: T0" in fd["units"]
        # meshio reads the same field data itself
        assert bytes(m.field_data["units"].astype(np.uint8)).decode() == fd["units"]
        assert float(m.field_data["time_k_t_per_a_cr2"][0]) == fd["time_k_t_per_a_cr2"]


def test_series_without_scales_is_dimensionless(run, tmp_path):
    _, sf = run
    entries = read_pvd(write_series(sf, tmp_path))
    assert [t for t, _ in entries] == pytest.approx(list(TIMES), abs=1e-15)
    m = meshio.read(entries[-1][1])
    np.testing.assert_allclose(m.points[:, 0], sf.r)
    assert "p" not in m.point_data and "p_star" in m.point_data
    assert read_field_data(entries[-1][1])["units"].startswith("time: k t / a_cr^2; length: a_cr")
    with pytest.raises(ValueError, match="missing pressure_scale, T0, delta_hertz"):
        write_series(sf, tmp_path, scales={k: 1.0 for k in ("a_cr", "time_scale")})


def test_revolved_disk_keeps_the_values(run, tmp_path):
    _, sf = run
    n = 24
    pvd = revolve_series(write_series(sf, tmp_path, scales=SCALES), n)
    assert pvd.name == "surface_revolved.pvd"
    entries = read_pvd(pvd)
    ts = SCALES["time_scale"]
    assert [t for t, _ in entries] == pytest.approx([x * ts for x in TIMES], rel=1e-14)
    m = meshio.read(entries[-1][1])
    nr = sf.r.size
    assert m.points.shape == (1 + (nr - 1) * n, 3)  # the axis point once
    kinds = {c.type: len(c.data) for c in m.cells}
    assert kinds == {"triangle": n, "quad": (nr - 2) * n}
    # every point keeps the value of its radius in the section
    rad = np.hypot(m.points[:, 0], m.points[:, 2]) / SCALES["a_cr"]
    idx = np.rint(rad / sf.r[1]).astype(int)
    np.testing.assert_allclose(rad, sf.r[idx], rtol=1e-12, atol=1e-12)
    for name in ("p_star", "T_star", "u_z_star", "gap_star"):
        np.testing.assert_array_equal(m.point_data[name], getattr(sf, name[:-5])[-1][idx])
    assert np.all(m.points[:, 1] == 0.0)
    assert read_field_data(entries[-1][1])["time_k_t_per_a_cr2"] == pytest.approx(T_END)


def _section(with_corner: bool = False):
    """A small FE-like (r, -z) quad section with a vector u, on and off the axis."""
    r, z = np.linspace(0.0, 2.0, 5), np.linspace(0.0, -1.0, 3)
    R, Z = np.meshgrid(r, z, indexing="ij")
    pts = np.column_stack([R.ravel(), Z.ravel(), np.zeros(R.size)])
    idx = np.arange(R.size).reshape(R.shape)
    quads = [
        [idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]]
        for i in range(r.size - 1)
        for j in range(z.size - 1)
    ]
    if with_corner:  # a quad meeting the axis in one corner only
        pts = np.vstack([pts, [[1.0, 0.8, 0.0], [0.6, 0.6, 0.0]]])
        quads.append([idx[0, 0], idx[1, 0], len(pts) - 2, len(pts) - 1])
    u = np.column_stack([0.1 * pts[:, 0], -0.2 + 0 * pts[:, 0], np.zeros(len(pts))])
    data = {"T": 1.0 + pts[:, 0] ** 2 - pts[:, 1], "u": u}
    return meshio.Mesh(pts, [("quad", np.array(quads))], point_data=data)


def _pappus(mesh: meshio.Mesh, n: int) -> float:
    """Volume of the section revolved on an n-gon: 2 pi sum A r_c times the n-gon's area
    ratio n sin(2 pi / n) / (2 pi)."""
    q = mesh.cells[0].data
    x, y = mesh.points[q, 0], mesh.points[q, 1]
    cross = x * np.roll(y, -1, 1) - np.roll(x, -1, 1) * y
    area = 0.5 * cross.sum(1)
    xc = ((x + np.roll(x, -1, 1)) * cross).sum(1) / (6 * area)
    return 2 * np.pi * np.sum(np.abs(area) * xc) * n * math.sin(2 * math.pi / n) / (2 * math.pi)


@pytest.mark.parametrize("corner", [False, True])
def test_revolved_solid_points_values_and_vectors(corner):
    sec, n = _section(corner), 16
    out = revolve_mesh(sec, n)
    on_axis = sec.points[:, 0] == 0.0
    assert len(out.points) == on_axis.sum() + (~on_axis).sum() * n
    kinds = {c.type: len(c.data) for c in out.cells}
    assert kinds["hexahedron"] == 6 * n and kinds["wedge"] == (3 if corner else 2) * n
    assert kinds.get("pyramid", 0) == (n if corner else 0)
    # scalars keep their value at every angle; the vector turns with its point
    rad, y = np.hypot(out.points[:, 0], out.points[:, 2]), out.points[:, 1]
    np.testing.assert_allclose(out.point_data["T"], 1.0 + rad**2 - y, rtol=1e-12)
    th = np.arctan2(out.points[:, 2], out.points[:, 0])
    u = out.point_data["u"]
    np.testing.assert_allclose(u[:, 0], 0.1 * rad * np.cos(th), atol=1e-12)
    np.testing.assert_allclose(u[:, 2], 0.1 * rad * np.sin(th), atol=1e-12)
    np.testing.assert_allclose(u[:, 1], -0.2)


@pytest.mark.parametrize("corner", [False, True])
def test_revolved_solid_in_pyvista_has_the_pappus_volume(corner, tmp_path):
    pv = pytest.importorskip("pyvista")
    sec, n = _section(corner), 16
    meshio.write(tmp_path / "s.vtu", revolve_mesh(sec, n))
    grid = pv.read(tmp_path / "s.vtu")
    vol = grid.compute_cell_sizes(length=False, area=False, volume=True).cell_data["Volume"]
    assert np.all(vol > 0)  # every cell's nodes in the order of a positive volume
    assert vol.sum() == pytest.approx(_pappus(sec, n), rel=1e-12)


def test_revolve_rejects_bad_segments_and_cells():
    from comparison.errors import SceneError

    for bad in (2, 361, 3.0, True):
        with pytest.raises(SceneError, match=r"segments must be an integer in \[3, 360\]"):
            revolve_mesh(_section(), bad)
    tri = meshio.Mesh(np.eye(3), [("triangle", np.array([[0, 1, 2]]))])
    with pytest.raises(ValueError, match="'triangle' are not supported"):
        revolve_mesh(tri, 8)


def test_cli_bad_vtk_options_exit_2_before_any_run(tmp_path, capsys):
    cases = [
        (["bie", "--revolve", "2", "--vtk", str(tmp_path / "a")], "--revolve: must be"),
        (["fem", "--revolve", "361", "--vtk", str(tmp_path / "a")], "--revolve: must be"),
        (["bie", "--revolve", "8"], "--revolve needs --vtk"),
        (["fem", "--revolve", "8"], "--revolve needs --vtk"),
        (["bie", "--method", "paper", "--vtk", str(tmp_path / "a")], "--vtk needs --method"),
    ]
    for argv, msg in cases:
        assert _exit_code(argv) == 2
        err = capsys.readouterr().err.strip()
        assert msg in err and len(err.splitlines()) == 1
    assert not (tmp_path / "a").exists()


def _exit_code(argv) -> int:
    """main's status, whether it returns it or argparse exits with it."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code)


def test_cli_bie_and_fem_series_share_the_time_axis(tmp_path, capsys):
    """The two commands' files for one a0 open on one time axis (seconds) and length."""
    t_end = "0.25"
    assert main(["bie", "--t-end", t_end, "--vtk", str(tmp_path), "--revolve", "8"]) == 0
    assert main(["fem", "--t-end", t_end, "--level", "0", "--vtk", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "surface_revolved.pvd" in out
    bie_t = [t for t, _ in read_pvd(tmp_path / "surface.pvd")]
    fem_t = [t for t, _ in read_pvd(tmp_path / "fields.pvd")]
    assert bie_t == pytest.approx(fem_t, rel=1e-12)
    assert bie_t[-1] == pytest.approx(0.25 * SCALES["time_scale"], rel=1e-12)
    assert [t for t, _ in read_pvd(tmp_path / "surface_revolved.pvd")] == bie_t
    # both surfaces at the same place: the BIE line is the FE section's top edge (y = 0)
    line = meshio.read(read_pvd(tmp_path / "surface.pvd")[-1][1])
    sec = meshio.read(read_pvd(tmp_path / "fields.pvd")[-1][1])
    assert np.max(sec.points[:, 1]) == 0.0 and np.all(line.points[:, 1] == 0.0)
    assert line.points[-1, 0] == pytest.approx(1.5 * A0 * SCALES["a_cr"], rel=1e-12)
    pv = pytest.importorskip("pyvista")
    for name in ("surface.pvd", "surface_revolved.pvd", "fields.pvd"):
        reader = pv.get_reader(str(tmp_path / name))
        assert reader.time_values == pytest.approx(bie_t, rel=1e-12)
        reader.set_active_time_value(reader.time_values[-1])
        mesh = reader.read()[0]
        assert mesh.field_data["time_k_t_per_a_cr2"][0] == pytest.approx(0.25, rel=1e-12)
    disk = pv.read(read_pvd(tmp_path / "surface_revolved.pvd")[-1][1])
    assert disk.n_points == 1 + (radial_grid(A0).size - 1) * 8 and "T" in disk.point_data
    assert bytes(disk.field_data["units"]).decode().startswith("time: s; length: m")


def test_scene_with_bie_only_writes_the_surface_series(tmp_path):
    from comparison.runner import run_scene
    from comparison.scenes import parse_scene

    text = """
[physics]
a0 = 5.0
[time]
t_end = 0.25
[solvers]
bie = { method = "fast" }
[outputs]
vtk = true
vtk_times = [0.125, 0.25]
revolve = 6
temperature_radii = [0.0]
report = false
"""
    out = run_scene(parse_scene(text, "bie-vtk.toml"), tmp_path, quiet=True)
    assert out.exit_code == 0
    files = out.results["files"]
    assert {"vtk/surface.pvd", "vtk/surface_revolved.pvd"} <= set(files)
    assert out.results["calls"]["bie"]["fields_at"] == [0.125, 0.25]
    ts = SCALES["time_scale"]
    for name in ("surface.pvd", "surface_revolved.pvd"):
        times = [t for t, _ in read_pvd(tmp_path / "vtk" / name)]
        assert times == pytest.approx([0.125 * ts, 0.25 * ts], rel=1e-14)
    disk = meshio.read(read_pvd(tmp_path / "vtk" / "surface_revolved.pvd")[-1][1])
    assert len(disk.points) == 1 + (radial_grid(A0).size - 1) * 6
    # the series' run is the scene's BIE run: T(0) at t_end is the reported one
    line = meshio.read(read_pvd(tmp_path / "vtk" / "surface.pvd")[-1][1])
    T_center = out.results["series"]["bie"]["temperature"]["0.0"]
    assert line.point_data["T_star"][0] == pytest.approx(T_center[-1], rel=1e-13)
