"""The collocation system of one time level on a K-interval contact region (fast scheme).

A region is described by ``central`` (does the first interval start on the axis?) and the
ascending edge vector ``x``: ``(a,)`` for a disk, ``(b, a)`` for an annulus,
``(a1, b2, a2)`` for a disk plus a ring, ``(b1, a1, b2, a2)`` for two annuli, and so on.
Interval ``k`` is a block (:mod:`bie_solver.fast_blocks`); the unknowns are the blocks'
coefficients and ``Delta0``; each block is collocated at its own points and acts on the
other blocks' points through its exterior Boussinesq displacement and on every point
through its Hankel transform (thermal operators).  The edge coefficients of all blocks,
in the order of ``x``, vanish at the physical edges: one code path for every K.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import fast_steps as fs
from . import hankel as hk
from .fast_blocks import AnnulusBlock, DiskBlock
from .regions import Region, make_region

#: far-grid end once an annulus block is present: the dense annulus transforms cost
#: ~ xi_far^2, and the truncation error (~ xi_far^-3, 3e-5 relative in a at 120) is
#: acceptable there; a lone disk keeps the History's own xi_far.  Next to a hole the
#: truncation error is a function of xi_far times the hole's width, not of xi_far a, so the
#: ``FAR_XI_A / a`` shortening of a large disk's grid must not apply: with it (a0 = 20,
#: dt = 0.05, 32 functions: the grid ended at 70) the current interval's short-wave heat at
#: the edges of a newborn hole was dropped, the ring's inner edge came out with a negative
#: square-root coefficient (a zone 0.0018 wide, -1.6e-3 of the pressure scale) and the
#: step cycled at t = 6.35; ending at 120 the run is clean to t = 15.  The shortened grid
#: never ends below ``fast_steps.XI_FAR_MIN`` = 120, so here the grid ends at 120
XI_FAR_ANNULUS = 120.0
#: the far operator is re-evaluated when an edge moved by more than this fraction of the
#: smallest hole (the inner edge coefficients are small and sensitive); a lone disk has no
#: hole and keeps the far operator of its predicted radius (change < 1e-8 relative)
FAR_REFRESH = 1e-2


def edge_slices(central: bool, n_intervals: int) -> list[slice]:
    """Slice of the edge vector belonging to each interval."""
    out, start = [], 0
    for k in range(n_intervals):
        ne = 1 if (central and k == 0) else 2
        out.append(slice(start, start + ne))
        start += ne
    return out


def block_edges(central: bool, x: np.ndarray, slices: list[slice]) -> list[tuple]:
    """Each block's edges: ``(a,)`` for the disk, ``(b, a)`` for an annulus around a
    central hole and ``(b, a, w)`` for one whose inner edge borders a hole of width
    ``w`` between two intervals (its basis is graded on that width)."""
    out = []
    for sl in slices:
        e = tuple(float(v) for v in x[sl])
        if len(e) == 2 and sl.start > 0:
            e = e + (e[0] - float(x[sl.start - 1]),)
        out.append(e)
    return out


def n_intervals(central: bool, n_edges: int) -> int:
    return (n_edges + 1) // 2 if central else n_edges // 2


def holes(central: bool, x: np.ndarray) -> list[tuple[float, float]]:
    """Gaps between intervals, the central hole ``(0, b)`` included; contact and holes
    alternate from the axis."""
    e = np.concatenate([[0.0], x])
    return [(float(e[j]), float(e[j + 1])) for j in range(x.size) if (j % 2 == 0) != central]


def smallest_feature(central: bool, x: np.ndarray) -> float:
    """Width of the narrowest hole (inf for a lone disk)."""
    hs = holes(central, x)
    return min((h[1] - h[0] for h in hs), default=math.inf)


def hole_scaling(central: bool, x: np.ndarray) -> np.ndarray:
    """Factors on the edge coefficients that remove the trivial root of a closing hole.

    The stress-intensity coefficient of an edge next to a hole of width ``w`` in a
    pressure field ``-e + c s^2/2`` behaves like ``b (c b^2/3 - e)`` for a central hole
    of radius ``b`` and like ``sqrt(w) (c w^2/16 - e)`` for a ring gap: zero at ``w = 0``
    as well as at the physical width, and Newton started near a freshly opened hole is
    drawn to the trivial root.  Dividing by ``b`` (central) and ``sqrt(w)`` (ring gap)
    leaves only the physical root; the roots elsewhere are unchanged.
    """
    g = np.ones(x.size)
    e = np.concatenate([[0.0], x])
    for k in range(x.size):
        is_inner = (k % 2 == 0) != central  # edge k starts an interval
        if is_inner:
            w = e[k + 1] - e[k]  # the hole to its left
            g[k] = 1.0 / (w if (k == 0 and not central) else math.sqrt(w))
            if k > 0:
                g[k - 1] = 1.0 / math.sqrt(w)  # the outer edge across the gap
    return g


@dataclass
class RegionLevel:
    """A solved (or trial) level: the region, its block coefficients and the approach."""

    central: bool
    edges: np.ndarray
    coefs: list
    d0: float
    #: the trial's transform matrix on the near grid it was solved on (``phi_grid``,
    #: :attr:`History.grid_id`); None once a later level is stored (a kept level's
    #: transforms are recomputed from its blocks)
    Phi: np.ndarray | None
    blocks: list
    phi_grid: int = -1

    @property
    def region(self) -> Region:
        return make_region(self.edges, self.central)

    @property
    def a(self) -> float:
        return float(self.edges[-1])

    @property
    def b(self) -> float:
        return 0.0 if self.central else float(self.edges[0])

    @property
    def coef(self) -> np.ndarray:
        return np.concatenate(self.coefs)

    @property
    def kind(self) -> str:
        return "disk" if self.central and len(self.blocks) == 1 else "region"

    def block_edges(self):
        return block_edges(self.central, self.edges, edge_slices(self.central, len(self.blocks)))

    def transform_matrix(self, xi) -> np.ndarray:
        """Transforms of every block's basis at ``xi`` (columns in coefficient order)."""
        return np.hstack([bk.transform(e, xi) for bk, e in zip(self.blocks, self.block_edges())])

    def transform(self, xi) -> np.ndarray:
        return sum(
            bk.transform(e, xi) @ c for bk, e, c in zip(self.blocks, self.block_edges(), self.coefs)
        )

    def pressure(self, r) -> np.ndarray:
        r = np.asarray(r, float)
        return sum(
            bk.pressure(e, c, r) for bk, e, c in zip(self.blocks, self.block_edges(), self.coefs)
        )


