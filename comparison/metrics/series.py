"""One solver's dimensionless solution (:class:`Series`), with its regions and events
checked or derived.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from comparison.io import jsonable

from .constants import Event, Region
from .regions import _event, check_region, region_events, regions_from_radii


@dataclass
class Series:
    """One solver's dimensionless solution (the neutral form metrics and reports use).

    ``t`` in k t/a_cr^2; ``a``, ``b`` and the edges of ``regions`` in a_cr; ``events`` as
    ``(t, kind, r)`` with ``kind`` in :data:`EVENT_KINDS`. Without ``regions`` they are
    derived from ``a`` and ``b`` (see the module notes); without ``events`` they come from
    ``stats["events"]``, else from the regions. ``provenance`` says which, per field.
    """

    label: str
    t: np.ndarray
    a: np.ndarray
    b: np.ndarray | None = None
    delta0: np.ndarray | None = None
    temperature: dict[float, np.ndarray] = field(default_factory=dict)
    pressure: dict[float, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    regions: list[Region] | None = None
    events: list[Event] | None = None
    provenance: dict[str, str] = field(default_factory=dict)

    def __post_init__(self):
        self._init_regions()
        self._init_events()

    def _init_regions(self) -> None:
        """The solver's regions, checked; without them the documented fallback."""
        if self.regions is None:
            self.regions, how = regions_from_radii(self.a, self.b, self.stats.get("separated_ring"))
            self.provenance.setdefault("regions", how)
        else:
            self.regions = [
                check_region(reg, f"{self.label}: regions[{i}]")
                for i, reg in enumerate(self.regions)
            ]
            self.provenance.setdefault("regions", "solver")
        if len(self.regions) != len(self.t):
            raise ValueError(
                f"{self.label}: {len(self.regions)} regions for {len(self.t)} "
                "time levels (one region per level expected)"
            )

    def _init_events(self) -> None:
        """Events given, else ``stats["events"]``, else read off the regions."""
        if self.events is None and self.stats.get("events") is not None:
            self.events = self.stats["events"]
        if self.events is None:
            self.events = region_events(self.t, self.regions)
            self.provenance.setdefault("events", "derived from the regions")
        else:
            self.events = [
                _event(e, f"{self.label}: events[{i}]") for i, e in enumerate(self.events)
            ]
            self.provenance.setdefault("events", "solver")

    @classmethod
    def from_result(cls, label: str, res) -> Series:
        """From a bie_solver Result, a dimensionless FE result, or a dict of the same keys."""
        get = (
            (lambda k, d=None: res.get(k, d))
            if isinstance(res, dict)
            else (lambda k, d=None: getattr(res, k, d))
        )

        def arr(x):
            return None if x is None else np.asarray(x, dtype=float)

        pressure = {}
        for tp, rp in (get("pressure") or {}).items():
            r, p = (rp["r"], rp["p"]) if isinstance(rp, dict) else rp
            pressure[float(tp)] = (arr(r), arr(p))
        return cls(
            label=label,
            t=arr(get("t")),
            a=arr(get("a")),
            b=arr(get("b")),
            delta0=arr(get("delta0")),
            temperature={float(r): arr(v) for r, v in (get("temperature") or {}).items()},
            pressure=pressure,
            stats=dict(get("stats") or {}),
            regions=get("regions"),
            events=get("events"),
            provenance=dict(get("provenance") or {}),
        )

    def to_json(self) -> dict[str, Any]:
        """Plain lists; keys of the dicts as repr strings of floats.

        ``regions``: one list per level of ``[r_in, r_out]`` pairs; ``events``: a list of
        ``[t, kind, r]``.
        """

        def lst(x):
            return None if x is None else np.asarray(x, dtype=float).tolist()

        return {
            "label": self.label,
            "t": lst(self.t),
            "a": lst(self.a),
            "b": lst(self.b),
            "delta0": lst(self.delta0),
            "temperature": {repr(r): lst(v) for r, v in self.temperature.items()},
            "pressure": {
                repr(tp): {"r": lst(r), "p": lst(p)} for tp, (r, p) in self.pressure.items()
            },
            "regions": [[list(iv) for iv in reg] for reg in self.regions],
            "events": [list(e) for e in self.events],
            "provenance": dict(self.provenance),
            "stats": jsonable(self.stats),
        }
