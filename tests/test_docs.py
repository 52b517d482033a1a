"""docs/scenes.md against the scene validator.

The page is generated (``crosscheck scenes --schema``) from ``comparison.scenes.SCHEMA``,
the table the validator reads. Two things can drift: the page (edited by hand, or not
regenerated after a schema change) and the validator (a check added or changed in code
without its schema entry). The first test compares the page with the generator; the others
probe ``parse_scene`` with values just inside and just outside every documented range,
every documented choice, default and required key, so a validator that disagrees with the
page fails here even when the page is up to date.
"""

from __future__ import annotations

import contextlib
import difflib
import io
import json
import math
import re
from pathlib import Path

import pytest

from comparison.cli import main
from comparison.commands.scenes import EXAMPLE, schema_markdown
from comparison.errors import SceneError
from comparison.scenes import REQUIRED, SCHEMA, SECTIONS, parse_scene

PAGE = Path(__file__).resolve().parent.parent / "docs" / "scenes.md"
T_END = 2.0


def test_scenes_page_is_the_generated_schema():
    page = PAGE.read_text(encoding="utf-8")
    new = schema_markdown()
    diff = "".join(
        difflib.unified_diff(
            page.splitlines(True),
            new.splitlines(True),
            "docs/scenes.md",
            "crosscheck scenes --schema",
        )
    )
    assert page == new, (
        "docs/scenes.md disagrees with the validator's schema; regenerate "
        "it with `crosscheck scenes --schema > docs/scenes.md`\n" + diff
    )


def test_cli_prints_the_page():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["scenes", "--schema"]) == 0
    assert out.getvalue() == PAGE.read_text(encoding="utf-8")


def test_page_lists_every_schema_key_once():
    page = PAGE.read_text(encoding="utf-8")
    rows = re.findall(r"^\| `(\[[^`]+\]\.\w+)` \|", page, flags=re.MULTILINE)
    assert rows == [k.label for k in SCHEMA]
    assert len(set(rows)) == len(rows)


def test_example_on_the_page_is_a_valid_scene():
    sc = parse_scene(EXAMPLE, "example.toml")
    assert sc.name == "my-case" and sc.solvers.bie and sc.solvers.fem
    assert "```toml\n" + EXAMPLE in PAGE.read_text(encoding="utf-8")


