"""What a coupled march needs that does not depend on the time step: the model, the
candidates' unit responses ``C`` and ``U``, and the per-coefficient responses ``V_c``,
``S_c`` built from them (the reduction is described in ``fem_reference.stepper``).

A :class:`Setup` is built once per parameter set and mesh; the companion runs of the
``rtol`` estimate (``dterror``) share it with the main run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from .errors import SolverError
from .history_product import HistoryProduct, distance_order
from .linalg import Factorised
from .model import Model
from .parameters import Parameters

#: columns per block of the multi-right-hand-side precomputation.  CHOLMOD's solve (as
#: cholespy builds it) costs less per column in small blocks, which stay in cache: at
#: a0 = 20, level 2 (tensor), 5.7-5.9 ms per heat column in blocks of 4-8 against 7.7-8.1
#: in blocks of 64 and 9.2 in blocks of 256; elastic 20-21 against 24 and 29 ms
CHUNK = 8


def _blocks(n: int):
    """Column slices of at most :data:`CHUNK` columns covering ``range(n)``."""
    return (slice(j0, min(j0 + CHUNK, n)) for j0 in range(0, n, CHUNK))


@dataclass
class Setup:
    """The discrete problem of one parameter set and mesh, independent of the time step.

    Attributes
    ----------
    prm : Parameters
    geometry : dict
        Mesh arguments (``model.default_geometry``).
    model : Model
        Mesh, operators and the elasticity factorisation.
    counters : dict
        Cost counters shared with the factorisations (``factorisations``,
        ``back_substitutions``, ``wall_factorise_s``, ``condition_factorised_max``).
    r, weights : ndarray
        Radii [m] and unit-pressure weights [m^2] of the contact candidates.
    nodes : ndarray of int
        Their scalar (temperature) dofs; u_z is displacement dof ``2 nodes + 1``.
    shape : ndarray
        Initial gap ``r^2 / (2 R)`` [m].
    C : (n, n) ndarray
        Candidates' u_z per unit nodal force [m/N] (symmetrised).
    U : (N_free, n) ndarray or None
        ``U = Th^T X`` on the free temperature dofs (``model.disc.t_free``, the rows): the
        candidates' u_z per unit nodal temperature is ``U^T T[t_free]`` [m/K]
        (:meth:`thermal_gap`; the dofs held at zero have no rows, their T is 0); None
        without heating.  Fortran-ordered, so that a block of its columns is contiguous.
    wall_setup_s, wall_precompute_s : float
        Wall time of the model (assembly, factorisation) and of ``C``, ``U`` [s].
    """

    prm: Parameters
    geometry: dict
    model: Model
    counters: dict
    r: np.ndarray
    weights: np.ndarray
    nodes: np.ndarray
    shape: np.ndarray
    C: np.ndarray
    U: np.ndarray | None
    wall_setup_s: float
    wall_precompute_s: float

    @classmethod
    def build(cls, prm: Parameters, geometry: dict) -> Setup:
        """Mesh, factorise and compute the unit responses on the candidates."""
        t0 = time.perf_counter()
        counters: dict = {"factorisations": 0, "back_substitutions": 0}
        model = Model(prm, geometry, counters)
        t1 = time.perf_counter()
        disc = model.disc
        heated = prm.heating > 0 and prm.alpha > 0
        C, U = _unit_responses(model, disc.surface, heated)
        return cls(
            prm,
            geometry,
            model,
            counters,
            disc.surface_r,
            disc.weights,
            disc.surface,
            disc.surface_r**2 / (2.0 * prm.radius),
            C,
            U,
            t1 - t0,
            time.perf_counter() - t1,
        )

    @property
    def heated(self) -> bool:
        """Whether there is frictional heating with thermal expansion."""
        return self.U is not None

    @property
    def uz(self) -> np.ndarray:
        """Displacement dofs u_z of the candidates."""
        return 2 * self.nodes + 1

    @property
    def heat(self) -> np.ndarray:
        """``f V`` at every candidate [W/N], the columns of ``H``; 0 at the axis node.

        The axis node (unit-pressure weight ``w_0 = 0``) gets no heat: its multiplier is not
        a contact force (``contact.active_set``) and its frictional power ``f V int p phi_0
        2 pi r dr`` vanishes with the weight.  Its multiplier is a small fraction of its
        neighbour's, but of either sign; heated by it, the surface mesh put a heat sink of
        -0.2% of the neighbour's input on the axis at a0 = 5.
        """
        return np.where(self.weights > 0, self.prm.heating, 0.0)

    @cached_property
    def temperature_order(self) -> np.ndarray:
        """The free temperature dofs (``disc.t_dirichlet`` left out: ``V_c`` is zero there)
        by their distance to the candidates' band (the column order of the truncated
        history product, ``fem_reference.history_product``)."""
        disc = self.model.disc
        free = disc.t_free
        return free[distance_order(disc.tbasis.doflocs[:, free], float(self.r.max()))]

    def thermal_response(self, hs: Factorised, order: np.ndarray | None = None) -> np.ndarray:
        """``V_c^T = (A_c^-1 U)^T`` [m/W]: the candidates' u_z per unit nodal heat load of a
        step with matrix ``A_c`` (``hs``, factorised); n x N_T, its columns in dof order, or
        n x ``order.size`` with the columns ``order`` (a permutation of the free dofs: the
        columns of the fixed ones are zero).  Stored transposed and C-ordered: the per-step
        product ``V_c^T (M h)`` (``history_product``) reads a prefix of the columns of the
        rows next to the contact, i.e. one contiguous run per row; on Fortran order those
        rows are a short run per column, and the product took 1.3 to 2.8 times as long
        (7.7 against 4.6 ms for 400 rows and 31 000 columns at a0 = 20, level 2).  A block
        of :data:`CHUNK` rows is filled from the solve's (N_free, CHUNK) result, which
        stays in cache while it is read with a stride of the block width.
        """
        n = self.nodes.size
        width = self.model.disc.n_temperature if order is None else order.size
        out = np.empty((n, width))
        t_free = self.model.disc.t_free
        if not np.array_equal(hs.free, t_free):
            raise ValueError("the heat operator's free dofs are not the model's")
        # solved on the free dofs only: no scatter to all N_T dofs and gather back per block
        if order is None:
            out[:] = 0.0
            for cols in _blocks(n):
                out[cols, t_free] = hs.solve_free(self.U[:, cols]).T
            return out
        at = np.minimum(np.searchsorted(t_free, order), t_free.size - 1)
        if not np.array_equal(t_free[at], order):
            raise ValueError("order must list free temperature dofs")
        for cols in _blocks(n):
            out[cols] = hs.solve_free(self.U[:, cols])[at].T
        return out

    def thermal_gap(self, T: np.ndarray) -> np.ndarray:
        """``U^T T``: the candidates' u_z [m] of the temperature dofs ``T`` (N_T,) [K]."""
        return self.U.T @ T[self.model.disc.t_free]

    def step_matrix(self, VT: np.ndarray, ordered: bool = False) -> np.ndarray:
        """``S_c = C + V_c^T H`` [m/N]: the candidates' u_z per unit nodal force, thermal
        expansion of the same step's frictional heat included (``VT`` from
        :meth:`thermal_response`, its columns in :attr:`temperature_order` if
        ``ordered``)."""
        if not ordered:
            return self.C + VT[:, self.nodes] * self.heat
        position = np.full(self.model.disc.n_temperature, -1)
        position[self.temperature_order] = np.arange(self.temperature_order.size)
        cols = position[self.nodes]
        if np.any(cols < 0):  # a candidate held at T = 0: the reach would cut its own heat
            raise SolverError("a contact candidate lies beyond the thermal reach")
        return self.C + VT[:, cols] * self.heat

    def responses(self, hs: Factorised) -> tuple[np.ndarray, HistoryProduct]:
        """``S_c`` (:meth:`step_matrix`) and the truncated history product ``V_c^T (M h)``
        of a step with matrix ``A_c`` (``hs``), both from one :meth:`thermal_response` in
        :attr:`temperature_order`."""
        order = self.temperature_order
        VT = self.thermal_response(hs, order)
        n_dofs = self.model.disc.n_temperature
        return self.step_matrix(VT, ordered=True), HistoryProduct(VT, order, n_dofs)


