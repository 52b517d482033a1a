"""What :func:`fem_reference.solve` keeps of every output level: the time series, the
temperature probes, the pressure and field snapshots (interpolated in time), the regions
and the events; and the :class:`~fem_reference.result.Result` made of them.

The snapshots are linear in time between the two output levels that bracket the requested
time, as the solution of a step is: a snapshot costs nothing unless fields are asked for
(one elastic back-substitution each).
"""

from __future__ import annotations

import time

import numpy as np

from . import contact
from .result import Result
from .setup import Setup
from .state import State


class Recorder:
    """Collects the levels of one run.

    Parameters
    ----------
    setup : Setup
    dt : float
        Output step [s] (brackets the snapshot times).
    pressure_times, fields_at : tuple of float
        Snapshot times [s] of the nodal pressures and of the full fields.
    temperature_radii : tuple of float
        Surface radii [m] of the temperature series (distinct).

    Attributes
    ----------
    wall_fields_s : float
        Wall time of the field snapshots [s] (not a cost of the time stepping).
    """

    def __init__(
        self,
        setup: Setup,
        dt: float,
        pressure_times: tuple,
        fields_at: tuple,
        temperature_radii: tuple,
    ) -> None:
        self.setup, self.dt = setup, dt
        self.p_times, self.f_times = set(pressure_times), set(fields_at)
        self.radii = tuple(temperature_radii)
        self.probe = setup.model.surface_probe(self.radii) if self.radii else None
        self.t: list[float] = []
        self.a: list[float] = []
        self.b: list[float] = []
        self.approach: list[float] = []
        self.force: list[float] = []
        self.multiplier_min: list[float] = []
        self.temps: dict[float, list[float]] = {r: [] for r in self.radii}
        self.pressure: dict[float, tuple] = {}
        self.fields: dict[float, dict] = {}
        self.regions: list = []
        self.events: list = []
        self.wall_fields_s = 0.0
        self._prev: State | None = None

    def add(self, state: State, events=()) -> None:
        """Keep one output level and the events that led to it."""
        w = self.setup.weights
        self.t.append(state.t)
        self.a.append(state.a)
        self.b.append(state.b)
        self.regions.append(state.region)
        self.events += events
        self.approach.append(state.delta)
        self.force.append(state.lam.sum())
        self.multiplier_min.append(state.lam[w > 0].min())
        if self.radii:
            for r, v in zip(self.radii, self.probe @ state.T):
                self.temps[r].append(float(v))
        self._snapshots(state)
        self._prev = state

    def _snapshots(self, state: State) -> None:
        wanted = self.p_times | self.f_times
        if self._prev is None:
            for tq in [x for x in wanted if x <= 0.0]:
                self._keep(tq, state.lam, state.T)
            return
        prev, dt = self._prev, self.dt
        t_prev, t_new = (state.step - 1) * dt, state.t
        for tq in [x for x in wanted if t_prev < x <= t_new + 1e-12 * dt]:
            s = (tq - t_prev) / dt
            self._keep(tq, (1 - s) * prev.lam + s * state.lam, (1 - s) * prev.T + s * state.T)

    def _keep(self, tq: float, lam: np.ndarray, T: np.ndarray) -> None:
        su = self.setup
        if tq in self.p_times:
            self.pressure[tq] = (su.r.copy(), contact.nodal_pressure(su.r, lam, su.weights))
        if tq in self.f_times:
            t0 = time.perf_counter()
            f = np.zeros(su.model.disc.n_displacement)
            f[su.uz] = lam
            u = su.model.elastic.solve(f + (su.model.Th @ T if su.heated else 0.0))
            self.fields[tq] = su.model.fields(u, T)
            self.wall_fields_s += time.perf_counter() - t0

    def result(self, stats: dict) -> Result:
        """The :class:`Result` of the levels kept so far."""
        disc = self.setup.model.disc
        res = Result(
            t=np.asarray(self.t),
            a=np.asarray(self.a),
            b=np.asarray(self.b),
            approach=np.asarray(self.approach),
            temperature={r: np.asarray(v) for r, v in self.temps.items()},
            pressure={tq: self.pressure[tq] for tq in sorted(self.pressure)},
            force=np.asarray(self.force),
            multiplier_min=np.asarray(self.multiplier_min),
            stats=stats,
            params=self.setup.prm,
            fields={tq: self.fields[tq] for tq in sorted(self.fields)},
            regions=self.regions,
        )
        if self.fields:
            res.mesh_points = disc.mesh.p.T.copy()
            res.mesh_cells = disc.mesh.t.T.copy()
        return res