class RegionSystem:
    """Collocation system of one level on a region of fixed topology (``central``, K)."""

    def __init__(
        self,
        a0: float,
        M: int,
        hist: fs.History,
        thermal: bool,
        central: bool,
        K: int,
        disk: DiskBlock,
        annulus: AnnulusBlock,
    ):
        self.a0, self.h, self.thermal, self.central, self.K = a0, hist, thermal, central, K
        self.blocks = ([disk] if central else [annulus]) + [annulus] * (K - 1)
        self.slices = edge_slices(central, K)
        sizes = [bk.size for bk in self.blocks]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)])
        self.N = int(self.offsets[-1])
        self.solves = 0
        self.far_updates = 0
        self._far_at = None
        self.Tfar = np.zeros((self.N, self.N))
        self.hfar = np.zeros(self.N)
        self.last_matrix = None

    def _edges(self, x):
        return block_edges(self.central, np.asarray(x, float), self.slices)

    def points(self, x) -> np.ndarray:
        return np.concatenate([bk.points(e) for bk, e in zip(self.blocks, self._edges(x))])

    def phi(self, x, xi) -> np.ndarray:
        return np.hstack([bk.transform(e, xi) for bk, e in zip(self.blocks, self._edges(x))])

    def begin_step(self, x, prev) -> None:
        """Far grid for the predicted region and the previous level's far contribution."""
        lone_disk = self.central and self.K == 1
        self.h.set_far(float(x[-1]), prev, None if lone_disk else XI_FAR_ANNULUS)
        self._far_at = None
        self._update_far(np.asarray(x, float))

    def _update_far(self, x) -> None:
        if not (self.thermal and self.h.xf.size):
            return
        if self._far_at is not None and (
            np.max(np.abs(x - self._far_at)) <= FAR_REFRESH * smallest_feature(self.central, x)
        ):
            return
        J = hk.j0_outer(self.points(x), self.h.xf)
        self.Tfar = (J * self.h.wxaf) @ self.phi(x, self.h.xf)
        self.hfar = J @ (self.h.wxbf * self.h.Pf_prev)
        self._far_at = np.array(x, dtype=float)
        self.far_updates += 1

    def elastic(self, x) -> np.ndarray:
        """Boussinesq matrix: every block at every block's collocation points."""
        E = np.zeros((self.N, self.N))
        eds = self._edges(x)
        pts = [bk.points(e) for bk, e in zip(self.blocks, eds)]
        for j, (bk, e) in enumerate(zip(self.blocks, eds)):
            cols = slice(self.offsets[j], self.offsets[j + 1])
            for i in range(self.K):
                rows = slice(self.offsets[i], self.offsets[i + 1])
                E[rows, cols] = bk.elastic_self(e) if i == j else bk.elastic_at(e, pts[i])
        return E

    def solve(self, x, hist_w):
        """Coefficients and ``Delta0`` at edges ``x``; returns (edge coefficients, level)."""
        x = np.asarray(x, dtype=float)
        self._update_far(x)
        r = self.points(x)
        Phi = self.phi(x, self.h.xi)
        J = None
        Tm = self.Tfar
        if self.thermal:
            J = hk.j0_outer(r, self.h.xi)
            Tm = (J * self.h.wxa) @ Phi + self.Tfar
        load = np.concatenate([bk.load_row(e) for bk, e in zip(self.blocks, self._edges(x))])
        u, d0, self.last_matrix = fs.assemble_and_solve(
            self.a0, self.elastic(x), Tm, J, hist_w, r, load, self.hfar
        )
        self.solves += 1
        coefs = [u[self.offsets[k] : self.offsets[k + 1]] for k in range(self.K)]
        f = np.array([v for bk, c in zip(self.blocks, coefs) for v in bk.edge_values(c)])
        return f * hole_scaling(self.central, x), RegionLevel(
            self.central, x.copy(), coefs, d0, Phi, self.blocks, self.h.grid_id
        )


