"""Validation of scene TOML text against :data:`comparison.scenes.schema.SCHEMA`.

Every problem is a :class:`~comparison.errors.SceneError` whose one line names the file
and the key.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

from comparison import mapping
from comparison.errors import SceneError

from .model import BieSettings, FemSettings, Outputs, Physics, Scene, Solvers, Tolerances
from .schema import A0_RANGE, REVOLVE_MAX, REVOLVE_MIN, SECTIONS, Key, section_keys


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
        spec = section_keys(section)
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
        return Physics(a0=cx.check(section_keys("physics")["a0"], tab))
    if not has_si:
        raise cx.fail("[physics]", "missing: give [physics].a0 or [material] + [loading]")
    vals = {}
    for sec in ("material", "loading"):
        if sec not in doc:
            raise cx.fail(f"[{sec}]", "missing (required with SI physics)")
        tab = cx.section(doc[sec], sec, si=True)
        vals[sec] = {k: cx.check(key, tab) for k, key in section_keys(sec).items()}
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
            keys = section_keys(f"solvers.{name}")
            settings[name] = cls(**{k: cx.check(key, sub, t_end) for k, key in keys.items()})
    hs = cx.check(section_keys("solvers")["hertz_shape"], tab)
    if not settings and not hs:
        raise cx.fail("[solvers]", "no solver requested (give bie, fem or hertz_shape = true)")
    return Solvers(bie=settings.get("bie"), fem=settings.get("fem"), hertz_shape=hs)


def _outputs(cx: _Ctx, doc: dict, t_end: float) -> Outputs:
    tab = cx.section(doc.get("outputs", {}), "outputs")
    out = Outputs(**{k: cx.check(key, tab, t_end) for k, key in section_keys("outputs").items()})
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
    description = cx.check(section_keys("scene")["description"], meta)
    physics = _physics(cx, doc)
    time = cx.section(doc.get("time", {}), "time")
    t_end = cx.check(section_keys("time")["t_end"], time)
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
        {k: cx.check(key, tol) for k, key in section_keys("tolerances").items() if k in tol}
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
