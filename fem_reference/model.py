"""Discretised model: geometry defaults, assembled operators and their factorisations."""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.sparse as sp

from . import elasticity, heat
from .assembly import features
from .errors import InputError
from .linalg import Factorised
from .mesh import Discretisation, build
from .mesh_surface import ASPECT, GRADING
from .parameters import Parameters

#: level-0 element size near the contact, in units of the reference length
#: ``min(a_cr, a_hertz / 5)`` (level 2 -> 0.2 a_cr for a0 >= 5)
H0_FACTOR = 0.8
#: contact candidates cover r <= CANDIDATES * Hertz radius (the contact only shrinks)
CANDIDATES = 1.1
#: far boundaries at FAR Hertz radii: the clamped boundary lowers the approach by about
#: 0.6 a_hertz / r_out (measured: 3.1% at 20, 0.41% at 150 Hertz radii)
FAR = 300.0
#: extra radial bisections of the fine zone at every level when there is frictional heating:
#: the contact shrinks towards a_cr and its radius is resolved by the radial node spacing
#: (measured on Hertz: one extra bisection gains as much as a whole level; a0 = 5 to t = 3
#: at level 2: max a(t) error 2.1% with 0, 0.9% with 1, 0.3% with 2).  Kept without heating
#: too: the isothermal level-0 radius is 1.6% above Hertz with 0 (0.04% with 2), and the
#: t = 0 state of a heated run is the same isothermal problem.
R_EXTRA = 2
#: temperature dofs farther than THERMAL_REACH diffusion lengths ``sqrt(k t_end)`` from the
#: contact band are held at T = 0 (``mesh.beyond_reach``): the heat kernel's factor there is
#: below ``exp(-THERMAL_REACH^2 / 4) = 2.3e-16``.  Measured against no reach at the default
#: level: a(t) within 3.2e-13 a_cr (a0 = 5) and 4.9e-10 (a0 = 20, which amplifies
#: round-off), about half the tensor mesh's temperature dofs left in the heat problem
#: (docs/fem-mesh.md, "The thermal reach")
THERMAL_REACH = 12.0
#: level-0 geometric growth of the element size outside the fine zone (tensor mesh)
GROWTH = 2.0
#: mesh kind used when ``default_geometry`` is not given one (``mesh.MESH_KINDS``): read at
#: call time, so a benchmark can run both kinds in one process.  ``"surface"`` (refined along
#: the contact band and in the heated zone, docs/fem-mesh.md): a0 = 5 to t = 3 at levels 2
#: and 3, max a(t) error 1.6e-3 and 8.2e-4 against the tensor mesh's 2.8e-3 and 1.1e-3, with
#: 1.04x and 0.77x its unknowns (a0 = 20 to t = 15 at level 2: 212 175 against 383 691);
#: but the level-0 surface mesh does not settle a0 = 5 more accurately than level 1
#: (test_stress_fem), nor put the a0 = 20 centre opening within 0.15 of level 1, nor pass
#: the level-0 dt ladder: the tensor mesh stays the default until those are understood
MESH = "tensor"


def reference_length(prm: Parameters) -> float:
    """Length that sets the mesh size near the contact [m]: min(a_cr, a_hertz / 5)."""
    return min(prm.a_cr, prm.hertz_radius / 5.0)


def default_geometry(
    prm: Parameters,
    t_end: float,
    level: int,
    h_contact: float | None = None,
    r_out: float | None = None,
    z_out: float | None = None,
    r_contact: float | None = None,
    r_extra: int | None = None,
    mesh: str | None = None,
    grading: float | None = None,
    aspect: float | None = None,
    thermal_reach: float | None = None,
) -> dict:
    """Mesh arguments sized from the Hertz radius, a_cr and the diffusion length.

    The far boundaries sit at ``max(FAR a_hertz, 10 sqrt(k t_end))`` (many contact radii and
    many diffusion lengths); the uniform fine zone covers the contact candidates in r and
    ``max(L, sqrt(k t_end) / 2)`` (capped at the Hertz radius) in depth.  ``mesh``
    (default :data:`MESH`) and ``grading`` (default
    :data:`fem_reference.mesh_surface.GRADING`) choose the mesh kind (``mesh.build``).
    The temperature is held at zero farther than ``thermal_reach`` from the band (default
    :data:`THERMAL_REACH` ``sqrt(k t_end)``; ``math.inf``, or ``t_end = 0``: nowhere inside).
    """
    a_h = prm.hertz_radius
    L = reference_length(prm)
    diff = math.sqrt(prm.diffusivity * t_end)
    h = H0_FACTOR * L / 2**level if h_contact is None else float(h_contact)
    rc = CANDIDATES * a_h if r_contact is None else float(r_contact)
    far = max(FAR * a_h, 10.0 * diff)
    geo = {
        "h_contact": h,
        "r_fine": rc + 2 * h * 2**level,
        "z_fine": min(a_h, max(L, 0.5 * diff)),
        "r_out": far if r_out is None else float(r_out),
        "z_out": far if z_out is None else float(z_out),
        "r_contact": rc,
        "level": level,
        "growth": GROWTH,
        "r_extra": R_EXTRA if r_extra is None else int(r_extra),
        "mesh": MESH if mesh is None else str(mesh),
        "grading": GRADING if grading is None else float(grading),
        "aspect": ASPECT if aspect is None else float(aspect),
        "heated_length": diff,
        "thermal_reach": _reach(diff, thermal_reach),
    }
    for key in ("h_contact", "r_out", "z_out", "r_contact"):
        if not (math.isfinite(geo[key]) and geo[key] > 0):
            raise InputError(f"{key} must be a positive finite length [m], got {geo[key]!r}")
    for key in ("grading", "aspect"):
        if not (math.isfinite(geo[key]) and geo[key] > 0):
            raise InputError(f"{key} must be a positive finite number, got {geo[key]!r}")
    return geo


