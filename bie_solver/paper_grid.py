"""The ring grids of the paper scheme and its accepted levels (whole rings of one grid)."""

from __future__ import annotations

import numpy as np

from .constants import C_T
from .elastic import ring_displacement
from .thermal_kernels import disp_ring_matrix, temp_ring_matrix

_T_FACTOR = 2.0 / (3.0 * np.pi**1.5)  # T = _T_FACTOR * sum p d


class RingGrid:
    """One ring grid ``h * [0, 1, ..., N]`` with its cached influence data."""

    def __init__(self, h, n_total, dt, alpha, a0, thermal, hist, t_radii):
        self.h = h
        self.edges = h * np.arange(n_total + 1)
        self.mids = self.edges[:-1] + 0.5 * h
        self.area = np.pi * (self.edges[1:] ** 2 - self.edges[:-1] ** 2)
        M = ring_displacement(self.mids[:, None], self.edges[None, :-1], self.edges[None, 1:])
        if thermal:
            M = M - C_T * disp_ring_matrix(self.mids, self.edges, 0.0, dt)
        self.M = M
        self.profile = -alpha * self.mids**2 / (2.0 * a0 * a0)
        self.temp_now = (
            _T_FACTOR * temp_ring_matrix(t_radii, self.edges, 0.0, dt)
            if (thermal and len(t_radii))
            else None
        )
        # Hankel-rule matrices of this grid: ring transforms and J0 at the midpoints
        self.edge_matrix = hist.edge_matrix(self.edges) if (thermal and hist is not None) else None
        self.field = hist.field_matrix(self.mids) if (thermal and hist is not None) else None


class PaperLevel:
    """One accepted time level: whole rings of one grid.

    Attributes
    ----------
    region : tuple of (float, float)
        Runs of active rings (units ``a_cr``).
    a, b : float
        Outer edge of the outermost and inner edge of the innermost active ring [a_cr].
    d0 : float
        Approach ``Delta / Delta(0)``.

    The ring data ``(grid, p, m)`` (``m`` rings shown by :meth:`snapshot`) may be given as
    a callable: the t = 0 level solves its discrete Hertz problem only when asked.
    """

    def __init__(self, region: tuple, a: float, b: float, d0: float, rings):
        self.region, self.a, self.b, self.d0 = region, a, b, d0
        self._rings = rings

    def rings(self) -> tuple:
        """``(grid, p, m)``: the level's grid, its ring pressures [P/a_cr^2], rings shown."""
        if callable(self._rings):
            self._rings = self._rings()
        return self._rings

    def pressure(self, r) -> np.ndarray:
        """Piecewise-constant pressure [P/a_cr^2] at radii ``r`` [a_cr] (0 beyond the grid)."""
        grid, p, _ = self.rings()
        r = np.asarray(r, dtype=float)
        i = np.searchsorted(grid.edges, r, side="right") - 1
        inside = (i >= 0) & (i < p.size)
        return np.where(inside, p[np.clip(i, 0, p.size - 1)], 0.0)

    def snapshot(self) -> tuple[np.ndarray, np.ndarray]:
        """``(r, p)``: ring midpoints [a_cr] and ring pressures [P/a_cr^2], copies."""
        grid, p, m = self.rings()
        return grid.mids[:m].copy(), p[:m].copy()
