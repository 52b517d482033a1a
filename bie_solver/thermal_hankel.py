"""History sums of the thermal terms in Hankel space
(docs/formulation.md, "Identities the solvers use").

A ring ``[a1, a2]`` of unit pressure has ``xi p^(xi) = a2 J1(xi a2) - a1 J1(xi a1)``.  Heated
during ``u in [u1, u2]`` (time since heating) it contributes at the field radius ``r``

    c = ∫_0^inf J0(xi r) [xi p^(xi)] KD(xi) dxi,
        KD = 16 pi [h(xi sqrt(u2)) - h(xi sqrt(u1))] / xi^2
    T = ∫_0^inf J0(xi r) [xi p^(xi)] KT(xi) dxi,
        KT = (8/3) [erf(xi sqrt(u2)) - erf(xi sqrt(u1))] / xi

with ``h(W) = ∫_0^W w erfc(w) dw = W^2 erfc(W)/2 - W exp(-W^2)/(2 sqrt(pi)) + erf(W)/4``;
``c`` is the displacement coefficient of :mod:`bie_solver.thermal_kernels` and ``T`` is the
temperature (in ``T0``) ``= (2 / (3 pi^(3/2))) d``.  For a past interval (``u1 >= dt``)
both kernels decay like ``exp(-xi^2 u1)``, so a fixed composite Gauss-Legendre rule on
``[0, sqrt(46 / dt)]`` is accurate to about 1e-12; the pressure of each past step is stored
only through ``xi p^`` on that rule, whatever ring grid it lived on.
"""

from __future__ import annotations

import numpy as np
from scipy.special import erf, erfc, j0, j1

__all__ = ["HankelHistory", "h_fun", "xi_rule"]

_SQRT_PI = np.sqrt(np.pi)


def h_fun(w):
    """``h(W) = ∫_0^W w erfc(w) dw`` (series below 0.05 to avoid cancellation)."""
    w = np.asarray(w, dtype=float)
    out = np.empty(w.shape)
    s = w < 0.05
    ws = w[s]
    w2 = ws * ws
    # w erfc(w) = w - (2/sqrt(pi)) (w^2 - w^4/3 + w^6/10 - w^8/42 + ...)
    out[s] = w2 / 2 - (2 / _SQRT_PI) * ws**3 * (1 / 3 - w2 / 15 + w2 * w2 / 70 - w2**3 / 378)
    wl = w[~s]
    out[~s] = wl * wl * erfc(wl) / 2 - wl * np.exp(-wl * wl) / (2 * _SQRT_PI) + erf(wl) / 4
    return out


def xi_rule(dt: float, a_max: float, m: int = 8):
    """Composite Gauss-Legendre nodes/weights on ``[0, sqrt(46/dt)]``.

    Panels are half the oscillation period of ``J0(xi r) J1(xi a)`` for
    ``r, a <= a_max``; the first panel is refined geometrically towards 0, where old
    history concentrates (kernel width ``1/sqrt(t)``).
    """
    xi_max = np.sqrt(46.0 / dt)
    width = np.pi / (2.0 * a_max)
    edges = np.arange(0.0, xi_max + width, width)
    fine = width * 0.5 ** np.arange(1, 8)
    edges = np.unique(np.concatenate([edges, fine]))
    x, w = np.polynomial.legendre.leggauss(m)
    h = np.diff(edges)
    nodes = (edges[:-1, None] + 0.5 * h[:, None] * (x + 1.0)).ravel()
    weights = (0.5 * h[:, None] * w).ravel()
    return nodes, weights


def kernel_disp(xi, u1, u2):
    """``KD(xi) = 16 pi [h(xi sqrt(u2)) - h(xi sqrt(u1))] / xi^2`` (limit 8 pi (u2-u1) at 0)."""
    xi = np.asarray(xi, dtype=float)
    return 16 * np.pi * (h_fun(xi * np.sqrt(u2)) - h_fun(xi * np.sqrt(u1))) / (xi * xi)


def kernel_temp(xi, u1, u2):
    """``KT(xi) = (8/3) [erf(xi sqrt(u2)) - erf(xi sqrt(u1))] / xi`` without cancellation."""
    xi = np.asarray(xi, dtype=float)
    x1, x2 = xi * np.sqrt(u1), xi * np.sqrt(u2)
    diff = np.where(x1 > 0.5, erfc(x1) - erfc(x2), erf(x2) - erf(x1))
    return (8.0 / 3.0) * diff / xi