def _reach(diff: float, thermal_reach: float | None) -> float | None:
    """The thermal reach [m] of a run of diffusion length ``diff`` [m]; None: no dof."""
    try:
        reach = THERMAL_REACH * diff if thermal_reach is None else float(thermal_reach)
    except (TypeError, ValueError):
        reach = math.nan
    if thermal_reach is not None and not reach > 0:  # nan included
        raise InputError(f"thermal_reach must be a positive length [m], got {thermal_reach!r}")
    return reach if diff > 0 and math.isfinite(reach) else None


class Model:
    """Mesh, heat and elasticity operators of one parameter set; factorisations cached.

    Parameters
    ----------
    prm : Parameters
    geometry : dict
        Arguments of :func:`fem_reference.mesh.build`.
    counters : dict
        Cost counters, updated in place.
    """

    def __init__(self, prm: Parameters, geometry: dict, counters: dict) -> None:
        self.prm = prm
        self.counters = counters
        self.disc: Discretisation = build(**geometry)
        lame, mu = prm.lame_lambda, prm.shear_modulus
        # both assemblies read the same basis values at the quadrature points: built once
        f = features(self.disc.tbasis)
        self.Ku, self.Th = elasticity.assemble(self.disc, lame, mu, prm.alpha, f)
        self.M, self.K = heat.assemble(self.disc, prm.conductivity, prm.diffusivity, f)
        del f  # about 230 MB at a0 = 20, level 2: freed before the factorisation
        # the history M h of a step is read on the free dofs only (by the heat solve and by
        # the history product); without the rows of the dofs held at zero its product costs
        # half as much at a0 = 20 (the thermal reach, mesh.beyond_reach)
        keep = np.ones(self.disc.n_temperature)
        keep[self.disc.t_dirichlet] = 0.0
        self.M_history = (sp.diags(keep) @ self.M).tocsr()
        self.M_history.eliminate_zeros()
        t0 = time.perf_counter()
        self.elastic = Factorised(self.Ku, self.disc.u_fixed, counters)
        counters["wall_factorise_s"] = (
            counters.get("wall_factorise_s", 0.0) + time.perf_counter() - t0
        )
        self._heat: dict[float, Factorised] = {}

    def heat_solver(self, c: float) -> Factorised:
        """Factorisation of ``c M + K`` (one per distinct coefficient c [1/s])."""
        key = float(c)
        if key not in self._heat:
            t0 = time.perf_counter()
            self._heat[key] = Factorised(c * self.M + self.K, self.disc.t_dirichlet, self.counters)
            self.counters["wall_factorise_s"] = (
                self.counters.get("wall_factorise_s", 0.0) + time.perf_counter() - t0
            )
        return self._heat[key]

    def drop_heat_solver(self, c: float) -> None:
        """Free the factorisation of ``c M + K`` (a start coefficient used no more)."""
        self._heat.pop(float(c), None)

    def surface_probe(self, radii) -> np.ndarray:
        """Sparse matrix giving T(r, z=0) at the radii [m] from the temperature dofs."""
        pts = np.vstack([np.asarray(radii, float), np.zeros(len(radii))])
        return self.disc.tbasis.probes(pts)

    def fields(self, u: np.ndarray, T: np.ndarray) -> dict:
        """Vertex fields (see :func:`fem_reference.elasticity.vertex_fields`)."""
        p = self.prm
        return elasticity.vertex_fields(self.disc, u, T, p.lame_lambda, p.shear_modulus, p.alpha)
