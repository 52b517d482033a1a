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

The package holds the shipped ``.toml`` files beside the code that reads them: the format
(:mod:`~comparison.scenes.schema`), the parsed dataclasses (:mod:`~comparison.scenes.model`)
and the validator (:mod:`~comparison.scenes.validate`); every name is importable from
``comparison.scenes``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from comparison.errors import SceneError

from .model import BieSettings, FemSettings, Outputs, Physics, Scene, Solvers, Tolerances
from .schema import (
    A0_RANGE,
    REQUIRED,
    REVOLVE_MAX,
    REVOLVE_MIN,
    SCHEMA,
    SCHEMA_RULES,
    SECTIONS,
    TOLERANCE_KEYS,
    TOLERANCE_RANGES,
    Key,
)
from .validate import a0_from_si, parse_scene

__all__ = [
    "A0_RANGE",
    "REQUIRED",
    "REVOLVE_MAX",
    "REVOLVE_MIN",
    "SCHEMA",
    "SCHEMA_RULES",
    "SECTIONS",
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
    "a0_from_si",
    "load_scene",
    "parse_scene",
    "resolve_scene",
    "shipped_scenes",
]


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
