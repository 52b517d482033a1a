"""Map the dimensionless problem to SI inputs of ``fem_reference`` and back.

``STEEL`` is the documented steel-like material used whenever only ``a0`` is given.
:func:`parameters_for_a0` keeps the sliding speed fixed (default ``DEFAULT_SPEED``) and the
radius of curvature fixed (default ``DEFAULT_RADIUS``), and chooses the **load** that gives
the asked ``a0``: a_cr depends on the material and the speed only, the Hertz radius on the
load, so ``P = 8 mu (a0 a_cr)^3 / (3 R (1 - nu))``.

With STEEL, V = 0.1 m/s and R = 1 m: a_cr = 1.858 mm, a_cr^2/k = 0.2465 s; a0 = 5 needs
P = 2.465e5 N (Hertz radius 9.29 mm, peak Hertz pressure 1.36 GPa, T0 = 2.99e4 K: the model
is linear, so the large temperature scale is only a unit).

:func:`fem_to_dimensionless` recomputes the scales (Hertz radius and approach, a_cr, T0,
a_cr^2/k) from the SI values here, a second implementation independent of
``fem_reference.Parameters``, so a mistake in either shows up in the comparison.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from comparison.errors import SceneError

#: beta of docs/formulation.md, "Scales" (the paper's rounded eigenvalue, defines a_cr)
BETA = 1.566

#: steel-like material, SI units: Young's modulus [Pa], Poisson ratio [-], expansion [1/K],
#: conductivity [W/(m K)], diffusivity [m^2/s], friction coefficient [-]
STEEL: dict[str, float] = {
    "E": 210e9,
    "nu": 0.3,
    "alpha": 12e-6,
    "conductivity": 50.0,
    "diffusivity": 1.4e-5,
    "friction": 0.3,
}

#: sliding speed used when none is given [m/s]
DEFAULT_SPEED = 0.1
#: radius of curvature of the elastic body [m]; large so that the Hertz pressure of
#: a0 = 5 stays near 1.4 GPa
DEFAULT_RADIUS = 1.0

_MATERIAL_KEYS = ("E", "nu", "alpha", "conductivity", "diffusivity", "friction")
_ALL_KEYS = _MATERIAL_KEYS + ("speed", "load", "radius")


def _shear(E: float, nu: float) -> float:
    return E / (2.0 * (1.0 + nu))


def critical_radius(
    E: float, nu: float, alpha: float, conductivity: float, friction: float, speed: float
) -> float:
    """a_cr = pi lambda (1-nu) / (beta alpha mu f V (1+nu)) [m]."""
    mu = _shear(E, nu)
    return math.pi * conductivity * (1.0 - nu) / (BETA * alpha * mu * friction * speed * (1.0 + nu))


def hertz_radius(E: float, nu: float, load: float, radius: float) -> float:
    """a(0) = [3 P R (1 - nu) / (8 mu)]^(1/3) [m]: the isothermal Hertz contact radius."""
    return (3.0 * load * radius * (1.0 - nu) / (8.0 * _shear(E, nu))) ** (1.0 / 3.0)


def parameters_for_a0(
    a0: float,
    material: Mapping[str, float] = STEEL,
    speed: float | None = None,
    radius: float = DEFAULT_RADIUS,
) -> dict:
    """SI keyword arguments of ``fem_reference.Parameters`` giving the dimensionless load a0.

    The speed (``DEFAULT_SPEED`` = 0.1 m/s unless given) and the radius of curvature are
    kept; the load is chosen: ``P = 8 mu (a0 a_cr)^3 / (3 R (1 - nu))``. With STEEL and the
    defaults, a_cr = 1.858 mm, a_cr^2/k = 0.2465 s and a0 = 5 needs P = 2.465e5 N
    (Hertz radius 9.29 mm, peak Hertz pressure 1.36 GPa).

    Parameters
    ----------
    a0 : float
        Dimensionless Hertz radius a(0)/a_cr [-], > 0.
    material : mapping
        E [Pa], nu, alpha [1/K], conductivity [W/(m K)], diffusivity [m^2/s], friction.
    speed : float, optional
        Sliding speed [m/s], > 0.
    radius : float
        Radius of curvature [m], > 0.

    Returns
    -------
    dict
        E, nu, alpha, conductivity, diffusivity, friction, speed [m/s], load [N], radius [m].
    """
    try:
        a0f = float(a0)
    except (TypeError, ValueError):
        raise SceneError(f"a0 must be a positive number, got {a0!r}") from None
    if not math.isfinite(a0f) or a0f <= 0:
        raise SceneError(f"a0 must be a positive finite number (> 0), got {a0!r}")
    missing = [k for k in _MATERIAL_KEYS if k not in material]
    if missing:
        raise SceneError(f"material is missing {', '.join(missing)}")
    V = DEFAULT_SPEED if speed is None else float(speed)
    if not math.isfinite(V) or V <= 0:
        raise SceneError(f"speed must be a positive finite number [m/s], got {speed!r}")
    R = float(radius)
    if not math.isfinite(R) or R <= 0:
        raise SceneError(f"radius must be a positive finite number [m], got {radius!r}")
    m = {k: float(material[k]) for k in _MATERIAL_KEYS}
    acr = critical_radius(m["E"], m["nu"], m["alpha"], m["conductivity"], m["friction"], V)
    mu = _shear(m["E"], m["nu"])
    load = 8.0 * mu * (a0f * acr) ** 3 / (3.0 * R * (1.0 - m["nu"]))
    return {**m, "speed": V, "load": load, "radius": R}


def scales(prm: Any) -> dict[str, float]:
    """Scales recomputed from SI values (a ``Parameters`` object or a kwargs dict).

    Returns a dict with ``a_hertz`` [m], ``delta_hertz`` [m], ``a_cr`` [m], ``T0`` [K],
    ``time_scale`` [s], ``a0`` [-] and ``pressure_scale`` = P / a_cr^2 [Pa].
    """
    get = (
        (lambda k: float(prm[k]))
        if isinstance(prm, Mapping)
        else (lambda k: float(getattr(prm, k)))
    )
    v = {k: get(k) for k in _ALL_KEYS}
    a_h = hertz_radius(v["E"], v["nu"], v["load"], v["radius"])
    acr = critical_radius(v["E"], v["nu"], v["alpha"], v["conductivity"], v["friction"], v["speed"])
    return {
        "a_hertz": a_h,
        "delta_hertz": a_h**2 / v["radius"],
        "a_cr": acr,
        "T0": 3.0 * v["friction"] * v["speed"] * v["load"] / (8.0 * v["conductivity"] * acr),
        "time_scale": acr**2 / v["diffusivity"],
        "a0": a_h / acr,
        "pressure_scale": v["load"] / acr**2,
    }


def fem_to_dimensionless(res: Any, prm: Any) -> dict:
    """Dimensionless series of a ``fem_reference`` result (the scales of docs/formulation.md).

    Parameters
    ----------
    res : fem_reference.Result
        ``t`` [s], ``a`` [m], ``b`` [m], ``approach`` [m], ``temperature`` {r [m]: T [K]},
        ``pressure`` {t [s]: (r [m], p [Pa])}; when present, ``regions`` (per level a
        tuple of ``(r_in, r_out)`` [m]) and ``stats["events"]`` (``(t [s], kind, r [m])``).
    prm : fem_reference.Parameters or dict
        The SI inputs of the run (only the inputs are read; the scales are recomputed).

    Returns
    -------
    dict
        ``a0``; ``t`` = k t / a_cr^2; ``a``, ``b`` in a_cr; ``delta0`` = Delta / Delta(0);
        ``temperature`` {r/a_cr: T/T0}; ``T_center`` (T/T0 at r = 0 when it was requested,
        else None); ``pressure`` {k t/a_cr^2: (r/a_cr, p a_cr^2/P)}; ``scales``; and, only
        when the result has them, ``regions`` (edges in a_cr) and ``events``
        (``(k t/a_cr^2, kind, r/a_cr)``). A result without them has no such keys, so that
        the harness's documented fallback (regions from a and b) applies and says so.
    """
    s = scales(prm)
    acr = s["a_cr"]
    out = {
        "a0": s["a0"],
        "t": np.asarray(res.t, float) / s["time_scale"],
        "a": np.asarray(res.a, float) / acr,
        "b": np.asarray(res.b, float) / acr,
        "delta0": np.asarray(res.approach, float) / s["delta_hertz"],
        "temperature": {
            float(r) / acr: np.asarray(T, float) / s["T0"] for r, T in res.temperature.items()
        },
        "pressure": {
            float(t) / s["time_scale"]: (
                np.asarray(r, float) / acr,
                np.asarray(p, float) / s["pressure_scale"],
            )
            for t, (r, p) in res.pressure.items()
        },
        "scales": s,
    }
    regions = getattr(res, "regions", None)
    if regions is not None:
        out["regions"] = [
            tuple((float(lo) / acr, float(hi) / acr) for lo, hi in reg) for reg in regions
        ]
    events = (getattr(res, "stats", None) or {}).get("events")
    if events is not None:
        out["events"] = [
            (float(t) / s["time_scale"], kind, float(r) / acr) for t, kind, r in events
        ]
    centre = [T for r, T in res.temperature.items() if float(r) == 0.0]
    out["T_center"] = np.asarray(centre[0], float) / s["T0"] if centre else None
    return out
