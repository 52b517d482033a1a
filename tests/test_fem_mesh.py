"""The FE meshes: the surface-graded mesh (fem_reference.mesh_surface) and the dof sets
both kinds hand to the solver (fem_reference.mesh.build)."""

from __future__ import annotations

import numpy as np
import pytest
from skfem import Basis, ElementQuad2

import fem_reference as fr
from fem_reference import mesh_surface
from fem_reference.errors import InputError
from fem_reference.mesh import build
from fem_reference.model import default_geometry

BASE = {
    "E": 210e9,
    "nu": 0.3,
    "alpha": 12e-6,
    "conductivity": 50.0,
    "diffusivity": 1.4e-5,
    "friction": 0.3,
    "speed": 0.1,
    "load": 2.0e5,
    "radius": 1.0,
}


@pytest.fixture(scope="module")
def prm():
    return fr.Parameters(**BASE)


@pytest.fixture(scope="module")
def surface_levels(prm):
    """Geometry and discretisation of the surface mesh at levels 0, 1, 2."""
    out = []
    for level in (0, 1, 2):
        geo = default_geometry(prm, 0.0, level, mesh="surface")
        out.append((geo, build(**geo)))
    return out


def test_band_spacing_is_uniform_and_halves_with_the_level(surface_levels):
    spacing = []
    for geo, d in surface_levels:
        r = d.surface_all_r
        band = r[r <= geo["r_fine"] * (1 + 1e-12)]
        h = np.diff(band)
        # biquadratic: two nodes per element edge of size h_contact / 2**r_extra
        expect = 0.5 * geo["h_contact"] / 2 ** geo["r_extra"]
        np.testing.assert_allclose(h, expect, rtol=1e-9)
        spacing.append(h[0])
    np.testing.assert_allclose(np.array(spacing[:-1]) / spacing[1:], 2.0, rtol=1e-9)
    # every level's contact nodes are nodes of the next level (nested in the band)
    for (_, coarse), (_, fine) in zip(surface_levels[:-1], surface_levels[1:]):
        assert np.isin(
            np.round(coarse.surface_r / spacing[-1]), np.round(fine.surface_r / spacing[-1])
        ).all()


def test_far_boundaries_do_not_move_with_the_level(surface_levels):
    outs = {(d.r_out, d.z_out) for _, d in surface_levels}
    assert len(outs) == 1
    geo, d = surface_levels[0]
    # rounded up to whole root cells: by less than a quarter of the shorter side
    assert geo["r_out"] <= d.r_out < 1.25 * geo["r_out"]
    assert geo["z_out"] <= d.z_out < 1.25 * geo["z_out"]


def test_quads_are_positive_and_the_mesh_conforming(surface_levels):
    _, d = surface_levels[1]
    m = d.mesh
    detj = d.tbasis.mapping.detDF(d.tbasis.X)
    assert np.all(detj > 0)
    # a conforming mesh has boundary facets only on the four sides of the rectangle
    x = m.p[:, m.facets[:, m.boundary_facets()]]
    on_side = (
        np.isclose(x[0], 0.0).all(axis=0)
        | np.isclose(x[1], 0.0).all(axis=0)
        | np.isclose(x[0], d.r_out).all(axis=0)
        | np.isclose(x[1], d.z_out).all(axis=0)
    )
    assert on_side.all()
    # total area is the rectangle's
    area = Basis(m, ElementQuad2()).dx.sum()
    assert area == pytest.approx(d.r_out * d.z_out, rel=1e-12)


def test_surface_weights_integrate_the_area(surface_levels):
    _, d = surface_levels[2]
    # sum of the nodal weights of a unit pressure on all of z = 0: pi r_out^2
    assert d.weights_all.sum() == pytest.approx(np.pi * d.r_out**2, rel=1e-12)


def test_dofs_grow_like_the_surface_not_the_volume(prm, surface_levels):
    """Each level doubles the band points; the surface mesh's dofs grow by less than 2x
    per level, the tensor mesh's by about 4x (fine columns to the far boundary)."""
    n_surf = [d.n_temperature for _, d in surface_levels]
    n_tens = [build(**default_geometry(prm, 0.0, lv, mesh="tensor")).n_temperature for lv in (0, 1)]
    ratios = np.array(n_surf[1:]) / n_surf[:-1]
    assert np.all(ratios < 2.0), ratios
    assert n_tens[1] / n_tens[0] > 3.5
    # about the same contact nodes at the same level (the tensor's fine zone rounds its
    # spacing down to fit a whole number of intervals)
    n_t = build(**default_geometry(prm, 0.0, 1, mesh="tensor")).surface.size
    assert abs(n_t / surface_levels[1][1].surface.size - 1) < 0.1


