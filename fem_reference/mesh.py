"""Graded tensor-product mesh of the truncated half-space and its dof bookkeeping.

The body occupies ``0 <= r <= r_out``, ``0 <= z <= z_out`` (z points into the body, the
contact surface is ``z = 0``).  Node arrays are uniform (size ``h_base``) in a fine zone
that holds the contact and the early thermal layer, then grow geometrically (ratio
``growth``) to the far boundaries.  ``level`` bisects every interval ``level`` times, so it
halves the element size everywhere and keeps the grading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from skfem import (
    Basis,
    ElementQuad2,
    ElementVector,
    FacetBasis,
    LinearForm,
    MeshQuad,
    asm,
)

from . import mesh_surface
from .errors import InputError


def graded_nodes(fine: float, h: float, outer: float, growth: float) -> np.ndarray:
    """Node coordinates: uniform spacing <= h on [0, fine], then geometric growth to outer.

    Parameters
    ----------
    fine, outer : float
        End of the uniform zone and of the domain [m], ``0 < fine < outer``.
    h : float
        Spacing in the uniform zone [m].
    growth : float
        Ratio of consecutive interval lengths beyond the uniform zone (> 1).
    """
    n = max(1, math.ceil(fine / h - 1e-9))
    x = list(np.linspace(0.0, fine, n + 1))
    step = fine / n
    while x[-1] < outer:
        step *= growth
        if x[-1] + step >= outer or outer - (x[-1] + step) < 0.5 * step * growth:
            x.append(outer)
            break
        x.append(x[-1] + step)
    return np.asarray(x)


def bisect(x: np.ndarray, times: int) -> np.ndarray:
    """Insert midpoints ``times`` times (halves every interval each time)."""
    for _ in range(times):
        mid = 0.5 * (x[:-1] + x[1:])
        x = np.sort(np.concatenate([x, mid]))
    return x


@dataclass
class Discretisation:
    """Mesh, bases and the dof sets the solver needs.

    Attributes
    ----------
    mesh : skfem.MeshQuad
    tbasis : skfem.Basis
        Biquadratic scalar basis (temperature); its dof ``i`` sits at ``tbasis.doflocs[:, i]``.
    ubasis : skfem.Basis
        Vector biquadratic basis; dof ``2 i`` is u_r and ``2 i + 1`` is u_z at scalar dof ``i``
        (built when first read: the model assembles on the scalar basis, and only the field
        output interpolates on this one; building it took 1 s at a0 = 20, level 2).
    surface : ndarray of int
        Scalar dofs on ``z = 0`` with ``r <= r_contact`` (contact candidates), sorted by r.
    surface_r : ndarray
        Their radii [m].
    weights : ndarray
        ``w_j = int phi_j 2 pi r dr`` on ``z = 0`` [m^2]: nodal force of a unit pressure.
    t_dirichlet, u_fixed : ndarray of int
        Temperature dofs with T = 0 (far boundaries, and every dof farther than the thermal
        reach from the contact band, :func:`beyond_reach`) and displacement dofs held at zero.
    """

    mesh: MeshQuad
    tbasis: Basis
    surface: np.ndarray
    surface_r: np.ndarray
    weights: np.ndarray
    surface_all: np.ndarray
    surface_all_r: np.ndarray
    weights_all: np.ndarray
    t_dirichlet: np.ndarray
    u_fixed: np.ndarray
    r_out: float
    z_out: float
    h_contact: float

    @property
    def n_temperature(self) -> int:
        return self.tbasis.N

    @property
    def n_displacement(self) -> int:
        return 2 * self.tbasis.N

    @cached_property
    def ubasis(self) -> Basis:
        return Basis(self.mesh, ElementVector(ElementQuad2()))

    @cached_property
    def t_free(self) -> np.ndarray:
        """Temperature dofs not held at zero (the complement of ``t_dirichlet``), sorted;
        made once (the start sub-step's fixed point reads it on every iteration) and
        read-only."""
        free = np.setdiff1d(np.arange(self.n_temperature), self.t_dirichlet)
        free.setflags(write=False)
        return free


@LinearForm
def _unit_pressure(v, w):
    return v * 2.0 * np.pi * w.x[0]


#: largest mesh (vertices) built: level 6 of the default tensor geometry has ~6e5; beyond
#: the limit the dense per-candidate responses and the factorisations exhaust the memory
MAX_VERTICES = 2_000_000
#: lower estimate of the surface mesh's vertices per band element (a priori size check)
SURFACE_VERTICES_PER_BAND_ELEMENT = 15
#: mesh kinds of :func:`build`
MESH_KINDS = ("tensor", "surface")


def tensor_mesh(
    h0: float,
    r_fine: float,
    z_fine: float,
    r_out: float,
    z_out: float,
    level: int,
    growth: float,
    r_extra: int,
) -> MeshQuad:
    """Graded tensor-product mesh (module doc): level-0 size ``h0``, ``level`` bisections."""
    rx = bisect(graded_nodes(r_fine, h0, r_out, growth), level)
    for _ in range(r_extra):  # extra radial bisections of the fine zone only
        inner = rx[rx <= r_fine * (1 + 1e-12)]
        rx = np.unique(np.concatenate([rx, 0.5 * (inner[:-1] + inner[1:])]))
    zx = bisect(graded_nodes(z_fine, h0, z_out, growth), level)
    if rx.size * zx.size > MAX_VERTICES:
        raise InputError(
            f"h_contact = {h0 / 2**level:.3g} m gives a {rx.size} x {zx.size} vertex mesh "
            f"(limit {MAX_VERTICES:.0e}); choose a larger h_contact or a lower level"
        )
    return MeshQuad.init_tensor(rx, zx)


def build(
    h_contact: float,
    r_fine: float,
    z_fine: float,
    r_out: float,
    z_out: float,
    r_contact: float,
    level: int,
    growth: float = 1.5,
    r_extra: int = 0,
    mesh: str = "tensor",
    grading: float = mesh_surface.GRADING,
    aspect: float = 1.0,
    heated_length: float = 0.0,
    thermal_reach: float | None = None,
) -> Discretisation:
    """Build the mesh and the dof sets.

    Parameters
    ----------
    h_contact : float
        Element size near the contact at ``level`` [m] (the level-0 size is
        ``h_contact * 2**level``); the radial size on the contact is
        ``h_contact / 2**r_extra`` on both kinds of mesh.
    r_fine, z_fine : float
        Extent of the uniform fine zone in r and z [m] (``"surface"``: r_fine is the
        uniformly fine band of ``z = 0``; z_fine is not used).
    r_out, z_out : float
        Far boundaries [m] (``"surface"``: rounded up to whole root cells,
        :func:`fem_reference.mesh_surface.root_cell`).
    r_contact : float
        Surface nodes with ``r <= r_contact`` are contact candidates [m].
    level : int
        Number of bisections of the level-0 arrays (``"surface"``: halvings of the band size).
    growth : float
        Geometric ratio of the level-0 arrays outside the fine zone (``"tensor"``).
    r_extra : int
        Extra bisections of the radial intervals of the fine zone (the contact edge is
        resolved by the radial node spacing; the depth needs less).
    mesh : str
        ``"tensor"`` (graded tensor product) or ``"surface"`` (refined along the contact
        band only, :mod:`fem_reference.mesh_surface`).
    grading : float
        Growth of the element size with the distance to the band (``"surface"``).
    aspect : float
        Depth over radial element size (``"surface"``).
    heated_length : float
        Diffusion length ``sqrt(k t_end)`` of the run [m] (``"surface"``: sets the heated-zone
        cap, :func:`fem_reference.mesh_surface.heated_cap`; 0: no cap).
    thermal_reach : float or None
        Temperature dofs farther than this from the band ``z = 0, r <= r_contact`` [m] are
        held at T = 0 (:func:`beyond_reach`); None: only the far boundaries are.
    """
    if mesh not in MESH_KINDS:
        raise InputError(f"mesh must be one of {', '.join(MESH_KINDS)}, got {mesh!r}")
    if not (0 < r_fine < r_out and 0 < z_fine < z_out):
        raise InputError(
            f"domain must exceed the fine zone: r_out={r_out:g} m > {r_fine:g} m, "
            f"z_out={z_out:g} m > {z_fine:g} m"
        )
    if mesh == "tensor":
        m = tensor_mesh(h_contact * 2**level, r_fine, z_fine, r_out, z_out, level, growth, r_extra)
    else:
        hr = h_contact / 2**r_extra
        cap = mesh_surface.heated_cap(heated_length, level)
        zone = mesh_surface.HEATED_ZONE * heated_length
        # checked before refining (measured 15-40 vertices per band element; the heated
        # zone adds at least one vertex per capped element of its area)
        estimate = SURFACE_VERTICES_PER_BAND_ELEMENT * r_fine / hr
        if math.isfinite(cap):
            estimate += (r_fine + zone) * zone / max(cap, hr) ** 2
        if estimate > MAX_VERTICES:
            raise InputError(
                f"h_contact = {h_contact:.3g} m gives about {estimate:.2g} vertices "
                f"(limit {MAX_VERTICES:.0e}); choose a larger h_contact or a lower level"
            )
        m = mesh_surface.surface_quads(hr, r_fine, r_out, z_out, grading, aspect, cap, zone)
        if m.p.shape[1] > MAX_VERTICES:
            raise InputError(
                f"h_contact = {h_contact:.3g} m gives {m.p.shape[1]} vertices "
                f"(limit {MAX_VERTICES:.0e}); choose a larger h_contact or a lower level"
            )
    return _discretise(m, r_contact, h_contact, thermal_reach)


def beyond_reach(doflocs: np.ndarray, band: float, reach: float | None) -> np.ndarray:
    """Dofs farther than ``reach`` [m] from the band ``z = 0, 0 <= r <= band`` [m].

    Heat enters only through the band.  Over a run of diffusion length ``l = sqrt(k t_end)``
    the half-space temperature at a distance ``d`` from every heated point carries the heat
    kernel's factor ``exp(-d^2 / (4 l^2))`` at the largest age ``t_end``: below 2.3e-16
    beyond ``d = 12 l`` (``model.THERMAL_REACH``).  Holding those dofs at zero takes them
    out of every heat solve, heat response and history product (the change it makes is
    measured in docs/fem-mesh.md, "The thermal reach").  None: no dof.
    """
    if reach is None:
        return np.zeros(0, dtype=np.int64)
    d = np.hypot(np.maximum(doflocs[0] - band, 0.0), doflocs[1])
    return np.nonzero(d > reach)[0]


def _discretise(
    mesh: MeshQuad, r_contact: float, h_contact: float, thermal_reach: float | None = None
) -> Discretisation:
    """Biquadratic bases, surface weights and boundary dof sets of a mesh of the
    rectangle ``[0, r_out] x [0, z_out]`` (its bounding box)."""
    r_out, z_out = (float(v) for v in mesh.p.max(axis=1))
    tb = Basis(mesh, ElementQuad2())
    loc = tb.doflocs
    tol = 1e-9 * max(r_out, z_out)
    top = mesh.facets_satisfying(lambda x: np.abs(x[1]) < tol, boundaries_only=True)
    fb = FacetBasis(mesh, ElementQuad2(), facets=top)
    wvec = asm(_unit_pressure, fb)
    # the axis vertex's weight int phi_0 2 pi r dr is exactly 0 for the quadratic trace;
    # quadrature leaves round-off of either sign, which would make it a pressure node
    wvec[np.abs(loc[0]) < tol] = 0.0
    on_top = np.nonzero(np.abs(loc[1]) < tol)[0]
    on_top = on_top[np.argsort(loc[0, on_top])]
    cand = on_top[loc[0, on_top] <= r_contact * (1 + 1e-12)]
    far = np.nonzero((np.abs(loc[0] - r_out) < tol) | (np.abs(loc[1] - z_out) < tol))[0]
    axis = np.nonzero(np.abs(loc[0]) < tol)[0]
    u_fixed = np.unique(np.concatenate([2 * axis, 2 * far, 2 * far + 1]))
    return Discretisation(
        mesh=mesh,
        tbasis=tb,
        surface=cand,
        surface_r=loc[0, cand].copy(),
        weights=wvec[cand].copy(),
        surface_all=on_top,
        surface_all_r=loc[0, on_top].copy(),
        weights_all=wvec[on_top].copy(),
        t_dirichlet=np.union1d(far, beyond_reach(loc, r_contact, thermal_reach)),
        u_fixed=u_fixed,
        r_out=r_out,
        z_out=z_out,
        h_contact=h_contact,
    )
