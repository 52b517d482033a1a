"""fem_reference.Parameters: validation and derived scales (vs comparison.mapping's own)."""

from __future__ import annotations

import math

import pytest

import fem_reference as fr
from comparison.mapping import STEEL, parameters_for_a0, scales

GOOD = {
    "E": 210e9,
    "nu": 0.3,
    "alpha": 12e-6,
    "conductivity": 50.0,
    "diffusivity": 1.4e-5,
    "friction": 0.3,
    "speed": 0.1,
    "load": 2.0e5,
    "radius": 1.0,
}


@pytest.mark.parametrize(
    "field, value",
    [
        ("E", 0.0),
        ("E", -1.0),
        ("nu", 0.5),
        ("nu", -0.1),
        ("alpha", -1e-6),
        ("conductivity", 0.0),
        ("diffusivity", float("nan")),
        ("friction", -0.1),
        ("speed", float("inf")),
        ("load", 0.0),
        ("radius", "one"),
    ],
)
def test_bad_field_is_one_line_naming_field_and_range(field, value):
    with pytest.raises(fr.InputError) as exc:
        fr.Parameters(**{**GOOD, field: value})
    msg = str(exc.value)
    assert msg.startswith(field + " ") and "\n" not in msg and ("[" in msg or "(" in msg), msg


def test_derived_scales_match_closed_forms_and_the_mapping():
    prm = fr.Parameters(**GOOD)
    mu = GOOD["E"] / (2 * 1.3)
    a_h = (3 * GOOD["load"] * GOOD["radius"] * 0.7 / (8 * mu)) ** (1 / 3)
    acr = math.pi * 50.0 * 0.7 / (1.566 * 12e-6 * mu * 0.3 * 0.1 * 1.3)
    assert math.isclose(prm.hertz_radius, a_h, rel_tol=1e-13)
    assert math.isclose(prm.hertz_approach, a_h**2, rel_tol=1e-13)
    assert math.isclose(prm.a_cr, acr, rel_tol=1e-13)
    assert math.isclose(prm.T0, 3 * 0.3 * 0.1 * 2e5 / (8 * 50.0 * acr), rel_tol=1e-13)
    assert math.isclose(prm.time_scale, acr**2 / 1.4e-5, rel_tol=1e-13)
    s = scales(GOOD)
    for mine, theirs in (
        (prm.a_cr, "a_cr"),
        (prm.T0, "T0"),
        (prm.a0, "a0"),
        (prm.time_scale, "time_scale"),
        (prm.hertz_radius, "a_hertz"),
    ):
        assert math.isclose(mine, s[theirs], rel_tol=1e-12)


def test_parameters_for_a0_gives_the_asked_a0():
    for a0 in (1.0, 5.0, 10.0):
        assert math.isclose(fr.Parameters(**parameters_for_a0(a0)).a0, a0, rel_tol=1e-12)
    kw = parameters_for_a0(5.0, material=STEEL, speed=0.5, radius=0.3)
    assert kw["speed"] == 0.5 and kw["radius"] == 0.3


def test_no_heating_means_infinite_critical_radius():
    prm = fr.Parameters(**{**GOOD, "friction": 0.0})
    assert math.isinf(prm.a_cr) and prm.a0 == 0.0 and prm.T0 == 0.0


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"t_end": -1.0}, "t_end"),
        ({"t_end": 1.0, "level": 9}, "level"),
        ({"t_end": 1.0, "dt": 0.0}, "dt"),
        ({"t_end": 1.0, "scheme": "rk4"}, "scheme"),
        ({"t_end": 1.0, "pressure_times": [2.0]}, "pressure_times"),
        ({"t_end": 1.0, "temperature_radii": [-1.0]}, "temperature_radii"),
    ],
)
def test_solve_rejects_bad_arguments_naming_them(kwargs, name):
    prm = fr.Parameters(**GOOD)
    with pytest.raises(fr.InputError) as exc:
        fr.solve(prm, **kwargs)
    assert str(exc.value).startswith(name), str(exc.value)
