"""VTK series and pyvista renderings of FE fields, on a synthetic field set."""

from dataclasses import dataclass, field

import numpy as np
import pytest

from fem_reference.vtk import FIELD_NAMES, read_pvd, write_series


@dataclass
class _FakeResult:
    mesh_points: np.ndarray
    mesh_cells: np.ndarray
    fields: dict = field(default_factory=dict)


def _fake(n=12, times=(0.5, 1.0)):
    r = np.linspace(0, 2e-3, n)
    z = np.linspace(0, 1e-3, n // 2)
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
    fields = {}
    for t in times:
        fields[t] = {
            name: (k + 1) * t * np.exp(-(pts[:, 0] ** 2 + pts[:, 1] ** 2) / 1e-6)
            for k, name in enumerate(FIELD_NAMES)
        }
    return _FakeResult(pts, cells, fields)


def test_vtk_series_roundtrip(tmp_path):
    import meshio

    res = _fake()
    pvd = write_series(res, tmp_path / "vtk")
    entries = read_pvd(pvd)
    assert [t for t, _ in entries] == [0.5, 1.0]
    for t, path in entries:
        m = meshio.read(path)
        assert m.points.shape == (len(res.mesh_points), 3)
        np.testing.assert_allclose(m.points[:, 0], res.mesh_points[:, 0])
        np.testing.assert_allclose(m.points[:, 1], -res.mesh_points[:, 1])
        for name in FIELD_NAMES:
            np.testing.assert_allclose(m.point_data[name], res.fields[t][name])
        np.testing.assert_allclose(m.point_data["u"][:, 1], -res.fields[t]["u_z"])
    assert not list((tmp_path / "vtk").glob("*.tmp*"))


def test_vtk_rejects_missing_fields(tmp_path):
    res = _fake()
    res.fields = {}
    with pytest.raises(ValueError, match="fields_at"):
        write_series(res, tmp_path)
    res = _fake()
    res.fields[0.5]["T"] = res.fields[0.5]["T"][:-1]
    with pytest.raises(ValueError, match="field 'T'"):
        write_series(res, tmp_path)


def test_pvd_opens_in_pyvista(tmp_path):
    pv = pytest.importorskip("pyvista")
    pvd = write_series(_fake(), tmp_path)
    reader = pv.get_reader(str(pvd))
    assert len(reader.time_values) == 2
    reader.set_active_time_value(1.0)
    mesh = reader.read()[0]
    assert "von_mises" in mesh.point_data


def test_render_views_png(tmp_path):
    pytest.importorskip("pyvista")
    from fem_reference.render import render_views

    res = _fake(n=24)
    paths = render_views(res, 0.9, tmp_path, window=1e-3)
    assert [p.name for p in paths] == ["T_t1.png", "von_mises_t1.png"]
    import matplotlib.image as mpimg

    for p in paths:
        img = mpimg.imread(p)
        assert img.shape[0] > 100 and img.shape[1] > 100
        # the field is drawn: the image is far from uniform
        assert img[..., :3].std() > 0.05