def region_limit(x, dx) -> float:
    """Newton step limiter: each edge moves at most half way to its neighbours (the axis
    for the first edge) and the outer edge by at most 10% of itself, so edges stay ordered."""
    lim = 1.0
    for k in range(x.size):
        left = x[k] - (x[k - 1] if k else 0.0)
        right = x[k + 1] - x[k] if k + 1 < x.size else 0.2 * x[k]
        room = min(left, right)
        if abs(dx[k]) > 0.5 * room:
            lim = min(lim, 0.5 * room / abs(dx[k]))
    return lim


def find_edges(system: RegionSystem, hist_w, x0, jac, a_max: float, tol: float):
    """Edge search on any region: secant for a lone disk, Newton-Broyden otherwise.

    Returns (level, iterations, carry) with ``carry`` the secant slope or the Jacobian to
    start the next step of the same topology.
    """
    x0 = np.asarray(x0, dtype=float)
    if system.central and system.K == 1:
        step = _ScalarStep(system)
        lev, it, slope = fs.find_radius(step, hist_w, float(x0[0]), jac, a_max, tol)
        return lev, it, slope

    def admissible(y):
        return bool(np.all(np.diff(y) > 0) and y[0] > 0 and y[-1] <= a_max)

    if not admissible(x0):
        raise fs.SolverError(f"fast: region guess {tuple(x0)} is not ordered in (0, {a_max:.3g}]")
    return fs.newton_broyden(
        lambda y: system.solve(y, hist_w),
        x0,
        jac,
        name="region",
        coords="edges",
        admissible=admissible,
        region="ordered edges in (0, a_max]",
        fd_step=lambda y: 1e-6 * (min(np.min(np.diff(np.r_[0.0, y])), y[-1]) + 1e-3 * y[-1]),
        limit=region_limit,
        scale=lambda y: y[-1],
        tol=tol,
        max_iter=80,
    )


class _ScalarStep:
    """Adapter: a lone-disk system seen by the secant search (scalar edge coefficient)."""

    def __init__(self, system: RegionSystem):
        self.system = system

    def solve(self, a, hist_w):
        f, lev = self.system.solve(np.array([a]), hist_w)
        return float(f[0]), lev
