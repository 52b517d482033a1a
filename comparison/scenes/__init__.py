"""Scenes: TOML case files parsed into validated, frozen dataclasses.

A scene states the physics (either ``a0`` or a material + loading in SI units), the time
span in ``k t / a_cr^2``, which solvers run with which settings, which outputs are wanted,
and the agreement tolerances. Every problem is reported as a :class:`SceneError` whose one
line names the file and the key, e.g.::

    quick.toml: [physics].a0: must be a finite number in (0.05, 100], got nan

The shipped scenes (``comparison/scenes/*.toml``, package data; ``scenes/`` at the top of
the repository is a symlink to this folder) are listed by :func:`shipped_scenes`.

Format (every key optional unless marked; times in ``k t / a_cr^2``, radii in ``a_cr``)::

    [scene]       name = "my-case" (default: file stem), description = "..."
    [physics]     a0 = 5.0                         # required unless [material]+[loading]
    [material]    E [Pa], nu, alpha [1/K], conductivity [W/(m K)], diffusivity [m^2/s]
    [loading]     friction, speed [m/s], load [N], radius [m]   # all nine SI keys required
    [time]        t_end = 3.0                      # required, (0, 100]
    [solvers]     bie = { method = "fast"|"paper", dt = 0.02, rings = 40 }   # absent: not run
                  fem = { level = 0..6, dt = 0.02 }                          # absent: not run
                  hertz_shape = true|false (default false)
    [outputs]     radius = true, pressure_times = [..], temperature_radii = [..],
                  vtk = false (needs fem), vtk_times = [..] (default [t_end]), report = true
    [tolerances]  radius_rel, radius_rms_rel, inner_radius_abs, temperature_rel,
                  pressure_rel_l2, pressure_peak_rel, approach_abs,  (numbers in (0, 10])
                  region_count (integer in [0, 200000]: levels), edge_abs (a_cr, (0, 10]),
                  event_time_steps (steps, (0, 100])               (see TOLERANCE_KEYS)

With SI physics the FE model gets exactly those parameters; with ``a0`` alone the runner
maps it through :func:`comparison.mapping.parameters_for_a0` (steel-like material).

(The loader lives in the package ``__init__`` because the shipped ``.toml`` files and the
code that reads them share the import name ``comparison.scenes``.)
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from comparison.errors import SceneError

__all__ = [
    "BETA_PAPER",
    "TOLERANCE_KEYS",
    "TOLERANCE_RANGES",
    "BieSettings",
    "FemSettings",
    "Outputs",
    "Physics",
    "Scene",
    "Solvers",
    "Tolerances",
    "load_scene",
    "parse_scene",
    "resolve_scene",
    "shipped_scenes",
]

#: the paper's rounded eigenvalue; a_cr is defined with it (physics.md, "Scales")
BETA_PAPER = 1.566

#: tolerance key -> (metric it bounds, description); all are optional
TOLERANCE_KEYS: dict[str, str] = {
    "radius_rel": "max relative difference of a(t) on the common time grid",
    "radius_rms_rel": "RMS relative difference of a(t) on the common time grid",
    "inner_radius_abs": "max absolute difference of b(t) [a_cr]",
    "temperature_rel": "max relative difference of T(r,t) where T is not tiny",
    "pressure_rel_l2": "relative L2 difference of p(r) at each requested time (worst)",
    "pressure_peak_rel": "relative difference of the pressure peak (worst time)",
    "approach_abs": "max absolute difference of Delta0(t) - Delta0(0) [Delta(0)]",
    "region_count": "levels whose number of contact intervals differs (away from events)",
    "edge_abs": "max absolute difference of any contact-region edge [a_cr]",
    "event_time_steps": "max time difference of matched region events [time steps]",
}

#: allowed range per tolerance key: (kind, lo, hi), lower bound open for "number"; the
#: others are numbers in (0, 10]. region_count counts levels (at most the BIE's 200 000
#: steps); event_time_steps is in steps, and more than 100 would not be a timing check.
TOLERANCE_RANGES: dict[str, tuple[str, float, float]] = {
    "region_count": ("integer", 0, 200_000),
    "event_time_steps": ("number", 0.0, 100.0),
}

#: a0 range of scenes and of `crosscheck fem`: the FE model is sized for it (above, the
#: contact zone needs thousands of contact nodes and the dense reduction runs out of memory)
A0_RANGE = (0.05, 100.0)


# ----------------------------------------------------------------------------- dataclasses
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
    """Settings of ``fem_reference.solve`` (dt in ``a_cr^2/k``, converted to s by the runner)."""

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


# ------------------------------------------------------------------------------ validation
class _Ctx:
    """Carries the file name so every message names file and key."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, msg: str) -> SceneError:
        return SceneError(f"{self.source}: {key}: {msg}")

    def table(self, data: dict, section: str, allowed: set[str], *, required: set[str] = frozenset()):
        if not isinstance(data, dict):
            raise self.fail(f"[{section}]", f"must be a table, got {type(data).__name__}")
        for k in data:
            if k not in allowed:
                raise self.fail(f"[{section}].{k}",
                                f"unknown key (allowed: {', '.join(sorted(allowed))})")
        for k in sorted(required):
            if k not in data:
                raise self.fail(f"[{section}].{k}", "missing (required)")
        return data

    def number(self, key: str, value, lo: float, hi: float, *, lo_open=True, hi_open=False) -> float:
        rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, f"must be a number in {rng}, got {type(value).__name__} {value!r}")
        v = float(value)
        ok = math.isfinite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
        if not ok:
            raise self.fail(key, f"must be a finite number in {rng}, got {value!r}")
        return v

    def integer(self, key: str, value, lo: int, hi: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"must be an integer in [{lo}, {hi}], got {type(value).__name__} {value!r}")
        if not lo <= value <= hi:
            raise self.fail(key, f"must be an integer in [{lo}, {hi}], got {value!r}")
        return value

    def boolean(self, key: str, value) -> bool:
        if not isinstance(value, bool):
            raise self.fail(key, f"must be true or false, got {type(value).__name__} {value!r}")
        return value

    def string(self, key: str, value, choices: tuple[str, ...] | None = None) -> str:
        if not isinstance(value, str):
            raise self.fail(key, f"must be a string, got {type(value).__name__} {value!r}")
        if choices is not None and value not in choices:
            raise self.fail(key, f"must be one of {', '.join(choices)}, got {value!r}")
        return value

    def number_list(self, key: str, value, lo: float, hi: float, *, lo_open: bool) -> tuple[float, ...]:
        if not isinstance(value, list):
            raise self.fail(key, f"must be an array of numbers, got {type(value).__name__} {value!r}")
        out = [self.number(f"{key}[{i}]", v, lo, hi, lo_open=lo_open) for i, v in enumerate(value)]
        if len(set(out)) != len(out):
            raise self.fail(key, f"must not repeat values, got {value!r}")
        return tuple(sorted(out))


