"""The parsed scene: frozen dataclasses of physics, solvers, outputs and tolerances."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass(frozen=True)
class Physics:
    """Physical input: ``a0`` always; the SI parameters only when the scene gave them.

    ``material`` keys: E [Pa], nu [-], alpha [1/K], conductivity [W/(m K)],
    diffusivity [m^2/s]; ``loading`` keys: friction [-], speed [m/s], load [N],
    radius [m] (curvature radius of the body).
    """

    a0: float
    material: dict[str, float] | None = None
    loading: dict[str, float] | None = None

    @property
    def si(self) -> dict[str, float] | None:
        """Keyword arguments of ``fem_reference.Parameters``, or None for an a0-only scene."""
        if self.material is None:
            return None
        return {**self.material, **self.loading}


@dataclass(frozen=True)
class BieSettings:
    """Settings of ``bie_solver.solve`` (dt in ``a_cr^2/k``; None: the solver chooses)."""

    method: str = "fast"
    dt: float | None = None
    rings: int | None = None


@dataclass(frozen=True)
class FemSettings:
    """Settings of ``fem_reference.solve`` (dt in ``a_cr^2/k``, converted to s by
    :func:`comparison.adapters.run_fem`)."""

    level: int = 2
    dt: float | None = None


@dataclass(frozen=True)
class Solvers:
    """Which solvers run; None means "not run"."""

    bie: BieSettings | None = None
    fem: FemSettings | None = None
    hertz_shape: bool = False


@dataclass(frozen=True)
class Outputs:
    """Requested outputs (times in ``a_cr^2/k``, radii in ``a_cr``)."""

    radius: bool = True
    pressure_times: tuple[float, ...] = ()
    temperature_radii: tuple[float, ...] = ()
    vtk: bool = False
    vtk_times: tuple[float, ...] = ()
    revolve: int = 0
    report: bool = True


@dataclass(frozen=True)
class Tolerances:
    """Agreement tolerances; a missing one means the quantity is reported, not judged."""

    values: dict[str, float] = field(default_factory=dict)

    def get(self, key: str) -> float | None:
        return self.values.get(key)


@dataclass(frozen=True)
class Scene:
    """A validated scene."""

    name: str
    description: str
    source: str
    physics: Physics
    t_end: float
    solvers: Solvers
    outputs: Outputs
    tolerances: Tolerances
    text: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable echo of the parsed scene (without the raw text)."""
        d = asdict(self)
        d.pop("text")
        d["tolerances"] = dict(self.tolerances.values)
        return d
