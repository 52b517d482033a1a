"""Scene parsing: validated dataclasses, one-line errors naming file and key."""

from __future__ import annotations

import math

import pytest

from comparison.errors import SceneError
from comparison.scenes import a0_from_si, load_scene, parse_scene, resolve_scene, shipped_scenes

BASE = """
[scene]
name = "t"
description = "test scene"
[physics]
a0 = 5.0
[time]
t_end = 2.0
[solvers]
bie = { method = "fast", dt = 0.05, rings = 30 }
fem = { level = 1, dt = 0.05 }
hertz_shape = true
[outputs]
pressure_times = [1.0, 0.5]
temperature_radii = [0.0]
[tolerances]
radius_rel = 0.02
"""


def test_base_scene_parses_into_dataclasses():
    sc = parse_scene(BASE, "t.toml")
    assert sc.physics.a0 == 5.0 and sc.physics.si is None
    assert sc.t_end == 2.0
    assert sc.solvers.bie.method == "fast" and sc.solvers.bie.rings == 30
    assert sc.solvers.fem.level == 1 and sc.solvers.fem.dt == 0.05
    assert sc.outputs.pressure_times == (0.5, 1.0)  # sorted
    assert sc.outputs.report is True and sc.outputs.vtk is False
    assert sc.tolerances.get("radius_rel") == 0.02 and sc.tolerances.get("pressure_rel_l2") is None
    echo = sc.to_dict()
    assert echo["physics"]["a0"] == 5.0 and echo["tolerances"] == {"radius_rel": 0.02}


@pytest.mark.parametrize(
    "old, new, key",
    [
        ("a0 = 5.0", "a0 = 5.0\nfoo = 1", "[physics].foo"),
        ("a0 = 5.0", "a0 = nan", "[physics].a0"),
        ("a0 = 5.0", "a0 = inf", "[physics].a0"),
        ("a0 = 5.0", "a0 = -1.0", "[physics].a0"),
        ("a0 = 5.0", 'a0 = "5"', "[physics].a0"),
        ("a0 = 5.0", "a0 = true", "[physics].a0"),
        ("t_end = 2.0", "t_end = 0", "[time].t_end"),
        ('method = "fast"', 'method = "slow"', "[solvers.bie].method"),
        ("rings = 30", "rings = 1", "[solvers.bie].rings"),
        ("rings = 30", "rings = 30.5", "[solvers.bie].rings"),
        ("level = 1", "level = -1", "[solvers.fem].level"),
        ("level = 1, dt = 0.05", "level = 1, dt = 5.0", "[solvers.fem].dt"),
        ("hertz_shape = true", "hertz_shape = 1", "[solvers].hertz_shape"),
        ("[1.0, 0.5]", "[1.0, 3.0]", "[outputs].pressure_times[1]"),
        ("[1.0, 0.5]", "[1.0, 1.0]", "[outputs].pressure_times"),
        ("[1.0, 0.5]", "1.0", "[outputs].pressure_times"),
        (
            "temperature_radii = [0.0]",
            "temperature_radii = [-0.1]",
            "[outputs].temperature_radii[0]",
        ),
        ("radius_rel = 0.02", "radius_rel = 0.0", "[tolerances].radius_rel"),
        ("radius_rel = 0.02", "radius_tol = 0.02", "[tolerances].radius_tol"),
        ("[tolerances]", "[tolerance]", "[top level].tolerance"),
        ("temperature_radii = [0.0]", "temperature_radii = [0.0]\nvtk = 1", "[outputs].vtk"),
    ],
)
def test_bad_values_name_file_and_key_in_one_line(old, new, key):
    text = BASE.replace(old, new, 1)
    assert text != BASE
    with pytest.raises(SceneError) as err:
        parse_scene(text, "bad.toml")
    msg = str(err.value)
    assert msg.startswith("bad.toml: ") and key in msg and "\n" not in msg, msg


def test_invalid_toml_and_missing_sections():
    with pytest.raises(SceneError, match=r"^x\.toml: invalid TOML"):
        parse_scene("a0 = = 1", "x.toml")
    with pytest.raises(SceneError, match=r"\[time\]\.t_end: missing"):
        parse_scene(BASE.replace("t_end = 2.0", ""), "x.toml")
    with pytest.raises(SceneError, match=r"\[physics\]: missing"):
        parse_scene(BASE.replace("[physics]\na0 = 5.0", ""), "x.toml")
    with pytest.raises(SceneError, match=r"no solver requested"):
        parse_scene(
            BASE.replace('bie = { method = "fast", dt = 0.05, rings = 30 }', "")
            .replace("fem = { level = 1, dt = 0.05 }", "")
            .replace("hertz_shape = true", ""),
            "x.toml",
        )
    with pytest.raises(SceneError, match=r"\[outputs\]\.vtk: needs a solver with fields"):
        parse_scene(
            BASE.replace("fem = { level = 1, dt = 0.05 }", "")
            .replace('method = "fast"', 'method = "paper"')
            .replace("temperature_radii = [0.0]", "temperature_radii = [0.0]\nvtk = true"),
            "x.toml",
        )


SI = """
[time]
t_end = 1.0
[solvers]
bie = {}
[material]
E = 2.1e11
nu = 0.3
alpha = 1.2e-5
conductivity = 45.0
diffusivity = 1.2e-5
[loading]
friction = 0.3
speed = SPEED
load = 1000.0
radius = 0.1
"""


