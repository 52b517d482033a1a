"""Surface-graded mesh: fine along the contact band, growing geometrically away from it.

The truncated half-space ``0 <= r <= r_out``, ``0 <= z <= z_out`` is tiled by square root
cells, split into right isosceles triangles and refined by scikit-fem's conforming
red-green-blue refinement (``MeshTri.refined(marked)``, longest-edge closure) until every
triangle is no larger than ``t + grading * d``, where ``d`` is its distance to the contact
band ``{z = 0, 0 <= r <= band}`` and ``t`` the size on the band, and, in the heated zone
within ``HEATED_ZONE l_T`` of the band (``l_T = sqrt(k t_end)``), no larger than a cap that
halves with the level (:func:`heated_cap`).  Longest-edge bisection of
right isosceles triangles only ever produces right isosceles triangles (two similarity
classes), so the angles stay bounded at every level.  Each triangle is then split into three
quadrilaterals (centroid to edge midpoints), so the biquadratic element, the quad VTK
cells and everything downstream of the tensor mesh are unchanged.

Resolution therefore follows the surface: the number of elements grows like (band points)
x log(depth / band spacing), not like its square as on a tensor-product mesh whose fine
columns run to the far boundary (docs/fem-mesh.md).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee
from skfem import MeshQuad, MeshTri

#: root cells per shorter side of the domain (at least): the far boundaries are rounded up
#: to whole root cells, i.e. by less than ``1 / ROOT_CELLS`` of the shorter side
ROOT_CELLS = 4
#: refinement passes allowed (each halves the marked triangles; 2**60 covers any ratio)
MAX_PASSES = 60
#: default growth of the element size with the distance to the band (see docs/fem-mesh.md)
GRADING = 1.0
#: default depth over radial element size (see docs/fem-mesh.md)
ASPECT = 1.0
#: heated-zone cap: element size <= l_T / (HEATED_CELLS 2**level) within HEATED_ZONE l_T of
#: the band, l_T = sqrt(k t_end) the diffusion length of the run.  Without it the zone beyond
#: the band keeps its elements at every level (grading 1: as large as their distance from the
#: band) and the level refines only the band: the Kummer bulge error stalled at 2.2e-4 from
#: level 1 on.  The temperature beyond the band falls like erfc(d / (2 l_T)), to 16% of its
#: band value at d = 2 l_T (erfc(1)): the zone holds the heat that drives the distortion.
#: Measured bulge errors at levels 0-2 (tests/test_fem_subproblems.py): this cap 9.6e-5,
#: 5.8e-5, 2.5e-5; two elements per l_T 2.5e-4, 7.0e-5, 5.8e-5 and a zone of one l_T
#: 2.5e-4, 7.4e-5, 7.0e-5 (both stall from level 1 to 2); a cap growing to 5x across the zone
#: 2.6e-4, 2.2e-4, 7.4e-5 (stalls from 0 to 1).  Growing to 3x converges (2.5e-4, 7.0e-5,
#: 2.5e-5) with 37% fewer a0 = 5 unknowns at level 2, but its a0 = 20 level-0 centre opening
#: is 0.156 from level 1's (the uniform cap: 0.107 at the then dt, docs/fem-mesh.md)
HEATED_CELLS = 4.0
HEATED_ZONE = 2.0


def root_cell(size: float, r_out: float, z_out: float) -> float:
    """Side of the square root cells [m]: ``size * 2**K``, the largest not above
    ``min(r_out, z_out) / ROOT_CELLS`` (at least ``size``).

    Halving ``size`` (one level) keeps the root cell, so every level refines the same
    root tiling and the far boundaries do not move with the level.
    """
    k = max(0, math.floor(math.log2(min(r_out, z_out) / ROOT_CELLS / size) + 1e-9))
    return size * 2.0**k


def _band_distance(x: np.ndarray, band: float) -> np.ndarray:
    """Distance of points (2, n) to the segment ``z = 0, 0 <= r <= band`` [m]."""
    dr = np.maximum(x[0] - band, 0.0)
    return np.hypot(dr, x[1])


def heated_cap(heated_length: float, level: int) -> float:
    """Largest quadrilateral size in the heated zone [m]: ``l_T / (HEATED_CELLS 2**level)``
    (``inf`` without a diffusion length, ``l_T = 0``: an isothermal or t = 0 problem)."""
    if heated_length <= 0:
        return math.inf
    return heated_length / (HEATED_CELLS * 2.0**level)


def _target(d: np.ndarray, size: float, grading: float, cap: float, zone: float) -> np.ndarray:
    """Target size at distance ``d`` from the band [m]: ``size + grading d``, at most ``cap``
    within ``zone`` of the band and growing again at the same rate beyond it (so the target
    stays continuous and the refinement closure only ever grades by factors of two)."""
    target = size + grading * d
    if math.isfinite(cap):
        capped = max(cap, size) + grading * np.maximum(d - zone, 0.0)
        target = np.minimum(target, capped)
    return target


def _marked(
    m: MeshTri, size: float, band: float, grading: float, cap: float = math.inf, zone: float = 0.0
) -> np.ndarray:
    """Triangles larger than the local target (:func:`_target`; ``d``: the smallest
    distance of the triangle's vertices to the band; a triangle that touches the band has a
    vertex on it, since the band lies on the boundary).

    The size of a right isosceles triangle is its axis-aligned edge (legs or hypotenuse),
    ``diameter / sqrt(2)`` for the one class and ``diameter`` for the other; comparing the
    diameter with ``sqrt(2)`` times the target refines the band to exactly ``size``.
    """
    p = m.p[:, m.t]  # (2, 3, nt)
    edges = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 1], p[:, 0] - p[:, 2]], axis=1)
    diam = np.sqrt((edges**2).sum(axis=0)).max(axis=0)
    d = _band_distance(p.reshape(2, -1), band).reshape(3, -1).min(axis=0)
    target = _target(d, size, grading, cap, zone)
    return np.nonzero(diam > math.sqrt(2.0) * target * (1 + 1e-9))[0]


def graded_triangles(
    size: float,
    band: float,
    r_out: float,
    z_out: float,
    grading: float,
    aspect: float = 1.0,
    cap: float = math.inf,
    zone: float = 0.0,
) -> MeshTri:
    """Right isosceles triangles of size ``size`` on the band, ``size + grading d`` beyond.

    Parameters
    ----------
    size : float
        Leg (axis-aligned edge) of the triangles on the band [m].
    band : float
        Radial extent of the uniformly fine part of ``z = 0`` [m].
    r_out, z_out : float
        Requested far boundaries [m]; rounded up to whole root cells (:func:`root_cell`).
    grading : float
        Growth of the target size with the distance to the band (dimensionless, > 0).
    aspect : float
        Depth over radial size of every element: the triangulation is built on
        ``[0, r_out] x [0, z_out / aspect]`` and stretched in z.
    cap, zone : float
        Largest triangle leg within ``zone`` of the band [m] (``inf``: no cap), in the
        unstretched coordinates.
    """
    zs = z_out / aspect
    b = root_cell(size, r_out, zs)
    nr, nz = math.ceil(r_out / b - 1e-9), math.ceil(zs / b - 1e-9)
    m = MeshTri.init_tensor(b * np.arange(nr + 1.0), b * np.arange(nz + 1.0))
    for _ in range(MAX_PASSES):
        marked = _marked(m, size, band, grading, cap, zone)
        if marked.size == 0:
            return MeshTri(np.vstack([m.p[0], aspect * m.p[1]]), m.t)
        m = m.refined(marked)
    raise RuntimeError(f"graded_triangles: no convergence in {MAX_PASSES} passes")


def split_to_quads(m: MeshTri) -> MeshQuad:
    """Three quadrilaterals per triangle (vertex, edge midpoint, centroid, edge midpoint).

    The quads are counter-clockwise; the mesh stays conforming (every edge midpoint is shared
    by the two triangles of the edge).
    """
    p, t = m.p, m.t
    nv, ne, nt = p.shape[1], m.facets.shape[1], t.shape[1]
    mid = 0.5 * (p[:, m.facets[0]] + p[:, m.facets[1]])
    cen = p[:, t].mean(axis=1)
    # t2f[i] is the edge of vertices (i, i+1 mod 3) in scikit-fem's MeshTri
    e = m.t2f + nv
    cc = nv + ne + np.arange(nt)
    quads = np.hstack(
        [
            np.vstack([t[0], e[0], cc, e[2]]),
            np.vstack([t[1], e[1], cc, e[0]]),
            np.vstack([t[2], e[2], cc, e[1]]),
        ]
    )
    # a clockwise triangle gives clockwise quads: reverse their vertex order
    a, c = p[:, t[1]] - p[:, t[0]], p[:, t[2]] - p[:, t[0]]
    cw = np.tile(a[0] * c[1] - a[1] * c[0] < 0, 3)
    quads[:, cw] = quads[::-1][:, cw]
    return MeshQuad(np.hstack([p, mid, cen]), quads)


def surface_quads(
    size: float,
    band: float,
    r_out: float,
    z_out: float,
    grading: float = GRADING,
    aspect: float = 1.0,
    cap: float = math.inf,
    zone: float = 0.0,
) -> MeshQuad:
    """Quadrilaterals of radial size ``size`` on the band (:func:`graded_triangles` at twice
    the size, :func:`split_to_quads`), at most ``cap`` [m] within ``zone`` [m] of the band;
    other arguments as for :func:`graded_triangles`."""
    # each triangle becomes quadrilaterals of half its leg: triangle sizes are twice the quads'
    tri = graded_triangles(2.0 * size, band, r_out, z_out, grading, aspect, 2.0 * cap, zone)
    return renumbered(split_to_quads(tri))


def renumbered(m: MeshQuad) -> MeshQuad:
    """The mesh with vertices in reverse Cuthill-McKee order and elements sorted by their
    first vertex.

    The refinement appends vertices and elements in creation order, which scatters
    neighbours across the dof numbering; SuperLU (the sparse solver before CHOLMOD, which
    orders the matrix itself), given that order, factorised the same fill about 20 times
    slower (measured at 22k dofs: 12 s against 0.6 s), so the mesh is handed on in an order
    with locality, which the assembly and the dense products over the dofs also read
    (scikit-fem numbers vertex, edge and interior dofs after the vertices, edges and
    elements).
    """
    n = m.p.shape[1]
    rows = np.repeat(m.t, 4, axis=0).ravel()
    cols = np.tile(m.t, (4, 1)).ravel()
    graph = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
    order = reverse_cuthill_mckee(graph, symmetric_mode=True)
    new = np.empty(n, dtype=np.int64)
    new[order] = np.arange(n)
    t = new[m.t]
    t = t[:, np.argsort(t.min(axis=0), kind="stable")]
    return MeshQuad(np.ascontiguousarray(m.p[:, order]), np.ascontiguousarray(t))