_MATERIAL = {"E": (0.0, 1e13), "nu": (0.0, 0.5), "alpha": (0.0, 1e-2),
             "conductivity": (0.0, 1e4), "diffusivity": (0.0, 1.0)}
_LOADING = {"friction": (0.0, 2.0), "speed": (0.0, 1e3), "load": (0.0, 1e9), "radius": (0.0, 1e3)}


def a0_from_si(E: float, nu: float, alpha: float, conductivity: float, diffusivity: float,
               friction: float, speed: float, load: float, radius: float) -> float:
    """Dimensionless Hertz radius ``a(0)/a_cr`` from SI parameters (physics.md, "Scales")."""
    mu = E / (2.0 * (1.0 + nu))
    a_h = (3.0 * load * radius * (1.0 - nu) / (8.0 * mu)) ** (1.0 / 3.0)
    a_cr = math.pi * conductivity * (1.0 - nu) / (BETA_PAPER * alpha * mu * friction * speed * (1.0 + nu))
    return a_h / a_cr


def _physics(cx: _Ctx, doc: dict) -> Physics:
    has_phys = "physics" in doc
    has_si = "material" in doc or "loading" in doc
    if has_phys and has_si:
        raise cx.fail("[physics]", "give either [physics].a0 or [material] + [loading], not both")
    if has_phys:
        tab = cx.table(doc["physics"], "physics", {"a0"}, required={"a0"})
        return Physics(a0=cx.number("[physics].a0", tab["a0"], *A0_RANGE))
    if not has_si:
        raise cx.fail("[physics]", "missing: give [physics].a0 or [material] + [loading]")
    vals = {}
    for sec, spec in (("material", _MATERIAL), ("loading", _LOADING)):
        if sec not in doc:
            raise cx.fail(f"[{sec}]", "missing (required with SI physics)")
        tab = cx.table(doc[sec], sec, set(spec), required=set(spec))
        vals[sec] = {k: cx.number(f"[{sec}].{k}", tab[k], lo, hi, hi_open=(k == "nu"))
                     for k, (lo, hi) in spec.items()}
    a0 = a0_from_si(**vals["material"], **vals["loading"])
    if not (A0_RANGE[0] < a0 <= A0_RANGE[1]):
        raise cx.fail("[material]/[loading]",
                      f"give a0 = a(0)/a_cr = {a0:.4g}, outside ({A0_RANGE[0]:g}, {A0_RANGE[1]:g}]")
    return Physics(a0=a0, material=vals["material"], loading=vals["loading"])