def test_si_physics_gives_a0_and_parameters():
    # a_cr is inversely proportional to V, so a0 is proportional to V
    s1 = parse_scene(SI.replace("SPEED", "1.0"), "si.toml")
    s2 = parse_scene(SI.replace("SPEED", "2.0"), "si.toml")
    assert s2.physics.a0 == pytest.approx(2 * s1.physics.a0, rel=1e-12)
    assert set(s1.physics.si) == {
        "E",
        "nu",
        "alpha",
        "conductivity",
        "diffusivity",
        "friction",
        "speed",
        "load",
        "radius",
    }
    # independent evaluation of the scales of docs/formulation.md
    mu = 2.1e11 / 2.6
    a_h = (3 * 1000 * 0.1 * 0.7 / (8 * mu)) ** (1 / 3)
    a_cr = math.pi * 45 * 0.7 / (1.566 * 1.2e-5 * mu * 0.3 * 1.0 * 1.3)
    assert s1.physics.a0 == pytest.approx(a_h / a_cr, rel=1e-12)
    with pytest.raises(SceneError, match=r"\[loading\]\.speed"):
        parse_scene(SI.replace("SPEED", "-1.0"), "si.toml")
    with pytest.raises(SceneError, match=r"\[material\]\.nu"):
        parse_scene(SI.replace("SPEED", "1.0").replace("nu = 0.3", "nu = 0.5"), "si.toml")
    with pytest.raises(SceneError, match=r"either"):
        parse_scene(SI.replace("SPEED", "1.0") + "\n[physics]\na0 = 5.0\n", "si.toml")
    with pytest.raises(SceneError, match=r"a0 = a\(0\)/a_cr"):
        parse_scene(SI.replace("SPEED", "1e-6"), "si.toml")
    assert a0_from_si(**s1.physics.si) == s1.physics.a0


def test_shipped_scenes_are_valid_and_named():
    sc = shipped_scenes()
    assert {"quick", "paper-a0-5", "a0-2", "a0-10", "bie-only"} <= set(sc)
    assert all(s.description for s in sc.values())
    assert sc["bie-only"].solvers.fem is None
    assert sc["quick"].solvers.bie is not None and sc["quick"].solvers.fem is not None
    assert sc["a0-10"].physics.a0 == 10.0
    assert resolve_scene("quick").name == "quick"


def test_resolve_path_and_unknown_name(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text(BASE.replace('name = "t"', 'name = "mine"'))
    assert resolve_scene(str(p)).name == "mine"
    assert load_scene(p).source == str(p)
    with pytest.raises(SceneError, match=r"no such scene"):
        resolve_scene("no-such-scene")
    with pytest.raises(SceneError, match=r"cannot read"):
        resolve_scene(str(tmp_path / "absent.toml"))


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.lists(st.floats(allow_nan=True), max_size=3),
)
_KEYS = [
    "a0 = 5.0",
    "t_end = 2.0",
    'method = "fast"',
    "dt = 0.05, rings",
    "rings = 30",
    "level = 1",
    "hertz_shape = true",
    "pressure_times = [1.0, 0.5]",
    "temperature_radii = [0.0]",
    "radius_rel = 0.02",
]


def _toml(v) -> str:
    import json as _json

    if v is None:
        return '""'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return (
            "nan"
            if v != v
            else ("inf" if v == float("inf") else "-inf" if v == float("-inf") else repr(v))
        )
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    if isinstance(v, str):
        return _json.dumps(v)
    return str(v)


@settings(max_examples=150, deadline=None)
@given(key=st.sampled_from(_KEYS), value=_VALUES)
def test_any_value_is_accepted_or_a_scene_error(key, value):
    name, _, rest = key.partition(" = ")
    tail = rest.split(",", 1)[1] if "," in rest else ""
    text = BASE.replace(key, f"{name} = {_toml(value)}" + (f",{tail}" if tail else ""), 1)
    try:
        sc = parse_scene(text, "h.toml")
    except SceneError as exc:
        assert str(exc).startswith("h.toml: ") and "\n" not in str(exc)
        return
    assert math.isfinite(sc.physics.a0) and math.isfinite(sc.t_end)
    assert all(math.isfinite(x) for x in sc.outputs.pressure_times + sc.outputs.temperature_radii)


def test_tolerance_keys_are_the_checks_the_verdict_judges():
    """One registry: the scene format accepts exactly the tolerances of metrics.CHECKS."""
    from comparison.metrics import CHECKS
    from comparison.scenes import SCHEMA, TOLERANCE_KEYS

    assert list(TOLERANCE_KEYS) == list(CHECKS)
    assert [k.name for k in SCHEMA if k.section == "tolerances"] == list(CHECKS)
    assert all(TOLERANCE_KEYS[k] for k in CHECKS)  # each one documented


def test_beta_and_the_scale_formulas_have_one_definition_in_comparison():
    """a_cr is defined with the paper's beta = 1.566 in comparison.mapping only; the scene
    validator's a0 and the mapping's scales are the same formulas.  The verification
    references (comparison/verify/references.py) write the published value out from its
    source on purpose, independently of the code they check."""
    from pathlib import Path

    from comparison import mapping

    root = Path(mapping.__file__).parent
    holders = sorted(
        str(p.relative_to(root))
        for p in root.rglob("*.py")
        if "1.566" in p.read_text(encoding="utf-8")
    )
    assert holders == ["mapping.py", "verify/references.py"], holders
    si = mapping.parameters_for_a0(7.0, speed=0.3, radius=0.2)
    assert a0_from_si(**si) == mapping.scales(si)["a0"]
