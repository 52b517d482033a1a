"""Contact with the rigid flat: primal-dual active set on the candidate nodes, and the
contact region (one interval per run of active nodes, edges placed inside the elements).

Per step the contact unknowns are the nodal forces ``lambda_j`` [N] and the approach
``Delta`` [m].  The surface displacement of the candidate nodes is affine in the forces,
``u_z = u_hist + S lambda`` (``S`` holds the direct elastic and the same-step thermal
response), so the gap is ``g = o - Delta + S lambda`` with ``o = r^2/(2R) + u_hist``.
Conditions: ``g >= 0``, ``lambda >= 0``, ``lambda g = 0``, ``sum lambda = P``.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from .errors import SolverError
from .regions import Region, active_runs, normalise
from .saddle import SaddleFactors, condition, condition_estimate

__all__ = [
    "SaddleFactors",
    "active_set",
    "condition",
    "condition_estimate",
    "edges",
    "nodal_pressure",
    "region",
]


def _solve_fixed(
    S: np.ndarray, o: np.ndarray, P: float, act: np.ndarray, factors: SaddleFactors, key
):
    return factors.system(key, S, act).solve(o, P)


def _violations(S, lam, gap, act):
    """Size of the violation of every node's condition, in force units [N]:
    ``-lambda_j`` at active nodes, ``-g_j / S_jj`` at inactive ones (0 where satisfied)."""
    d = np.abs(np.diag(S))
    d = np.where(d > 0, d, 1.0)
    v = np.where(act, -lam, -gap / d)
    return np.maximum(v, 0.0)


def _one_node_change(S, lam, gap, act, new) -> np.ndarray:
    """The fallback's next active set: ``act`` with only its most violated switching node
    (of those the full update ``new`` would switch) changed; ``new`` if that empties it."""
    v = _violations(S, lam, gap, act)
    v[new == act] = 0.0
    j = int(np.argmax(v)) if v.max() > 0 else int(np.nonzero(new != act)[0][0])
    cand = act.copy()
    cand[j] = not cand[j]
    return cand if cand.any() else new


def active_set(
    S: np.ndarray,
    o: np.ndarray,
    P: float,
    start: np.ndarray,
    step: int,
    r: np.ndarray,
    max_iter: int = 50,
    factors: SaddleFactors | None = None,
    key=None,
):
    """Primal-dual active-set solution of the contact problem of one step.

    The full primal-dual update (every violated node switches) converges in a few
    iterations on the contact problems met here, but it can cycle on an SPD problem.  On a
    repeated active set the iteration falls back to changing one node at a time, the most
    violated (force units: ``-lambda_j`` active, ``-g_j / S_jj`` inactive), as the BIE does;
    only if that repeats a set too does it raise.  The fallback applies the conditions
    strictly at every node, the axis node included (the full update lets it follow its
    neighbour, see below), so it can reach any active set.

    Parameters
    ----------
    S : (n, n) array
        Response of the candidate u_z [m] to unit nodal forces [N].
    o : (n,) array
        Gap at zero force and zero approach [m].
    P : float
        Total force [N].
    start : (n,) bool array
        Initial active set (the previous step's).
    step : int
        Step index, for error messages.
    r : (n,) array
        Candidate radii [m], for error messages.
    max_iter : int
        Bound of the iterations (both phases together).
    factors : SaddleFactors, optional
        Factors kept between calls (a new one per call if None).
    key : hashable
        Names ``S`` in ``factors`` (the step coefficient).

    Returns
    -------
    lam, delta, active, gap, iterations

    Raises
    ------
    SolverError
        The one-node-at-a-time fallback cycles too (names step and nodes), or no
        convergence within ``max_iter``.
    """
    if factors is None:
        factors = SaddleFactors()
    act = start.copy()
    if not act.any():
        act[np.argmin(o)] = True
    seen = [act.copy()]
    single = False
    for it in range(1, max_iter + 1):
        lam, delta = _solve_fixed(S, o, P, act, factors, key)
        gap = o - delta + S @ lam
        gap[act] = 0.0
        new = np.where(act, lam > 0.0, gap < 0.0)
        if r[0] == 0.0 and r.size > 1 and not single:
            # the axis node carries no force under a uniform pressure (w_0 = 0 with the
            # 2 pi r weight): its multiplier has the sign of the pressure curvature, not of
            # the contact, so it follows its neighbour
            new[0] = new[1]
        if not new.any():
            new[np.argmin(o - delta + S @ lam)] = True
        if np.array_equal(new, act):
            return lam, delta, act, gap, it
        if single:
            new = _one_node_change(S, lam, gap, act, new)
        for prev in seen:
            if np.array_equal(prev, new):
                if not single:
                    single = True  # retry from here, one node at a time
                    seen = [act.copy()]
                    break
                flip = np.nonzero(prev != act)[0]
                raise SolverError(
                    f"active set chatters at step {step}: nodes {flip.tolist()} "
                    f"(r = {', '.join(f'{x:.4g}' for x in r[flip])} m) switch back and forth"
                )
        else:
            seen.append(new.copy())
            act = new
    flip = np.nonzero(seen[-1] != seen[-2])[0] if len(seen) > 1 else np.nonzero(act)[0][:0]
    raise SolverError(
        f"active set did not settle in {max_iter} iterations at step {step}; "
        f"last changing nodes {flip.tolist()}"
    )


def _edge_between(r_in: float, r_out: float, p_in: float, g_out: float, stiffness: float) -> float:
    """Edge position between an active node (pressure p_in) and an inactive one (gap g_out).

    Near a smooth contact edge the local (plane) solution is ``p = A sqrt(s)`` inside and
    ``g = (4 A / (3 E*)) s^(3/2)`` outside (s = distance to the edge): the surface slope
    outside is the Hilbert transform of the pressure, ``2 A sqrt(s) / E*``.  The two nodal
    values fix both ``A`` and the edge, and the edge always falls between the two nodes.
    """
    if p_in <= 0.0:
        return r_in
    if g_out <= 0.0:
        return r_out
    ratio = g_out * 0.75 * stiffness / p_in

    def f(a):
        return (r_out - a) ** 1.5 - ratio * np.sqrt(a - r_in)

    return brentq(f, r_in, r_out, xtol=1e-14 * max(abs(r_in), abs(r_out)))


#: the gap estimate of an edge fits ``g^(2/3)`` at ``GAP_FIT_NODES`` inactive nodes beyond
#: the ``GAP_FIT_SKIP`` nearest ones (docs/fem-mesh.md, "The edge estimate")
GAP_FIT_NODES = 4
GAP_FIT_SKIP = 2
#: how far (in node intervals) the gap estimate may move the edge from the interval between
#: the last active and the first inactive node
GAP_FIT_REACH = 1
#: the gap fit is used only while its farthest node lies within this fraction of the
#: contact interval's width from the edge: further out the gap is no longer the edge's
#: s^(3/2) series (tensor level 0, a0 = 5 settled at a ~ a_cr with fit nodes 0.3-0.6 a_cr
#: out: settled-radius error 4.2% with the fit, 3.0% without)
GAP_FIT_SPAN = 0.2


def _edge_from_gaps(r: np.ndarray, gap: np.ndarray, r_act: float, first: float) -> float | None:
    """Edge from the gaps of inactive nodes ``r`` beyond it (increasing distance), or None.

    Outside a smooth contact edge ``g = c s^(3/2) (1 + b s + ...)``, so ``g^(2/3)`` is
    smooth and vanishes linearly at the edge: a quadratic fitted to it by least squares has
    its root there.  The nodes nearest the edge are skipped (``GAP_FIT_SKIP``): the nodal
    active set perturbs them by a fraction of a node spacing, where the gaps further out
    follow the continuous solution (measured on Hertz and on a0 = 5, docs/fem-mesh.md).
    ``r_act`` and ``first`` are the last active and the first inactive radius [m]; the
    root must lie within ``GAP_FIT_REACH`` node intervals of that interval.
    """
    y = np.asarray(gap, float) ** (2.0 / 3.0)
    if r.size < 3 or np.any(gap <= 0.0) or np.any(np.diff(y) <= 0.0):
        return None  # not an opening gap (e.g. a flat stretch between two contacts)
    h = abs(first - r_act)
    c = np.polyfit((r - first) / h, y, 2)
    roots = np.roots(c)
    roots = roots[np.abs(roots.imag) < 1e-9].real
    # the fit must open away from the edge: positive slope at the root
    roots = roots[np.polyval(np.polyder(c), roots) > 0.0] * h + first
    lo, hi = sorted((r_act, first))
    ok = roots[(roots >= lo - GAP_FIT_REACH * h) & (roots <= hi + GAP_FIT_REACH * h)]
    if ok.size == 0:
        return None
    return float(ok[np.argmin(np.abs(ok - 0.5 * (lo + hi)))])


def _outer_edge(r, p, gap, active, j, stiffness, width) -> float:
    """Edge after active node j (next node inactive): the gap fit, else the local fit;
    ``width`` [m] is the contact interval's (``GAP_FIT_SPAN``)."""
    k0 = j + 1 + GAP_FIT_SKIP
    k1 = k0 + GAP_FIT_NODES
    near = k1 <= r.size and r[k1 - 1] - r[j] <= GAP_FIT_SPAN * width
    if near and not active[j + 1 : k1].any():
        est = _edge_from_gaps(r[k0:k1], gap[k0:k1], r[j], r[j + 1])
        if est is not None:
            return est
    return _edge_between(r[j], r[j + 1], p[j], gap[j + 1], stiffness)


def _inner_edge(r, p, gap, active, i, stiffness, width) -> float:
    """Edge before active node i > 0 (node i - 1 inactive): mirror of :func:`_outer_edge`."""
    k1 = i - 1 - GAP_FIT_SKIP
    k0 = k1 - GAP_FIT_NODES
    near = k0 >= 0 and r[i] - r[k0 + 1] <= GAP_FIT_SPAN * width
    if near and not active[k0 + 1 : i].any():
        sel = slice(k1, k0, -1)
        est = _edge_from_gaps(-r[sel], gap[sel], -r[i], -r[i - 1])
        if est is not None:
            return -est
    return -_edge_between(-r[i], -r[i - 1], p[i], gap[i - 1], stiffness)


def nodal_pressure(r: np.ndarray, lam: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """p_j = lambda_j / w_j [Pa]; on the axis (w_0 = 0) the even quadratic through the next
    two nodes, p(0) = (4 p_1 - p_2) / 3 for uniform spacing (general spacing below)."""
    p = np.zeros_like(lam)
    ok = weights > 0
    p[ok] = lam[ok] / weights[ok]
    if r[0] == 0.0 and r.size > 2:
        r1, r2 = r[1] ** 2, r[2] ** 2
        p[0] = (p[1] * r2 - p[2] * r1) / (r2 - r1)
    return p


def region(
    r: np.ndarray,
    lam: np.ndarray,
    gap: np.ndarray,
    weights: np.ndarray,
    active: np.ndarray,
    stiffness: float,
) -> Region:
    """Contact region: one interval per run of consecutive active nodes [m].

    Each edge is the sub-element estimate of :func:`_edge_between` between the last active
    and the first inactive node of the run (mirrored for an inner edge); a run that starts
    at the axis node has ``r_in = 0.0``.  A run of a single active node is a real, narrow
    interval: its two edges fall in the two neighbouring elements, both fitted with that
    node's pressure.  Touching intervals are joined and a lone zero-width interval of the
    axis node dropped (``regions.normalise``).

    Parameters
    ----------
    r, lam, gap, weights, active : arrays over the candidate nodes
        Radii [m], nodal forces [N], gaps [m], unit-pressure weights [m^2], active flags.
    stiffness : float
        Plane-strain modulus E* = 2 mu / (1 - nu) [Pa] of the local edge solution.

    Returns
    -------
    tuple of (float, float)
        Sorted disjoint intervals ``(r_in, r_out)`` [m].

    Raises
    ------
    SolverError
        The contact reached the last candidate node (its edge cannot be placed).
    """
    p = nodal_pressure(r, lam, weights)
    out = []
    for i, j in active_runs(active):
        if j + 1 >= r.size:
            raise SolverError(f"contact reached the last candidate node (r = {r[j]:.4g} m)")
        width = r[j] - r[i] if i > 0 else r[j]
        r_out = _outer_edge(r, p, gap, active, j, stiffness, width)
        r_in = 0.0 if i == 0 else _inner_edge(r, p, gap, active, i, stiffness, width)
        out.append((r_in, r_out))
    return normalise(out)


def edges(
    r: np.ndarray,
    lam: np.ndarray,
    gap: np.ndarray,
    weights: np.ndarray,
    active: np.ndarray,
    stiffness: float,
) -> tuple[float, float]:
    """Outer radius a and inner radius b (0 unless the centre has separated) [m]: the
    outermost edge and the innermost edge of :func:`region` (same arguments)."""
    reg = region(r, lam, gap, weights, active, stiffness)
    return reg[-1][1], reg[0][0]