def _unit_responses(model: Model, nodes: np.ndarray, heated: bool):
    """``C`` (n x n) and ``U = Th^T X`` on the free temperature dofs (N_free x n; the dofs
    held at zero have T = 0 and need no rows) in column blocks, solved on the free
    displacement dofs; the full ``X = K^-1 E_z`` is never stored."""
    disc, fe = model.disc, model.elastic
    n = nodes.size
    position = np.full(disc.n_displacement, -1)
    position[fe.free] = np.arange(fe.free.size)
    uz = position[2 * nodes + 1]
    if np.any(uz < 0):  # the axis fixes u_r only, the far boundaries lie beyond the band
        raise SolverError("a contact candidate's u_z is held fixed")
    C = np.empty((n, n))
    U = None
    if heated:
        t_free = disc.t_free
        U = np.empty((t_free.size, n), order="F")
        # Th^T restricted to the free displacement rows and free temperature columns, once
        thermal = sp.csr_matrix(model.Th[fe.free][:, t_free].T)
    for cols in _blocks(n):
        k = cols.stop - cols.start
        B = np.zeros((fe.free.size, k))
        B[uz[cols], np.arange(k)] = 1.0
        Xc = fe.solve_free(B)
        C[:, cols] = Xc[uz]
        if heated:
            U[:, cols] = thermal @ Xc
    return 0.5 * (C + C.T), U  # C is symmetric up to round-off