def _bie_methods() -> tuple[str, ...]:
    try:
        from bie_solver import SCHEMES
        return tuple(sorted(SCHEMES))
    except ImportError:  # pragma: no cover - solver package always present in this repo
        return ("fast", "paper")


def _solvers(cx: _Ctx, doc: dict, t_end: float) -> Solvers:
    tab = cx.table(doc.get("solvers", {}), "solvers", {"bie", "fem", "hertz_shape"})
    bie = fem = None
    if "bie" in tab and tab["bie"] is not False:
        b = cx.table(tab["bie"], "solvers.bie", {"method", "dt", "rings"})
        bie = BieSettings(
            method=cx.string("[solvers.bie].method", b.get("method", "fast"), _bie_methods()),
            dt=None if "dt" not in b else cx.number("[solvers.bie].dt", b["dt"], 0.0, t_end),
            rings=None if "rings" not in b else cx.integer("[solvers.bie].rings", b["rings"], 2, 20000))
    if "fem" in tab and tab["fem"] is not False:
        f = cx.table(tab["fem"], "solvers.fem", {"level", "dt"})
        fem = FemSettings(
            level=cx.integer("[solvers.fem].level", f.get("level", 2), 0, 6),
            dt=None if "dt" not in f else cx.number("[solvers.fem].dt", f["dt"], 0.0, t_end))
    hs = cx.boolean("[solvers].hertz_shape", tab.get("hertz_shape", False))
    if bie is None and fem is None and not hs:
        raise cx.fail("[solvers]", "no solver requested (give bie, fem or hertz_shape = true)")
    return Solvers(bie=bie, fem=fem, hertz_shape=hs)


