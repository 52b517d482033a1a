"""The fast scheme's near xi grid follows the shrinking contact region
(``bie_solver.fast_history``): fewer nodes, the same thermal displacement."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special as sp

import bie_solver
from bie_solver import fast_history as fh
from bie_solver import hankel as hk


class _UniformDisk:
    """A level carrying the uniform pressure ``1 / (pi a^2)`` on a disk of radius ``a``,
    transform ``J1(a xi) / (pi a xi)`` (``2 pi int p J0(xi r) r dr`` normalised by 2 pi)."""

    def __init__(self, a: float):
        self.a, self.Phi, self.coef = a, None, np.ones(1)

    def transform(self, xi):
        x = self.a * np.asarray(xi, float)
        safe = np.where(x > 0, x, 1.0)
        return np.where(x > 0, sp.j1(safe) / (math.pi * self.a * safe), 0.5 / math.pi * self.a)

    def transform_matrix(self, xi):
        return self.transform(xi)[:, None]


def _march(adapt: bool, radii, panel: float | None = None):
    """March ``History`` over disks of the given radii; returns it, the node counts and
    the displacement at ``r <= 1.5 a`` of every level (read at its own step, as the
    scheme reads it)."""
    dt, a0 = 0.05, float(radii[0])
    xi_near = 6.5 / math.sqrt(dt)
    panel = 12.0 / (2.5 * a0) if panel is None else panel
    hist = fh.History(a0, dt, len(radii) - 1, xi_near, 60.0, panel, False, adapt=adapt)
    hist.store(0, _UniformDisk(a0))
    sizes, disp = [hist.xi.size], [None]
    for n in range(1, len(radii)):
        hist.adapt(n, radii[n - 1])
        hist.store(n, _UniformDisk(radii[n]))
        sizes.append(hist.xi.size)
        disp.append(hist.displacement(np.linspace(0.0, 1.5 * radii[n], 31), n))
    return hist, sizes, disp


def test_near_grid_starts_as_the_uniform_grid():
    hist = fh.History(10.0, 0.05, 5, 29.0, 60.0, 0.48, False)
    xi, wq = hk.xi_grid(29.0, 0.48)
    assert np.array_equal(hist.xi, xi) and np.array_equal(hist.wq, wq)
    assert len(hist.parts) == fh.N_SPLITS + 1
    # the parts' upper ends halve from xi_near down (at panel edges)
    his = [p.hi for p in hist.parts]
    assert his[-1] == pytest.approx(29.0) and all(h2 > h1 for h1, h2 in zip(his, his[1:]))


def test_near_grid_coarsens_as_the_region_shrinks_and_refines_when_it_grows():
    """A disk shrinking from 10 to 2 and growing back to 6: the adaptive grid's parts
    coarsen (never below the uniform panel) and refine again, and the displacement and
    the history weights stay those of the uniform grid to its quadrature error."""
    radii = np.concatenate([np.linspace(10.0, 2.0, 41), np.linspace(2.0, 6.0, 21)[1:]])
    uni, _, d_uni = _march(False, radii)
    ada, sizes, d_ada = _march(True, radii)
    _, _, d_ref = _march(False, radii, panel=0.06)  # 8x finer: the converged quadrature
    assert ada.regrids > 0 and uni.regrids == 0
    assert min(sizes) < 0.5 * uni.xi.size  # coarsened while the disk was small
    assert sizes[-1] > min(sizes)  # refined again when it grew
    assert all(p.panel >= ada.uniform_panel * (1 - 1e-12) for p in ada.parts)
    for n in range(1, len(radii)):
        scale = np.max(np.abs(d_ref[n]))
        err_uni = np.max(np.abs(d_uni[n] - d_ref[n])) / scale
        err_ada = np.max(np.abs(d_ada[n] - d_ref[n])) / scale
        # the uniform grid's own quadrature error (1e-10 at the first, largest disks)
        # bounds the adaptive grid's, which re-grids for every level it sums
        assert err_ada <= max(2.0 * err_uni, 1e-13), (n, err_ada, err_uni)


def test_fixed_panel_keeps_the_uniform_grid_and_runs_regrid_by_default():
    """An explicit ``xi_panel`` is the uniform grid of that panel (no re-grid); with the
    default panel a shrinking a0 = 10 run re-grids and agrees with the uniform run."""
    fixed = bie_solver.solve(10.0, 6.0, xi_panel=12.0 / 25.0)
    free = bie_solver.solve(10.0, 6.0)
    assert fixed.stats["xi_regrids"] == 0
    assert free.stats["xi_regrids"] > 0
    assert free.stats["xi_nodes_last"] < free.stats["xi_nodes"]
    # a(t) to 1e-6 a_cr; b(t) of the newborn hole (its edge grows like sqrt(t - t_open)
    # and amplifies any change) to 1e-5 a_cr, the b tolerance being 1e-2
    assert np.max(np.abs(free.a - fixed.a)) < 1e-6
    assert np.max(np.abs(free.b - fixed.b)) < 1e-5
    assert [k for _, k, _ in free.stats["events"]] == [k for _, k, _ in fixed.stats["events"]]
    for (t1, _, _), (t2, _, _) in zip(free.stats["events"], fixed.stats["events"]):
        assert abs(t1 - t2) < 1e-5


def test_store_recomputes_a_transform_made_on_an_earlier_grid():
    """A level whose ``Phi`` was computed before a re-grid must not be stored with it:
    ``store`` recomputes the transform on the grid of the moment (``History.grid_id``)."""
    radii = np.linspace(10.0, 2.0, 21)
    hist, _, _ = _march(True, radii)
    stale = _UniformDisk(2.0)
    stale.Phi, stale.phi_grid = stale.transform_matrix(hist.xi), hist.grid_id
    regrids = hist.regrids
    n = len(radii) - 1  # level n is stored again, after a re-grid for a smaller region
    hist.adapt(n, 0.5)  # the upper parts coarsen
    assert hist.regrids > regrids and stale.phi_grid != hist.grid_id
    hist.store(n, stale)
    assert np.array_equal(hist._row(n), stale.transform(hist.xi))
    assert stale.phi_grid == hist.grid_id and stale.Phi.shape[0] == hist.xi.size