def test_triangles_are_right_isosceles():
    """Longest-edge refinement of right isosceles triangles keeps them right isosceles."""
    m = mesh_surface.graded_triangles(0.1, 2.0, 50.0, 40.0, 0.5)
    p = m.p[:, m.t]
    e = np.sort(
        np.stack([np.linalg.norm(p[:, i] - p[:, (i + 1) % 3], axis=0) for i in range(3)]), axis=0
    )
    np.testing.assert_allclose(e[0], e[1], rtol=1e-9)
    np.testing.assert_allclose(e[2], np.sqrt(2) * e[0], rtol=1e-9)


def test_unknown_mesh_kind_is_an_input_error(prm):
    with pytest.raises(InputError, match="^mesh must be one of"):
        build(**default_geometry(prm, 0.0, 0, mesh="hex"))


def test_heated_zone_cap_halves_with_the_level(prm):
    """Within HEATED_ZONE l_T of the band no quadrilateral exceeds l_T / (4 2**level), and
    without a diffusion length (t_end = 0) the cap is off (the same mesh as before it)."""
    t_end = 3.0 * prm.time_scale
    l_t = np.sqrt(prm.diffusivity * t_end)
    for level in (0, 1):
        geo = default_geometry(prm, t_end, level, mesh="surface")
        assert geo["heated_length"] == pytest.approx(l_t)
        d = build(**geo)
        m = d.mesh
        p = m.p[:, m.t]  # (2, 4, n_quads)
        dist = np.hypot(np.maximum(p[0] - geo["r_fine"], 0.0), p[1]).max(axis=0)
        inside = dist <= mesh_surface.HEATED_ZONE * l_t
        # the quads of a triangle of leg L have area L^2 / 6 each; the size convention is
        # L / 2 (the band's quads are h_contact / 2**r_extra wide on triangles of leg 2x that)
        area = d.tbasis.dx.sum(axis=1)
        size = 0.5 * np.sqrt(6.0 * area)
        cap = mesh_surface.heated_cap(l_t, level)
        assert cap == pytest.approx(l_t / (4 * 2**level))
        # the largest heated-zone element is the cap (within one halving), not larger
        assert cap / 2 < size[inside].max() <= cap * (1 + 1e-9)
    assert mesh_surface.heated_cap(0.0, 3) == np.inf
    geo0 = default_geometry(prm, 0.0, 0, mesh="surface")
    cold = build(**geo0).mesh
    hr = geo0["h_contact"] / 2 ** geo0["r_extra"]
    off = mesh_surface.surface_quads(hr, geo0["r_fine"], geo0["r_out"], geo0["z_out"])
    assert cold.p.shape == off.p.shape


def test_thermal_reach_holds_the_far_temperature_at_zero(prm):
    """Every temperature dof farther than ``THERMAL_REACH sqrt(k t_end)`` from the band is a
    Dirichlet dof, every nearer one (the candidates among them) is free, and the far
    boundaries stay Dirichlet; isothermal geometries (``t_end = 0``) and ``math.inf`` have
    no reach, and a non-positive reach is an input error naming it."""
    from fem_reference.model import THERMAL_REACH

    t_end = 2.0 * prm.a_cr**2 / prm.diffusivity
    geo = default_geometry(prm, t_end, 0)
    reach = THERMAL_REACH * np.sqrt(prm.diffusivity * t_end)
    assert geo["thermal_reach"] == pytest.approx(reach)
    d = build(**geo)
    x = d.tbasis.doflocs
    dist = np.hypot(np.maximum(x[0] - geo["r_contact"], 0.0), x[1])
    fixed = np.zeros(d.n_temperature, bool)
    fixed[d.t_dirichlet] = True
    far = (np.abs(x[0] - d.r_out) < 1e-9 * d.r_out) | (np.abs(x[1] - d.z_out) < 1e-9 * d.z_out)
    assert np.array_equal(fixed, (dist > reach) | far)
    assert 0 < fixed.sum() < d.n_temperature and not fixed[d.surface].any()
    assert default_geometry(prm, 0.0, 0)["thermal_reach"] is None
    assert default_geometry(prm, t_end, 0, thermal_reach=np.inf)["thermal_reach"] is None
    unreached = build(**default_geometry(prm, t_end, 0, thermal_reach=np.inf))
    assert unreached.t_dirichlet.size == far.sum()
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(InputError, match="thermal_reach"):
            default_geometry(prm, t_end, 0, thermal_reach=bad)
