"""The FE's VTK files and renderings state their time unit: seconds in the files (the FE's
unit), with the dimensionless k t/a_cr^2 of the reports beside it."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

import fem_reference as fr
from comparison.mapping import parameters_for_a0
from fem_reference.render import time_label
from fem_reference.vtk import read_pvd


@pytest.fixture(scope="module")
def run():
    prm = fr.Parameters(**parameters_for_a0(5.0))
    ts = prm.time_scale
    return fr.solve(prm, 0.5 * ts, level=0, fields_at=[0.25 * ts, 0.5 * ts]), ts


def _field_data(vtu) -> dict[str, float]:
    """FieldData arrays of a .vtu, read from the XML itself (not through meshio)."""
    root = ET.parse(vtu).getroot()
    return {
        a.get("Name"): float(a.text)
        for a in root.iter("DataArray")
        if a.get("NumberOfTuples") == "1" and a.get("format") == "ascii"
    }


def test_vtu_files_carry_the_time_in_both_units(run, tmp_path):
    res, ts = run
    pvd = res.write_vtk(tmp_path)
    entries = read_pvd(pvd)
    assert [t for t, _ in entries] == pytest.approx([0.25 * ts, 0.5 * ts])  # seconds
    for t, vtu in entries:
        fd = _field_data(vtu)
        assert fd["TimeValue"] == fd["time_s"] == pytest.approx(t, rel=1e-15)
        assert fd["time_scale_s"] == pytest.approx(ts, rel=1e-15)
        assert fd["time_k_t_per_a_cr2"] == pytest.approx(t / ts, rel=1e-12)
        assert set(meshio.read(vtu).point_data) >= {"T", "von_mises", "u"}  # still readable
    text = pvd.read_text()
    assert "time t in s" in text and f"t / {ts:.6g} s" in text and "k t / a_cr^2" in text


def test_pyvista_reads_the_time_field_data(run, tmp_path):
    pv = pytest.importorskip("pyvista")
    res, _ = run
    pvd = res.write_vtk(tmp_path)
    mesh = pv.read(str(read_pvd(pvd)[-1][1]))
    assert mesh.field_data["time_k_t_per_a_cr2"][0] == pytest.approx(0.5, rel=1e-12)


def test_render_title_gives_both_units(run, tmp_path):
    assert time_label(0.7394, 0.2465) == "t = 0.7394 s (k t/a_cr^2 = 3)"
    assert time_label(0.7394, None) == "t = 0.7394 s"
    assert time_label(0.7394, math.inf) == "t = 0.7394 s"  # no heating: no time scale
    pytest.importorskip("pyvista")
    from fem_reference.render import render_views

    res, ts = run
    paths = render_views(res, 0.5 * ts, tmp_path)
    assert [p.name for p in paths] == [f"T_t{0.5 * ts:.4g}.png", f"von_mises_t{0.5 * ts:.4g}.png"]
    import matplotlib.image as mpimg

    assert np.asarray(mpimg.imread(paths[0]))[..., :3].std() > 0.05