def _outputs(cx: _Ctx, doc: dict, t_end: float) -> Outputs:
    tab = cx.table(doc.get("outputs", {}), "outputs",
                   {"radius", "pressure_times", "temperature_radii", "vtk", "vtk_times", "report"})
    out = Outputs(
        radius=cx.boolean("[outputs].radius", tab.get("radius", True)),
        pressure_times=cx.number_list("[outputs].pressure_times", tab.get("pressure_times", []),
                                      0.0, t_end, lo_open=False),
        temperature_radii=cx.number_list("[outputs].temperature_radii",
                                         tab.get("temperature_radii", []), 0.0, 100.0, lo_open=False),
        vtk=cx.boolean("[outputs].vtk", tab.get("vtk", False)),
        vtk_times=cx.number_list("[outputs].vtk_times", tab.get("vtk_times", []),
                                 0.0, t_end, lo_open=True),
        report=cx.boolean("[outputs].report", tab.get("report", True)))
    if out.vtk_times and not out.vtk:
        raise cx.fail("[outputs].vtk_times", "given but [outputs].vtk is false")
    return out


def _tolerance(cx: _Ctx, key: str, value) -> float | int:
    """One tolerance, checked against its range (:data:`TOLERANCE_RANGES`)."""
    kind, lo, hi = TOLERANCE_RANGES.get(key, ("number", 0.0, 10.0))
    if kind == "integer":
        return cx.integer(f"[tolerances].{key}", value, int(lo), int(hi))
    return cx.number(f"[tolerances].{key}", value, lo, hi)


def parse_scene(text: str, source: str = "<scene>") -> Scene:
    """Parse and validate scene TOML ``text``; ``source`` names the file in messages.

    Raises
    ------
    SceneError
        One line naming ``source`` and the offending key.
    """
    cx = _Ctx(source)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{source}: invalid TOML: {exc}") from None
    cx.table(doc, "top level", {"scene", "physics", "material", "loading", "time", "solvers",
                                "outputs", "tolerances"})
    meta = cx.table(doc.get("scene", {}), "scene", {"name", "description"})
    name = cx.string("[scene].name", meta.get("name", Path(source).stem))
    if not name or any(c in name for c in "/\\") or name.startswith("."):
        raise cx.fail("[scene].name", f"must be a plain non-empty name (no '/'), got {name!r}")
    description = cx.string("[scene].description", meta.get("description", ""))
    physics = _physics(cx, doc)
    time = cx.table(doc.get("time", {}), "time", {"t_end"}, required={"t_end"})
    t_end = cx.number("[time].t_end", time["t_end"], 0.0, 100.0)
    solvers = _solvers(cx, doc, t_end)
    outputs = _outputs(cx, doc, t_end)
    if outputs.vtk and solvers.fem is None:
        raise cx.fail("[outputs].vtk", "needs the FE solver ([solvers].fem): only it has fields")
    tol = cx.table(doc.get("tolerances", {}), "tolerances", set(TOLERANCE_KEYS))
    tolerances = Tolerances({k: _tolerance(cx, k, v) for k, v in tol.items()})
    return Scene(name=name, description=description, source=source, physics=physics,
                 t_end=t_end, solvers=solvers, outputs=outputs, tolerances=tolerances, text=text)


# ---------------------------------------------------------------------------- shipped ones
def _shipped_dir():
    return resources.files(__name__)


def shipped_scenes() -> dict[str, Scene]:
    """Every shipped scene, parsed, by name (sorted)."""
    out = {}
    for entry in sorted(_shipped_dir().iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            sc = parse_scene(entry.read_text(encoding="utf-8"), source=entry.name)
            out[sc.name] = sc
    return out


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SceneError(f"{p}: cannot read scene file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise SceneError(f"{p}: not a UTF-8 text file") from None
    return parse_scene(text, source=str(p))


def resolve_scene(spec: str) -> Scene:
    """A ``.toml`` path or the name of a shipped scene -> :class:`Scene`."""
    if spec.endswith(".toml") or "/" in spec or Path(spec).is_file():
        return load_scene(spec)
    entry = _shipped_dir() / f"{spec}.toml"
    if not entry.is_file():
        names = ", ".join(shipped_scenes())
        raise SceneError(f"{spec}: no such scene file or shipped scene (shipped: {names})")
    return parse_scene(entry.read_text(encoding="utf-8"), source=f"{spec}.toml")
