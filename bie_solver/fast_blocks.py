"""One interval of a K-interval contact region in the fast scheme: its basis, as a block.

A region ``[0, a1] U [b2, a2] U ...`` is a row of blocks: a :class:`DiskBlock` for an
interval on the axis (Legendre basis of :mod:`bie_solver.fast_disk`, one outer edge) and an
:class:`AnnulusBlock` for every other interval (graded Chebyshev basis of
:mod:`bie_solver.fast_annulus`, an inner and an outer edge).  Each block knows, for its own
edges ``e`` (``(a,)`` or ``(b, a)``):

* its collocation radii and the Boussinesq operator there (``elastic_self``),
* the Boussinesq displacement it causes at radii outside it (``elastic_at``),
* its Hankel transforms, its load row, its edge coefficients and its pressure.

The blocks hold only what does not depend on the edges (basis sizes, nodes, cached
matrices), so one instance per basis size serves every level of a run.
"""

from __future__ import annotations

import math

import numpy as np

from . import fast_annulus as fa
from . import fast_disk as fd


class DiskBlock:
    """Interval ``[0, a]``: ``p = sum c_k P_{2k}(w)/w``, ``w = sqrt(1 - r^2/a^2)``."""

    kind = "disk"
    n_edges = 1

    def __init__(self, M: int):
        self.size = M
        self.w = fd.collocation_w(M)
        self.rho = np.sqrt(1.0 - self.w**2)
        self.E1 = fd.elastic_inside(M, self.w)
        self.p0 = fd.p2k0(M)
        self._gauss = np.polynomial.legendre.leggauss(M + 4)  # of load()

    def points(self, e) -> np.ndarray:
        return e[0] * self.rho

    def elastic_self(self, e) -> np.ndarray:
        return e[0] * self.E1

    def elastic_at(self, e, r) -> np.ndarray:
        """Displacement at ``r > a`` (closed form, :func:`fast_disk.elastic_outside`)."""
        return e[0] * fd.elastic_outside(self.size, np.asarray(r, float) / e[0])

    def transform(self, e, xi) -> np.ndarray:
        a = e[0]
        return a * a * fd.transform(self.size, a * np.asarray(xi, float))

    def load_row(self, e) -> np.ndarray:
        row = np.zeros(self.size)
        row[0] = 2.0 * math.pi * e[0] * e[0]
        return row

    def edge_values(self, c) -> list[float]:
        """The square-root edge coefficient at ``a`` (zero for a smooth edge)."""
        return [fd.edge_coefficient(c)]

    def pressure(self, e, c, r) -> np.ndarray:
        return fd.pressure(c, e[0], r)

    def samples(self, e, c) -> tuple[np.ndarray, np.ndarray]:
        """``(r, p)``, ascending in ``r``, on 200 points uniform in ``w`` (the check grid)."""
        wfine = np.linspace(0.0, 1.0, 201)[1:][::-1]
        return e[0] * np.sqrt(1 - wfine**2), fd.legendre_even(self.size, wfine) @ c / wfine

    def load(self, e, c) -> float:
        """``2 pi int p r dr`` by Gauss-Legendre in ``w`` (independent of the load row)."""
        xg, wg = self._gauss
        wv, ww = (xg + 1) / 2, wg / 2
        r = e[0] * np.sqrt(1 - wv**2)
        return 2 * math.pi * e[0] ** 2 * np.sum(ww * fd.pressure(c, e[0], r) * wv)

    def midpoints(self, e) -> np.ndarray:
        """Radii between the collocation points (where the residual is checked)."""
        wc = self.w
        wm = np.concatenate([(wc[1:] + wc[:-1]) / 2, [wc[0] / 2, (1 + wc[-1]) / 2]])
        return e[0] * np.sqrt(1 - wm**2)

    def elastic_inside_at(self, e, r) -> np.ndarray:
        w = np.sqrt(np.clip(1 - (np.asarray(r, float) / e[0]) ** 2, 0.0, 1.0))
        return e[0] * fd.elastic_inside(self.size, w)


class AnnulusBlock:
    """Interval ``[b, a]``, ``b > 0``: node values ``G`` of ``p s' sqrt(1 - x^2)``."""

    kind = "annulus"
    n_edges = 2

    def __init__(self, Q: int):
        if Q % 2:
            Q += 1  # even Q keeps collocation and quadrature apart
        self.size = Q
        self.xc = fa.colloc_nodes(Q)
        self.ep, self.em = fa.edge_rows(Q)
        # fixed sample abscissae of samples() and their interpolation matrix
        self._ys = np.cos(np.linspace(0, np.pi, 203)[1:-1])
        self._Is = fa.interp_matrix(Q, self._ys)

    @staticmethod
    def _abl(e):
        """``(a, b, ell)`` from the edges ``(b, a)`` or ``(b, a, ell)``."""
        return e[1], e[0], (e[2] if len(e) > 2 else None)

    def points(self, e) -> np.ndarray:
        return fa.Map(*self._abl(e)).s(self.xc)

    def elastic_self(self, e) -> np.ndarray:
        a, b, ell = self._abl(e)
        return fa.elastic_inside(self.size, a, b, self.points(e), ell)

    def elastic_at(self, e, r) -> np.ndarray:
        a, b, ell = self._abl(e)
        return fa.elastic_outside(self.size, a, b, np.asarray(r, float), ell=ell)

    def transform(self, e, xi) -> np.ndarray:
        xi = np.asarray(xi, float)
        xm = float(np.max(xi)) if xi.size else 0.0
        a, b, ell = self._abl(e)
        return fa.transform(self.size, a, b, xi, fa.q_points(xm, a, b, self.size, ell), ell)

    def load_row(self, e) -> np.ndarray:
        return fa.load_row(self.size, *self._abl(e))

    def edge_values(self, G) -> list[float]:
        """Edge coefficients at ``b`` (inner) and ``a`` (outer)."""
        return [float(self.em @ G), float(self.ep @ G)]

    def pressure(self, e, G, r) -> np.ndarray:
        a, b, ell = self._abl(e)
        return fa.pressure(G, a, b, r, ell)

    def samples(self, e, G) -> tuple[np.ndarray, np.ndarray]:
        mp = fa.Map(*self._abl(e))
        y = self._ys
        p = self._Is @ G / (np.sqrt(1 - y**2) * mp.ds(y))
        return mp.s(y)[::-1], p[::-1]

    def load(self, e, G) -> float:
        mp = fa.Map(*self._abl(e))
        Qf = 4 * self.size
        xf, Im = fa.gauss_chebyshev(self.size, Qf)
        Gf = Im @ G
        return 2 * np.pi * (np.pi / Qf) * np.sum(Gf * mp.s(xf))

    def midpoints(self, e) -> np.ndarray:
        i = np.arange(self.size + 1)
        return fa.Map(*self._abl(e)).s(np.cos((i + 0.5) * np.pi / (self.size + 1)))

    def elastic_inside_at(self, e, r) -> np.ndarray:
        a, b, ell = self._abl(e)
        return fa.elastic_inside(self.size, a, b, np.asarray(r, float), ell)
