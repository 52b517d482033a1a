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
                  vtk = false (needs fem or the fast bie), vtk_times = [..] (default
                  [t_end]), revolve = 0 (or 3..360 angular segments), report = true
    [tolerances]  radius_rel, radius_rms_rel, inner_radius_abs, temperature_rel,
                  pressure_rel_l2, pressure_peak_rel, approach_abs,  (numbers in (0, 10])
                  region_count (integer in [0, 200000]: levels), edge_abs (a_cr, (0, 10]),
                  event_time_steps (steps, (0, 100])               (see TOLERANCE_KEYS)

Every key's type, unit, default and range is an entry of :data:`SCHEMA`, which the
validator reads; ``crosscheck scenes --schema`` prints it as the table of docs/scenes.md.

With SI physics the FE model gets exactly those parameters; with ``a0`` alone the runner
maps it through :func:`comparison.mapping.parameters_for_a0` (steel-like material).

(The loader lives in the package ``__init__`` because the shipped ``.toml`` files and the
code that reads them share the import name ``comparison.scenes``.)
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from bie_solver import METHODS as BIE_METHODS
from comparison import mapping
from comparison.errors import SceneError
from comparison.metrics import CHECKS
from comparison.revolve import SEGMENTS_RANGE
from fem_reference.inputs import DT_LEVEL2 as FE_DT_LEVEL2

