"""Field output on request: vertex values of T, u and stresses, and the VTK series."""

from __future__ import annotations

import numpy as np
import pytest

import fem_reference as fr
from comparison.mapping import parameters_for_a0


@pytest.fixture(scope="module")
def fields_run():
    prm = fr.Parameters(**parameters_for_a0(5.0))
    t_end = 0.2 * prm.time_scale
    res = fr.solve(prm, t_end, level=0, fields_at=[0.0, t_end], pressure_times=[0.0])
    return prm, res


def test_fields_only_when_requested():
    prm = fr.Parameters(**parameters_for_a0(5.0))
    res = fr.solve(prm, 0.05 * prm.time_scale, level=0)
    assert res.fields == {} and res.mesh_points is None


def test_vertex_fields_shapes_and_hertz_stress(fields_run):
    prm, res = fields_run
    n = res.mesh_points.shape[0]
    assert res.mesh_points.shape == (n, 2) and res.mesh_cells.shape[1] == 4
    assert sorted(res.fields) == [0.0, res.t[-1]]
    for snap in res.fields.values():
        for name in (
            "T",
            "u_r",
            "u_z",
            "sigma_rr",
            "sigma_zz",
            "sigma_theta",
            "sigma_rz",
            "von_mises",
        ):
            assert snap[name].shape == (n,), name
            assert np.all(np.isfinite(snap[name])), name
        assert np.all(snap["von_mises"] >= 0)
    f0 = res.fields[0.0]
    assert np.all(f0["T"] == 0.0)
    centre = np.argmin(np.hypot(*res.mesh_points.T))
    p0 = 3 * prm.load / (2 * np.pi * prm.hertz_radius**2)
    # Hertz: sigma_zz = -p0 under the centre of the contact (projected stress, coarse mesh)
    assert abs(-f0["sigma_zz"][centre] / p0 - 1) < 0.05, f0["sigma_zz"][centre] / p0
    assert np.all(res.fields[res.t[-1]]["T"][centre] > 0)
    assert np.all(f0["u_r"][res.mesh_points[:, 0] == 0.0] == 0.0)


def test_write_vtk_series(fields_run, tmp_path):
    meshio = pytest.importorskip("meshio")
    _, res = fields_run
    pvd = res.write_vtk(tmp_path)
    assert pvd.exists()
    vtus = sorted(tmp_path.glob("*.vtu"))
    assert len(vtus) == 2
    m = meshio.read(vtus[-1])
    assert "von_mises" in m.point_data and "T" in m.point_data