class HankelHistory:
    """Stores ``xi p^(xi)`` of each completed step and evaluates history sums.

    Steps have the uniform length ``dt``; step ``j`` (1-based) covers ``[t_{j-1}, t_j]``.
    At time ``t_l`` step ``j < l`` was heated during ``u in [(l-j) dt, (l-j+1) dt] - offset``.

    Parameters
    ----------
    dt : float
        Time step (units ``a_cr^2 / k``).
    n_steps : int
        Number of steps that will be stored (kernels are tabulated for all lags).
    a_max : float
        Largest ring radius or field radius that will occur (units ``a_cr``).
    temperature : bool
        Whether temperature kernels are needed.
    offset : float
        Shift of the intervals: step ``j`` heats during
        ``[t_{j-1} + offset, t_j + offset]`` (``dt/2`` for intervals centred on the
        time levels, as in the paper's ``t_jl^± = (l - j ± 1/2) dt``).
    """

    def __init__(
        self, dt: float, n_steps: int, a_max: float, temperature: bool = False, offset: float = 0.0
    ):
        self.dt = float(dt)
        self.a_max = float(a_max)
        self.offset = float(offset)
        # the shortest past interval starts at u = dt - offset: it sets the xi range
        self.xi, self.w = xi_rule(dt - self.offset, a_max)
        lag = np.arange(1, n_steps + 1)[:, None] * dt - self.offset  # u1 for lags 1..n_steps
        self._kd = kernel_disp(self.xi[None, :], lag, lag + dt) * self.w
        self._kt = (kernel_temp(self.xi[None, :], lag, lag + dt) * self.w) if temperature else None
        self._q = np.zeros((n_steps, self.xi.size))
        self.count = 0
        self._q0 = None

    def set_initial(self, edges: np.ndarray, p: np.ndarray, duration: float) -> None:
        """Heat ``p`` (on rings ``edges``) during ``tau in [0, duration]`` before step 1.

        Used by centred time intervals, where the first half step is heated by the
        ``t = 0`` (Hertz) pressure.
        """
        self._q0 = np.asarray(p, dtype=float) @ self.edge_matrix(edges)
        n_steps = self._q.shape[0]
        t_lv = np.arange(1, n_steps + 1)[:, None] * self.dt  # levels t_1 .. t_n
        u1 = np.maximum(t_lv - duration, 0.0)
        self._kd0 = kernel_disp(self.xi[None, :], u1, t_lv) * self.w
        self._kt0 = (
            kernel_temp(self.xi[None, :], u1, t_lv) * self.w if self._kt is not None else None
        )

    def edge_matrix(self, edges: np.ndarray) -> np.ndarray:
        """``E[i] = xi p^`` of unit pressure on ring ``[edges[i], edges[i+1]]`` (cache per grid)."""
        edges = np.asarray(edges, dtype=float)
        if edges.max() > self.a_max * (1 + 1e-12):
            raise ValueError(
                f"ring radius {edges.max()} beyond the Hankel rule's a_max {self.a_max}"
            )
        aj = edges[:, None] * j1(self.xi[None, :] * edges[:, None])
        return np.diff(aj, axis=0)

    def field_matrix(self, r: np.ndarray) -> np.ndarray:
        """``J0(xi r)`` on the rule (cache per set of field radii)."""
        r = np.asarray(r, dtype=float)
        if r.size and r.max() > self.a_max * (1 + 1e-12):
            raise ValueError(f"field radius {r.max()} beyond the Hankel rule's a_max {self.a_max}")
        return j0(np.multiply.outer(r, self.xi))

    def ring_transform(self, edges: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``xi p^(xi)`` of piecewise-constant ``p`` on rings ``[edges[i], edges[i+1]]``."""
        return np.asarray(p, dtype=float) @ self.edge_matrix(edges)

    def push(self, edges: np.ndarray, p: np.ndarray, edge_matrix: np.ndarray | None = None) -> None:
        """Store the pressure of the step just completed (``edge_matrix`` may be cached)."""
        if self.count >= self._q.shape[0]:
            raise ValueError("HankelHistory is full")
        em = self.edge_matrix(edges) if edge_matrix is None else edge_matrix
        self._q[self.count] = np.asarray(p, dtype=float) @ em
        self.count += 1

    def _spectrum(self, kern: np.ndarray, kern0: np.ndarray | None) -> np.ndarray:
        l = self.count  # noqa: E741 - the paper's level index; history for the next time level t_{l+1}: lags 1..l
        out = np.zeros(self.xi.size)
        if l:
            out += np.einsum("jx,jx->x", self._q[:l], kern[l - 1 :: -1][:l])
        if self._q0 is not None:
            out += self._q0 * kern0[l]
        return out

    def displacement(self, r: np.ndarray, field: np.ndarray | None = None) -> np.ndarray:
        """``sum_j sum_i p_ij c_ij(r)`` over the stored steps at the next time level."""
        f = self.field_matrix(r) if field is None else field
        return f @ self._spectrum(self._kd, getattr(self, "_kd0", None))

    def temperature(self, r: np.ndarray, field: np.ndarray | None = None) -> np.ndarray:
        """History part of ``T(r) / T0`` at the next time level."""
        if self._kt is None:
            raise ValueError("HankelHistory built without temperature kernels")
        f = self.field_matrix(r) if field is None else field
        return f @ self._spectrum(self._kt, getattr(self, "_kt0", None))