# ------------------------------------------------------------------ probing the validator
def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else repr(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + "}"
    return str(v)


def _dumps(doc: dict) -> str:
    out = []
    for sec, tab in doc.items():
        out.append(f"[{sec}]")
        out += [f"{k} = {_value(v)}" for k, v in tab.items()]
    return "\n".join(out) + "\n"


def _base(si: bool) -> dict:
    doc = {"time": {"t_end": T_END}, "solvers": {"bie": {}, "fem": {}}, "outputs": {}}
    if si:
        from comparison.mapping import parameters_for_a0

        p = parameters_for_a0(5.0)
        doc["material"] = {k: p[k] for k in ("E", "nu", "alpha", "conductivity", "diffusivity")}
        doc["loading"] = {k: p[k] for k in ("friction", "speed", "load", "radius")}
    else:
        doc["physics"] = {"a0": 5.0}
    return doc


def _with(key, value) -> dict:
    doc = _base(si=key.section in ("material", "loading"))
    sec, _, sub = key.section.partition(".")
    tab = doc.setdefault(sec, {})
    if sub:
        tab = tab.setdefault(sub, {})
    tab[key.name] = value
    if key.label in ("[outputs].vtk_times", "[outputs].revolve"):
        tab["vtk"] = True  # the rule between these keys and vtk
    return doc


def _parse(doc: dict):
    return parse_scene(_dumps(doc), "probe.toml")


def _accepted(key, value) -> None:
    """The validator takes ``value`` for ``key`` (SI keys: or rejects only the derived a0)."""
    try:
        _parse(_with(key, value))
    except SceneError as exc:
        msg = str(exc)
        if key.section in ("material", "loading") and "[material]/[loading]" in msg:
            return  # in range for the key; the a0 it gives is judged separately
        pytest.fail(f"{key.label} = {value!r} is allowed by docs/scenes.md but rejected: {msg}")


def _rejected(key, value) -> None:
    with pytest.raises(SceneError) as err:
        _parse(_with(key, value))
    # a sub-table is named as its own section: [solvers.bie]
    label = f"[{key.section}.{key.name}]" if key.kind == "table" else key.label
    assert label in str(err.value), (label, value, str(err.value))


def _hi(key) -> float:
    return T_END if key.hi == "t_end" else float(key.hi)


def _inside_outside(key):
    lo, hi = float(key.lo), _hi(key)
    eps = 1e-6 * (hi - lo)
    inside = [lo + eps if key.lo_open else lo, hi - eps if key.hi_open else hi]
    outside = [lo if key.lo_open else lo - eps, hi if key.hi_open else hi + eps]
    return inside, outside


NUMBERS = [k for k in SCHEMA if k.kind == "number"]
INTEGERS = [k for k in SCHEMA if k.kind == "integer"]
ARRAYS = [k for k in SCHEMA if k.kind == "numbers"]
BOOLEANS = [k for k in SCHEMA if k.kind == "boolean"]
CHOICES = [k for k in SCHEMA if k.kind == "string" and k.allowed_choices()]


@pytest.mark.parametrize("key", NUMBERS, ids=lambda k: k.label)
def test_number_ranges(key):
    inside, outside = _inside_outside(key)
    for v in inside:
        _accepted(key, v)
    for v in outside + [math.nan, math.inf, "1", True]:
        _rejected(key, v)


@pytest.mark.parametrize("key", INTEGERS, ids=lambda k: k.label)
def test_integer_ranges(key):
    lo, hi = int(key.lo), int(_hi(key))
    for v in (lo, hi):
        _accepted(key, v)
    for v in (lo - 1, hi + 1, float(lo) + 0.5, "1", True):
        _rejected(key, v)


@pytest.mark.parametrize("key", ARRAYS, ids=lambda k: k.label)
def test_array_ranges(key):
    inside, outside = _inside_outside(key)
    _accepted(key, inside)
    _accepted(key, [])
    for v in outside:
        _rejected(key, [v])
    _rejected(key, [inside[0], inside[0]])  # distinct
    _rejected(key, inside[0])  # an array, not a number


@pytest.mark.parametrize("key", BOOLEANS, ids=lambda k: k.label)
def test_booleans(key):
    for v in (True, False):
        _accepted(key, v)
    for v in (1, "true", 0.0):
        _rejected(key, v)


@pytest.mark.parametrize("key", CHOICES, ids=lambda k: k.label)
def test_string_choices(key):
    for c in key.allowed_choices():
        _accepted(key, c)
    _rejected(key, "no-such-choice")
    _rejected(key, 1)


def test_free_strings_and_tables():
    spec = {k.label: k for k in SCHEMA}
    _accepted(spec["[scene].description"], "anything at all")
    _rejected(spec["[scene].description"], 1)
    for bad in ("a/b", ".hidden", "", 3):
        _rejected(spec["[scene].name"], bad)
    _accepted(spec["[scene].name"], "plain-name")
    for key in ("[solvers].bie", "[solvers].fem"):
        _accepted(spec[key], False)
        _rejected(spec[key], 1.0)


def _allowed_in_message(doc: dict, where: str) -> set[str]:
    """The key list of the validator's unknown-key message for section ``where``."""
    sec, _, sub = where.partition(".")
    tab = doc if where == "top level" else doc.setdefault(sec, {})
    if sub:
        tab = tab.setdefault(sub, {})
    tab["zzz_unknown"] = 1.0
    text = _dumps({k: v for k, v in doc.items() if k != "zzz_unknown"})
    if where == "top level":
        text = "zzz_unknown = 1.0\n" + text
    with pytest.raises(SceneError) as err:
        parse_scene(text, "probe.toml")
    m = re.search(r"unknown key \(allowed: ([^)]*)\)", str(err.value))
    assert m, str(err.value)
    return set(m.group(1).split(", "))


def test_every_section_accepts_exactly_the_documented_keys():
    sections = sorted({k.section for k in SCHEMA})
    for where in sections:
        doc = _base(si=where in ("material", "loading"))
        assert _allowed_in_message(doc, where) == {k.name for k in SCHEMA if k.section == where}
    assert _allowed_in_message(_base(False), "top level") == set(SECTIONS)
    assert set(SECTIONS) == {k.section.split(".")[0] for k in SCHEMA}


def test_defaults_are_what_the_parser_fills_in():
    bare = parse_scene(
        _dumps(
            {"physics": {"a0": 5.0}, "time": {"t_end": T_END}, "solvers": {"hertz_shape": True}}
        ),
        "bare.toml",
    )
    full = parse_scene(
        _dumps(
            {"physics": {"a0": 5.0}, "time": {"t_end": T_END}, "solvers": {"bie": {}, "fem": {}}}
        ),
        "full.toml",
    )
    assert bare.name == "bare"  # the file stem
    for key in SCHEMA:
        if key.default is REQUIRED or key.label == "[scene].name":
            continue
        if key.section == "tolerances":
            got = bare.tolerances.get(key.name)
        elif key.section in ("solvers.bie", "solvers.fem"):
            got = getattr(getattr(full.solvers, key.section.split(".")[1]), key.name)
        elif key.section == "solvers":
            got = (
                getattr(bare.solvers, key.name)
                if key.name != "hertz_shape"
                else getattr(full.solvers, key.name)
            )
        elif key.section == "outputs":
            got = getattr(bare.outputs, key.name)
        else:
            got = getattr(bare, key.name)
        assert got == key.default, (key.label, got, key.default)


def test_required_keys_are_required():
    for key in SCHEMA:
        if key.need == "optional":
            continue
        assert key.default is REQUIRED, key.label
        doc = _base(si=key.need == "si")
        del doc[key.section][key.name]
        with pytest.raises(SceneError, match=re.escape(key.label) + ": missing"):
            _parse(doc)
    optional = [k for k in SCHEMA if k.need == "optional"]
    assert all(k.default is not REQUIRED for k in optional)


def test_rules_between_keys():
    base = _base(False)
    with pytest.raises(SceneError, match="either"):
        _parse({**_base(True), "physics": {"a0": 5.0}})
    with pytest.raises(SceneError, match=r"\[physics\]: missing"):
        _parse({k: v for k, v in base.items() if k != "physics"})
    with pytest.raises(SceneError, match=r"\[material\]/\[loading\]"):
        doc = _base(True)
        doc["loading"]["speed"] *= 1e-4  # a0 proportional to the speed
        _parse(doc)
    with pytest.raises(SceneError, match="no solver requested"):
        _parse({**base, "solvers": {}})
    with pytest.raises(SceneError, match=r"\[outputs\]\.vtk: needs a solver with fields"):
        _parse({**base, "solvers": {"bie": {"method": "paper"}}, "outputs": {"vtk": True}})
    assert _parse({**base, "solvers": {"bie": {}}, "outputs": {"vtk": True}}).outputs.vtk
    with pytest.raises(SceneError, match=r"\[outputs\]\.vtk_times: given but"):
        _parse({**base, "outputs": {"vtk_times": [1.0]}})
    with pytest.raises(SceneError, match=r"\[outputs\]\.revolve: given but"):
        _parse({**base, "outputs": {"revolve": 8}})
    for bad in (1, 2):
        with pytest.raises(SceneError, match=r"\[outputs\]\.revolve: must be 0 or .* \[3, 360\]"):
            _parse({**base, "outputs": {"vtk": True, "revolve": bad}})
    sc = _parse({**base, "outputs": {"pressure_times": [2.0, 0.5]}})
    assert sc.outputs.pressure_times == (0.5, 2.0)


# ------------------------------------------------------------------ links into docs/
ROOT = PAGE.parent.parent
DOCS = PAGE.parent


def _slug(heading: str) -> str:
    """The anchor a Markdown renderer (GitHub) gives a heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _headings(page: Path) -> list[str]:
    lines = page.read_text(encoding="utf-8").splitlines()
    inside = False
    out = []
    for line in lines:
        if line.startswith("```"):
            inside = not inside
        elif not inside and line.startswith("#"):
            out.append(line.lstrip("#").strip())
    return out


def test_links_between_pages_resolve():
    bad = []
    for page in sorted(DOCS.glob("*.md")):
        # links to pages and headings (a math term like ``E[p](r)`` is not a link)
        text = page.read_text(encoding="utf-8")
        for target in re.findall(r"\]\(((?:[\w-]+\.md)?(?:#[\w-]+)?)\)", text):
            if not target:
                continue
            name, _, anchor = target.partition("#")
            dest = DOCS / name if name else page
            if not dest.is_file():
                bad.append(f"{page.name}: {target} (no such page)")
            elif anchor and anchor not in {_slug(h) for h in _headings(dest)}:
                bad.append(f"{page.name}: {target} (no such heading)")
    assert not bad, "\n".join(bad)


def test_references_from_code_and_readme_resolve():
    """Every ``docs/<page>.md`` named in code, tests, scenes or the README exists, and a
    section quoted after it (``docs/methods.md, "The fast scheme"``) is a heading there."""
    files = [ROOT / "README.md", ROOT / "CONTRIBUTING.md"]
    for pkg in ("bie_solver", "fem_reference", "comparison", "tests", "benchmarks"):
        files += sorted((ROOT / pkg).rglob("*.py")) + sorted((ROOT / pkg).rglob("*.toml"))
    bad = []
    for f in files:
        text = f.read_text(encoding="utf-8")
        for name, section in re.findall(r'docs/([\w-]+\.md)(?:, "([^"]+)")?', text):
            page = DOCS / name
            if not page.is_file():
                bad.append(f"{f.relative_to(ROOT)}: docs/{name} does not exist")
            elif section and not any(h.startswith(section) for h in _headings(page)):
                bad.append(f"{f.relative_to(ROOT)}: docs/{name} has no section {section!r}")
    assert not bad, "\n".join(bad)
