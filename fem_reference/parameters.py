"""Physical (SI) parameters of the model and the scales derived from them.

The scales are computed here from the SI inputs, independently of the integral-equation
solver (docs/formulation.md, "Scales"): Hertz radius, Hertz approach, critical radius ``a_cr``,
temperature scale ``T0``, dimensionless load ``a0 = a(0)/a_cr`` and the time scale
``a_cr^2 / k``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .errors import InputError

#: the paper's rounded eigenvalue used in the definition of a_cr (docs/formulation.md)
BETA = 1.566

# field -> (lower bound, lower bound inclusive, upper bound, upper inclusive, unit)
_RANGES: dict[str, tuple[float, bool, float, bool, str]] = {
    "E": (0.0, False, math.inf, False, "Pa"),
    "nu": (0.0, True, 0.5, False, "-"),
    "alpha": (0.0, True, math.inf, False, "1/K"),
    "conductivity": (0.0, False, math.inf, False, "W/(m K)"),
    "diffusivity": (0.0, False, math.inf, False, "m^2/s"),
    "friction": (0.0, True, math.inf, False, "-"),
    "speed": (0.0, True, math.inf, False, "m/s"),
    "load": (0.0, False, math.inf, False, "N"),
    "radius": (0.0, False, math.inf, False, "m"),
}


def _range_text(lo: float, lo_inc: bool, hi: float, hi_inc: bool) -> str:
    left = "[" if lo_inc else "("
    right = "]" if hi_inc else ")"
    hi_s = "inf" if math.isinf(hi) else f"{hi:g}"
    return f"{left}{lo:g}, {hi_s}{right}"


@dataclass(frozen=True)
class Parameters:
    """Material and loading in SI units, validated on construction.

    Parameters
    ----------
    E : float
        Young's modulus [Pa], > 0.
    nu : float
        Poisson ratio [-], 0 <= nu < 0.5.
    alpha : float
        Linear thermal expansion coefficient [1/K], >= 0.
    conductivity : float
        Thermal conductivity lambda [W/(m K)], > 0.
    diffusivity : float
        Thermal diffusivity k [m^2/s], > 0.
    friction : float
        Coulomb friction coefficient f [-], >= 0 (0: isothermal Hertz contact).
    speed : float
        Sliding speed V [m/s], >= 0.
    load : float
        Normal force P [N], > 0.
    radius : float
        Radius of curvature R of the elastic body's surface [m], > 0.
    """

    E: float
    nu: float
    alpha: float
    conductivity: float
    diffusivity: float
    friction: float
    speed: float
    load: float
    radius: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            lo, lo_inc, hi, hi_inc, unit = _RANGES[f.name]
            rng = _range_text(lo, lo_inc, hi, hi_inc)
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise InputError(
                    f"{f.name} must be a number in {rng} {unit}, got {value!r}"
                ) from None
            ok = (
                math.isfinite(v)
                and (v >= lo if lo_inc else v > lo)
                and (v <= hi if hi_inc else v < hi)
            )
            if isinstance(value, bool) or not ok:
                raise InputError(f"{f.name} must be in {rng} {unit}, got {value!r}")
            object.__setattr__(self, f.name, v)

    # --- elastic constants -------------------------------------------------------------
    @property
    def shear_modulus(self) -> float:
        """mu = E / (2 (1 + nu)) [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def lame_lambda(self) -> float:
        """First Lame constant [Pa]."""
        return self.E * self.nu / ((1.0 + self.nu) * (1.0 - 2.0 * self.nu))

    @property
    def plane_modulus(self) -> float:
        """E* = E / (1 - nu^2) = 2 mu / (1 - nu) [Pa] (rigid indenter)."""
        return self.E / (1.0 - self.nu**2)

    # --- derived scales (docs/formulation.md) ------------------------------------------
    @property
    def hertz_radius(self) -> float:
        """a(0) = [3 P R (1 - nu) / (8 mu)]^(1/3) [m]."""
        return (3.0 * self.load * self.radius * (1.0 - self.nu) / (8.0 * self.shear_modulus)) ** (
            1.0 / 3.0
        )

    @property
    def hertz_approach(self) -> float:
        """Delta(0) = a(0)^2 / R [m]."""
        return self.hertz_radius**2 / self.radius

    @property
    def heating(self) -> float:
        """f V [m/s]: frictional power per unit contact force."""
        return self.friction * self.speed

    @property
    def a_cr(self) -> float:
        """Critical radius pi lambda (1-nu) / (beta alpha mu f V (1+nu)) [m]; inf without
        heating."""
        denom = BETA * self.alpha * self.shear_modulus * self.heating * (1.0 + self.nu)
        if denom == 0.0:
            return math.inf
        return math.pi * self.conductivity * (1.0 - self.nu) / denom

    @property
    def T0(self) -> float:
        """Temperature scale 3 f V P / (8 lambda a_cr) [K] (0 without heating)."""
        return 3.0 * self.heating * self.load / (8.0 * self.conductivity * self.a_cr)

    @property
    def a0(self) -> float:
        """Dimensionless load a(0) / a_cr [-] (0 without heating)."""
        return self.hertz_radius / self.a_cr

    @property
    def time_scale(self) -> float:
        """a_cr^2 / k [s] (inf without heating)."""
        return self.a_cr**2 / self.diffusivity

    @property
    def distortivity(self) -> float:
        """delta = alpha (1 + nu) / lambda [m/W]."""
        return self.alpha * (1.0 + self.nu) / self.conductivity

    def as_dict(self) -> dict[str, float]:
        """The SI inputs as a plain dict (JSON-friendly)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}
