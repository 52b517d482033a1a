"""Independent checks of one level of the fast scheme on any region, and the samples the
event logic reads (pressure inside every interval, gap in every hole and outside).

The checks do not reuse the collocation system: the load is a separate quadrature of the
pressure representation, the pressure is sampled on fine grids, and the gap and the
residual of the contact equation are evaluated at points that are not collocation points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fast_region import RegionLevel, holes

#: gap check points r / a outside the outermost edge
RHO_GAP = 1.0 + np.geomspace(1e-3, 0.5, 14)
#: interior fraction of a hole where a new contact is looked for (the gap ~ s^(3/2) next
#: to an edge is at the noise level of the contact equation)
HOLE_SAMPLES = np.linspace(0.02, 0.98, 25)


@dataclass
class LevelCheck:
    """Checks and samples of one level (dimensionless)."""

    load_error: float  # |2 pi int p r dr - 1|
    min_pressure: float  # over the fine samples of every interval
    min_gap: float  # in the holes and outside
    max_residual: float  # contact equation between the collocation points
    p_samples: list  # per interval: (r, p)
    gap_r: np.ndarray  # radii of the gap samples used for new contacts
    gap: np.ndarray

    def as_tuple(self):
        return self.load_error, self.min_pressure, self.min_gap, self.max_residual


def _hole_points(lev: RegionLevel) -> np.ndarray:
    pts = []
    for lo, hi in holes(lev.central, lev.edges):
        f = HOLE_SAMPLES if lo > 0 else np.concatenate([[0.0], HOLE_SAMPLES])
        pts.append(lo + (hi - lo) * f)
    return np.concatenate(pts) if pts else np.zeros(0)


def elastic_displacement(lev: RegionLevel, r: np.ndarray) -> np.ndarray:
    """Boussinesq displacement of the level's pressure at radii ``r``."""
    out = np.zeros(r.size)
    for bk, e, c in zip(lev.blocks, lev.block_edges(), lev.coefs):
        lo, hi = (0.0, e[0]) if bk.kind == "disk" else (e[0], e[1])
        inside = (r >= lo) & (r <= hi)
        if inside.any():
            out[inside] += bk.elastic_inside_at(e, r[inside]) @ c
        if (~inside).any():
            out[~inside] += bk.elastic_at(e, r[~inside]) @ c
    return out


def check_level(lev: RegionLevel, a0: float, hist, n: int, thermal: bool) -> LevelCheck:
    """Checks of level ``n``; ``hist`` must hold the level's transforms (History.store)."""
    eds = lev.block_edges()
    load = sum(bk.load(e, c) for bk, e, c in zip(lev.blocks, eds, lev.coefs))
    samples = [bk.samples(e, c) for bk, e, c in zip(lev.blocks, eds, lev.coefs)]
    pmin = float(min(np.min(p) for _, p in samples))
    hole_r = _hole_points(lev)
    ro = np.concatenate([hole_r, lev.a * RHO_GAP])
    ri = np.concatenate([bk.midpoints(e) for bk, e in zip(lev.blocks, eds)])
    rr = np.concatenate([ro, ri])
    ue = elastic_displacement(lev, rr)
    ut = hist.displacement(rr, n) if thermal else np.zeros(rr.size)
    u = ue - ut - 3.0 / (8.0 * a0) * (lev.d0 - rr**2 / (2 * a0**2))
    gap, res = u[: ro.size], u[ro.size :]
    # new contacts are looked for in the holes and beyond the first tenth outside
    far = np.concatenate([np.ones(hole_r.size, bool), RHO_GAP > 1.05])
    return LevelCheck(
        abs(load - 1.0),
        pmin,
        float(np.min(gap)),
        float(np.max(np.abs(res))),
        samples,
        ro[far],
        gap[far],
    )