__all__ = [
    "SCHEMA",
    "SCHEMA_RULES",
    "TOLERANCE_KEYS",
    "TOLERANCE_RANGES",
    "BieSettings",
    "FemSettings",
    "Key",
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

#: what each tolerance bounds (the scene format's documentation of the key)
_TOLERANCE_DOCS: dict[str, str] = {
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
#: tolerance key -> description. The keys are those of :data:`comparison.metrics.CHECKS`
#: (the metric each one bounds), in its order: a scene accepts exactly the tolerances the
#: verdict can judge, and a check added there without a description here fails at import
TOLERANCE_KEYS: dict[str, str] = {key: _TOLERANCE_DOCS[key] for key in CHECKS}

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
#: angular segments of [outputs].revolve (0: no revolved copy)
REVOLVE_MIN, REVOLVE_MAX = SEGMENTS_RANGE

#: SI ranges (open below; nu also open above): wide enough for any real material/loading
_MATERIAL = {
    "E": (0.0, 1e13),
    "nu": (0.0, 0.5),
    "alpha": (0.0, 1e-2),
    "conductivity": (0.0, 1e4),
    "diffusivity": (0.0, 1.0),
}
_LOADING = {"friction": (0.0, 2.0), "speed": (0.0, 1e3), "load": (0.0, 1e9), "radius": (0.0, 1e3)}


# ---------------------------------------------------------------------------------- schema
#: marks a key without a default (it must be given whenever its section is)
REQUIRED = object()


@dataclass(frozen=True)
class Key:
    """One key of the scene format, as the validator checks it and docs/scenes.md lists it.

    The validator reads the kind, range, choices and default of every key from
    :data:`SCHEMA`; ``crosscheck scenes --schema`` prints the same entries as Markdown.

    Attributes
    ----------
    section, name : str
        ``[section].name`` in the file (``section`` may be dotted: ``solvers.bie``).
    kind : str
        ``number``, ``integer``, ``boolean``, ``string``, ``numbers`` (array of distinct
        numbers, stored sorted) or ``table`` (a sub-table, or ``false`` for "absent").
    unit : str
        Unit of the value (``-`` when dimensionless or a count).
    default : object
        Value used when the key is absent; :data:`REQUIRED` when it must be given.
    lo, hi : float or str or None
        Range ends; ``hi = "t_end"`` means the scene's ``[time].t_end``.
    lo_open, hi_open : bool
        Whether each end is excluded.
    choices : tuple of str or callable or None
        Allowed strings (a callable is evaluated when needed: the BIE scheme registry).
    need : str
        ``required``, ``optional``, ``si`` (required with SI physics) or ``a0`` (required
        unless SI physics is given).
    default_text : str
        How the default reads in the documentation when ``repr(default)`` does not say it.
    doc : str
        Meaning, one line.
    """

    section: str
    name: str
    kind: str
    unit: str
    default: Any
    lo: float | str | None = None
    hi: float | str | None = None
    lo_open: bool = True
    hi_open: bool = False
    choices: tuple[str, ...] | Callable[[], tuple[str, ...]] | None = None
    need: str = "optional"
    default_text: str = ""
    doc: str = ""

    @property
    def label(self) -> str:
        """``[section].name``, as every error message names the key."""
        return f"[{self.section}].{self.name}"

    def allowed_choices(self) -> tuple[str, ...] | None:
        return self.choices() if callable(self.choices) else self.choices


_T = "k t / a_cr^2"
_SI_UNITS = {
    "E": "Pa",
    "nu": "-",
    "alpha": "1/K",
    "conductivity": "W/(m K)",
    "diffusivity": "m^2/s",
    "friction": "-",
    "speed": "m/s",
    "load": "N",
    "radius": "m",
}
_SI_DOCS = {
    "E": "Young's modulus of the elastic body",
    "nu": "Poisson ratio",
    "alpha": "linear thermal expansion coefficient",
    "conductivity": "thermal conductivity lambda",
    "diffusivity": "thermal diffusivity k = lambda / (rho c)",
    "friction": "Coulomb friction coefficient f (> 0: without heating a_cr is infinite)",
    "speed": "sliding speed V",
    "load": "normal force P",
    "radius": "radius of curvature R of the body's surface",
}
_TOL_UNITS = {
    "inner_radius_abs": "a_cr",
    "approach_abs": "Delta(0)",
    "region_count": "levels",
    "edge_abs": "a_cr",
    "event_time_steps": "time steps",
}


def _tolerance_key(name: str) -> Key:
    kind, lo, hi = TOLERANCE_RANGES.get(name, ("number", 0.0, 10.0))
    return Key(
        "tolerances",
        name,
        kind,
        _TOL_UNITS.get(name, "-"),
        None,
        lo,
        hi,
        lo_open=kind == "number",
        default_text="not judged",
        doc=TOLERANCE_KEYS[name],
    )


#: every key of the scene format, in the order of docs/scenes.md
SCHEMA: tuple[Key, ...] = (
    Key(
        "scene",
        "name",
        "string",
        "-",
        None,
        default_text="the file name without .toml",
        doc="scene name: output folder and report title; a plain name (no '/', not '.x')",
    ),
    Key("scene", "description", "string", "-", "", doc="one line shown by `crosscheck scenes`"),
    Key(
        "physics",
        "a0",
        "number",
        "-",
        REQUIRED,
        *A0_RANGE,
        need="a0",
        doc="a(0) / a_cr, the Hertz radius over the critical radius (the one physical input)",
    ),
    *(
        Key(
            "material",
            k,
            "number",
            _SI_UNITS[k],
            REQUIRED,
            lo,
            hi,
            hi_open=(k == "nu"),
            need="si",
            doc=_SI_DOCS[k],
        )
        for k, (lo, hi) in _MATERIAL.items()
    ),
    *(
        Key("loading", k, "number", _SI_UNITS[k], REQUIRED, lo, hi, need="si", doc=_SI_DOCS[k])
        for k, (lo, hi) in _LOADING.items()
    ),
    Key(
        "time",
        "t_end",
        "number",
        _T,
        REQUIRED,
        0.0,
        100.0,
        need="required",
        doc="end of the simulated time span (it starts at the Hertz state, t = 0)",
    ),
    Key(
        "solvers",
        "bie",
        "table",
        "-",
        None,
        default_text="not run",
        doc="run the integral-equation solver with the settings of [solvers.bie]",
    ),
    Key(
        "solvers",
        "fem",
        "table",
        "-",
        None,
        default_text="not run",
        doc="run the finite-element model with the settings of [solvers.fem]",
    ),
    Key(
        "solvers",
        "hertz_shape",
        "boolean",
        "-",
        False,
        doc="also run the Hertz-shape approximate model (bie_solver.hertz_shape)",
    ),
    Key(
        "solvers.bie",
        "method",
        "string",
        "-",
        "fast",
        choices=tuple(sorted(BIE_METHODS)),
        doc="BIE scheme (docs/methods.md)",
    ),
    Key(
        "solvers.bie",
        "dt",
        "number",
        _T,
        None,
        0.0,
        "t_end",
        default_text="the scheme's (docs/methods.md)",
        doc="BIE time step",
    ),
    Key(
        "solvers.bie",
        "rings",
        "integer",
        "-",
        None,
        2,
        20000,
        default_text="the scheme's (docs/methods.md)",
        doc="fast: basis functions per disk (the solver accepts at most 40); paper: rings",
    ),
    Key(
        "solvers.fem",
        "level",
        "integer",
        "-",
        2,
        0,
        6,
        doc="mesh level; each level halves every element",
    ),
    Key(
        "solvers.fem",
        "dt",
        "number",
        _T,
        None,
        0.0,
        "t_end",
        default_text=f"{FE_DT_LEVEL2:g} * 2^(2 - level)",
        doc="FE time step",
    ),
    Key("outputs", "radius", "boolean", "-", True, doc="compare a(t) and b(t)"),
    Key(
        "outputs",
        "pressure_times",
        "numbers",
        _T,
        (),
        0.0,
        "t_end",
        lo_open=False,
        default_text="[] (none)",
        doc="times of the p(r) snapshots",
    ),
    Key(
        "outputs",
        "temperature_radii",
        "numbers",
        "a_cr",
        (),
        0.0,
        100.0,
        lo_open=False,
        default_text="[] (no temperature)",
        doc="radii where T(r, t) is computed",
    ),
    Key(
        "outputs",
        "vtk",
        "boolean",
        "-",
        False,
        doc="write the fields as VTK: the FE section, the BIE surface line (docs/fields.md)",
    ),
    Key(
        "outputs",
        "vtk_times",
        "numbers",
        _T,
        (),
        0.0,
        "t_end",
        default_text="[] (t_end only)",
        doc="times of the VTK snapshots (needs vtk = true)",
    ),
    Key(
        "outputs",
        "revolve",
        "integer",
        "segments",
        0,
        0,
        REVOLVE_MAX,
        default_text="0 (none)",
        doc=f"also write the VTK fields revolved into 3-D in this many angular segments "
        f"(0 or {REVOLVE_MIN}..{REVOLVE_MAX}; needs vtk = true)",
    ),
    Key("outputs", "report", "boolean", "-", True, doc="write report.html, report.md, figures"),
    *(_tolerance_key(k) for k in TOLERANCE_KEYS),
)

#: rules that involve more than one key (checked by the validator, listed in docs/scenes.md)
SCHEMA_RULES: tuple[str, ...] = (
    (
        "Give either `[physics].a0` or both `[material]` and `[loading]` (all nine SI keys), "
        "not both; with SI physics, a0 = a(0)/a_cr is derived from them and must lie in "
        f"({A0_RANGE[0]:g}, {A0_RANGE[1]:g}]."
    ),
    "At least one solver: `[solvers].bie`, `[solvers].fem` or `hertz_shape = true`.",
    (
        "`[outputs].vtk = true` needs `[solvers].fem` or `[solvers].bie` with method "
        '"fast" (the solvers with fields; with both, each writes its series); '
        "`[outputs].vtk_times` and `[outputs].revolve` need `vtk = true`; `revolve` is 0 "
        f"or an integer in [{REVOLVE_MIN}, {REVOLVE_MAX}]."
    ),
    "Arrays must not repeat a value; they are stored sorted.",
    "Unknown sections and keys are errors; every error is one line naming the file and the key.",
)

#: the sections of the top level, in file order
SECTIONS: tuple[str, ...] = (
    "scene",
    "physics",
    "material",
    "loading",
    "time",
    "solvers",
    "outputs",
    "tolerances",
)


def _spec(section: str) -> dict[str, Key]:
    """The keys of one section, by name."""
    return {k.name: k for k in SCHEMA if k.section == section}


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


# ------------------------------------------------------------------------------ validation
class _Ctx:
    """Carries the file name so every message names file and key."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, msg: str) -> SceneError:
        return SceneError(f"{self.source}: {key}: {msg}")

    def table(
        self, data: dict, section: str, allowed: set[str], *, required: set[str] = frozenset()
    ):
        if not isinstance(data, dict):
            raise self.fail(f"[{section}]", f"must be a table, got {type(data).__name__}")
        for k in data:
            if k not in allowed:
                raise self.fail(
                    f"[{section}].{k}", f"unknown key (allowed: {', '.join(sorted(allowed))})"
                )
        for k in sorted(required):
            if k not in data:
                raise self.fail(f"[{section}].{k}", "missing (required)")
        return data

    def number(
        self, key: str, value, lo: float, hi: float, *, lo_open=True, hi_open=False
    ) -> float:
        rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, f"must be a number in {rng}, got {type(value).__name__} {value!r}")
        v = float(value)
        ok = (
            math.isfinite(v)
            and (v > lo if lo_open else v >= lo)
            and (v < hi if hi_open else v <= hi)
        )
        if not ok:
            raise self.fail(key, f"must be a finite number in {rng}, got {value!r}")
        return v

    def integer(self, key: str, value, lo: int, hi: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(
                key, f"must be an integer in [{lo}, {hi}], got {type(value).__name__} {value!r}"
            )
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

    def number_list(
        self, key: str, value, lo: float, hi: float, *, lo_open: bool
    ) -> tuple[float, ...]:
        if not isinstance(value, list):
            raise self.fail(
                key, f"must be an array of numbers, got {type(value).__name__} {value!r}"
            )
        out = [self.number(f"{key}[{i}]", v, lo, hi, lo_open=lo_open) for i, v in enumerate(value)]
        if len(set(out)) != len(out):
            raise self.fail(key, f"must not repeat values, got {value!r}")
        return tuple(sorted(out))

    def section(self, data, section: str, *, si: bool = False) -> dict:
        """Table ``[section]`` checked against the keys of :data:`SCHEMA` (and its required
        ones)."""
        spec = _spec(section)
        need = {"required", "a0"} | ({"si"} if si else set())
        return self.table(
            data, section, set(spec), required={k for k, v in spec.items() if v.need in need}
        )

    def check(self, key: Key, tab: dict, t_end: float | None = None):
        """Value of ``key`` in ``tab`` (its default when absent), checked as :data:`SCHEMA` says."""
        if key.name not in tab:
            return key.default
        value = tab[key.name]
        hi = t_end if key.hi == "t_end" else key.hi
        if key.kind == "number":
            return self.number(
                key.label, value, key.lo, hi, lo_open=key.lo_open, hi_open=key.hi_open
            )
        if key.kind == "integer":
            return self.integer(key.label, value, int(key.lo), int(hi))
        if key.kind == "boolean":
            return self.boolean(key.label, value)
        if key.kind == "string":
            return self.string(key.label, value, key.allowed_choices())
        if key.kind == "numbers":
            return self.number_list(key.label, value, key.lo, hi, lo_open=key.lo_open)
        raise AssertionError(f"no check for kind {key.kind!r}")  # pragma: no cover


def a0_from_si(
    E: float,
    nu: float,
    alpha: float,
    conductivity: float,
    diffusivity: float,
    friction: float,
    speed: float,
    load: float,
    radius: float,
) -> float:
    """Dimensionless Hertz radius ``a(0)/a_cr`` from SI parameters (docs/formulation.md,
    "Scales"; the formulas of :mod:`comparison.mapping`). ``diffusivity`` [m^2/s] does not
    enter (it sets the time scale only) and is accepted so a ``[material]`` table fits."""
    return mapping.hertz_radius(E, nu, load, radius) / mapping.critical_radius(
        E, nu, alpha, conductivity, friction, speed
    )


def _physics(cx: _Ctx, doc: dict) -> Physics:
    has_phys = "physics" in doc
    has_si = "material" in doc or "loading" in doc
    if has_phys and has_si:
        raise cx.fail("[physics]", "give either [physics].a0 or [material] + [loading], not both")
    if has_phys:
        tab = cx.section(doc["physics"], "physics")
        return Physics(a0=cx.check(_spec("physics")["a0"], tab))
    if not has_si:
        raise cx.fail("[physics]", "missing: give [physics].a0 or [material] + [loading]")
    vals = {}
    for sec in ("material", "loading"):
        if sec not in doc:
            raise cx.fail(f"[{sec}]", "missing (required with SI physics)")
        tab = cx.section(doc[sec], sec, si=True)
        vals[sec] = {k: cx.check(key, tab) for k, key in _spec(sec).items()}
    a0 = a0_from_si(**vals["material"], **vals["loading"])
    if not (A0_RANGE[0] < a0 <= A0_RANGE[1]):
        raise cx.fail(
            "[material]/[loading]",
            f"give a0 = a(0)/a_cr = {a0:.4g}, outside ({A0_RANGE[0]:g}, {A0_RANGE[1]:g}]",
        )
    return Physics(a0=a0, material=vals["material"], loading=vals["loading"])


def _solvers(cx: _Ctx, doc: dict, t_end: float) -> Solvers:
    tab = cx.section(doc.get("solvers", {}), "solvers")
    settings = {}
    for name, cls in (("bie", BieSettings), ("fem", FemSettings)):
        if name in tab and tab[name] is not False:
            sub = cx.section(tab[name], f"solvers.{name}")
            settings[name] = cls(
                **{k: cx.check(key, sub, t_end) for k, key in _spec(f"solvers.{name}").items()}
            )
    hs = cx.check(_spec("solvers")["hertz_shape"], tab)
    if not settings and not hs:
        raise cx.fail("[solvers]", "no solver requested (give bie, fem or hertz_shape = true)")
    return Solvers(bie=settings.get("bie"), fem=settings.get("fem"), hertz_shape=hs)


def _outputs(cx: _Ctx, doc: dict, t_end: float) -> Outputs:
    tab = cx.section(doc.get("outputs", {}), "outputs")
    out = Outputs(**{k: cx.check(key, tab, t_end) for k, key in _spec("outputs").items()})
    if out.vtk_times and not out.vtk:
        raise cx.fail("[outputs].vtk_times", "given but [outputs].vtk is false")
    if out.revolve and not out.vtk:
        raise cx.fail("[outputs].revolve", "given but [outputs].vtk is false")
    if 0 < out.revolve < REVOLVE_MIN:
        raise cx.fail(
            "[outputs].revolve",
            f"must be 0 or an integer in [{REVOLVE_MIN}, {REVOLVE_MAX}], got {out.revolve!r}",
        )
    return out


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
    cx.table(doc, "top level", set(SECTIONS))
    meta = cx.section(doc.get("scene", {}), "scene")
    name = cx.string("[scene].name", meta.get("name", Path(source).stem))
    if not name or any(c in name for c in "/\\") or name.startswith("."):
        raise cx.fail("[scene].name", f"must be a plain non-empty name (no '/'), got {name!r}")
    description = cx.check(_spec("scene")["description"], meta)
    physics = _physics(cx, doc)
    time = cx.section(doc.get("time", {}), "time")
    t_end = cx.check(_spec("time")["t_end"], time)
    solvers = _solvers(cx, doc, t_end)
    outputs = _outputs(cx, doc, t_end)
    fast_bie = solvers.bie is not None and solvers.bie.method == "fast"
    if outputs.vtk and solvers.fem is None and not fast_bie:
        raise cx.fail(
            "[outputs].vtk",
            'needs a solver with fields: [solvers].fem, or [solvers].bie with method "fast"',
        )
    tol = cx.section(doc.get("tolerances", {}), "tolerances")
    tolerances = Tolerances(
        {k: cx.check(key, tol) for k, key in _spec("tolerances").items() if k in tol}
    )
    return Scene(
        name=name,
        description=description,
        source=source,
        physics=physics,
        t_end=t_end,
        solvers=solvers,
        outputs=outputs,
        tolerances=tolerances,
        text=text,
    )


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
