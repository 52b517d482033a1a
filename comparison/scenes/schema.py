"""The scene format as data: every key's kind, unit, default and range (:data:`SCHEMA`),
the rules across keys, and the tolerance keys with their ranges.

The validator (:mod:`comparison.scenes.validate`) reads these entries, and
``crosscheck scenes --schema`` prints them as the table of docs/scenes.md.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from bie_solver import METHODS as BIE_METHODS
from comparison.metrics import CHECKS
from comparison.revolve import SEGMENTS_RANGE
from fem_reference.inputs import DT_LEVEL2 as FE_DT_LEVEL2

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


def section_keys(section: str) -> dict[str, Key]:
    """The keys of one section, by name."""
    return {k.name: k for k in SCHEMA if k.section == section}
