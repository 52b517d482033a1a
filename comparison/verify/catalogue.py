"""Every case of the dossier, in the order the index lists them.

The descriptions (what is verified, the reference, its source and uncertainty, the
method) are the code_aster validation-manual headings; the numbers come from the runs.
"""

from __future__ import annotations

from comparison.verify import bie_cases, fe_cases, published
from comparison.verify.case import Case
from comparison.verify.references import BETA_PAPER
from comparison.verify.scene_cases import scene_cases
from comparison.verify.tables_case import table_cases
from fem_reference.heat import FORMAL_ORDER

__all__ = ["CLOSED_FORM_CASES", "all_cases", "closed_form_cases"]

_JOHNSON = "Hertz (1882); K. L. Johnson, Contact Mechanics, Cambridge UP (1985), ch. 4"
_CJ = (
    "H. S. Carslaw, J. C. Jaeger, Conduction of Heat in Solids, 2nd ed., Oxford (1959), "
    "section 10.5 (disk source on an insulated half-space)"
)
_EXACT = "closed form: none beyond round-off (about 1e-15 relative)"
_FE_IN = "fem_reference (scikit-fem, biquadratic quadrilaterals, BDF3 unless said), SI units"


def _cj_order_case(scheme: str, name: str, how: str, run) -> Case:
    """The Carslaw-Jaeger time-convergence case of one heat scheme."""
    order = FORMAL_ORDER[scheme]
    return Case(
        key="fe-carslaw-jaeger-order" + ("" if scheme == "bdf2" else f"-{scheme}"),
        short=f"Carslaw & Jaeger (1959); {name.split(',')[0]} order {order}",
        title=f"FE time integration ({name}) converges on the Carslaw-Jaeger solution",
        group="finite elements",
        reference=f"Carslaw-Jaeger centre temperature (as fe-carslaw-jaeger); order {order}",
        source=_CJ,
        uncertainty=_EXACT,
        method=f"{_FE_IN}: {how}5, 10, 20 steps to t = a^2/(4k), mesh level 1; the error "
        "at the last step",
        run=run,
        cost_s=8.0,
    )


#: the closed-form, published-number and self-convergence cases
CLOSED_FORM_CASES: tuple[Case, ...] = (
    Case(
        key="fe-hertz",
        short="Hertz contact, closed form (Johnson 1985)",
        title="FE isothermal contact equals Hertz: radius, approach, pressure, load",
        group="finite elements",
        reference="Hertz contact of a sphere R on an elastic half-space: a = [3 P R "
        "(1-nu) / (8 mu)]^(1/3), Delta = a^2/R, p = (2E*/(pi R)) sqrt(a^2 - r^2)",
        source=_JOHNSON,
        uncertainty=_EXACT + "; the FE's clamped far boundary at 300 Hertz radii changes "
        "the radius by < 2e-4 and the approach by < 0.3% (tests/test_fem_hertz.py)",
        method=f"{_FE_IN}: friction 0, steel-like body, R = 1 m, P = 2e5 N, mesh level 2, "
        "one static solve with the active-set contact",
        run=fe_cases.run_hertz,
        cost_s=11.0,
    ),
    Case(
        key="fe-hertz-order",
        short="Hertz radius; order 1 (Johnson 1985)",
        title="FE contact radius converges to Hertz at first order in the mesh",
        group="finite elements",
        reference="the Hertz radius (as fe-hertz); order 1 expected from the sub-element "
        "edge estimate",
        source=_JOHNSON,
        uncertainty=_EXACT,
        method=f"{_FE_IN}: mesh levels 0, 1, 2 (each halves every element), 11 loads "
        "from 0.73 to 1 times 2e5 N on one mesh per level so the exact edge sweeps more "
        "than a node spacing; the worst relative radius error per level",
        run=fe_cases.run_hertz_order,
        cost_s=13.0,
    ),
    Case(
        key="fe-carslaw-jaeger",
        short="Carslaw & Jaeger (1959) §10.5, closed form",
        title="FE heat conduction: centre temperature of a uniform disk flux",
        group="finite elements",
        reference="T(0, t) = (2 q sqrt(k t)/lambda) [1/sqrt(pi) - ierfc(a/(2 sqrt(k t)))]",
        source=_CJ,
        uncertainty=_EXACT,
        method=f"{_FE_IN}: prescribed flux 1 MW/m^2 on a disk of the Hertz radius, no "
        "contact, mesh level 1, 100 steps to the time at which the diffusion length "
        "equals the disk radius; judged after 5% of the run",
        run=fe_cases.run_carslaw_jaeger,
        cost_s=4.0,
    ),
    _cj_order_case("bdf2", "BDF2", "BDF2, ", fe_cases.run_carslaw_jaeger_order),
    _cj_order_case(
        "bdf3",
        "BDF3, the default",
        "BDF3 after the BDF2 start sub-steps, ",
        fe_cases.run_carslaw_jaeger_order_bdf3,
    ),
    Case(
        key="fe-kummer-bulge",
        short="Kummer-kernel integral (formulation.md), quadrature",
        title="FE thermoelastic distortion: surface bulge under a disk flux",
        group="finite elements",
        reference="u(r, t) = (delta/(4 pi)) int int q Phi(rho^2/(4k(t-tau))) dA "
        "dtau/(t-tau), Phi = M(3/2, 2, -x) (Kummer)",
        source="docs/formulation.md, 'The surface fields' (the thermoelastic Green's "
        "function of the half-space), converted to SI",
        uncertainty="adaptive quadrature at epsrel 1e-8 and a 240-point spline of the "
        "inner integral: far below the 2% tolerance (the FE reaches 2.2e-4 at level 2)",
        method=f"{_FE_IN}: the fe-carslaw-jaeger run; u_z relative to its value at 3 a, "
        "at 9 radii in [0, 2a], at t_end/4 and t_end",
        run=fe_cases.run_kummer_bulge,
        cost_s=5.0,
    ),
    Case(
        key="fe-similarity",
        short="dimensional analysis: a(t) depends on a0 only",
        title="FE depends on the SI inputs only through a0 (similarity)",
        group="finite elements",
        reference="the dimensional analysis of docs/formulation.md: equal a0 gives equal "
        "a(t)/a_cr against k t/a_cr^2",
        source="docs/formulation.md ('Scales'); the FE's own run on another material",
        uncertainty="the two runs differ through the domain truncation only (measured about 0.1%)",
        method=f"{_FE_IN}: a steel-like and an aluminium-like material (nu 0.3 and 0.22) "
        "with a0 = 3, level 0, dt = 0.02 a_cr^2/k, to t = 1",
        run=fe_cases.run_similarity,
        cost_s=3.0,
    ),
    Case(
        key="bie-carslaw-jaeger",
        short="Carslaw & Jaeger (1959) §10.5, closed form",
        title="BIE temperature kernel: uniform disk flux, centre temperature",
        group="integral equations",
        reference="T(0, t) = (16/3) p sqrt(t) [1/sqrt(pi) - ierfc(a/(2 sqrt t))] (units "
        "T0, a_cr, a_cr^2/k)",
        source=_CJ,
        uncertainty=_EXACT,
        method="bie_solver.thermal_kernels.temp_coefficient of the disk [0, a] over the "
        "whole interval [0, t], at four (a, t) pairs",
        run=bie_cases.run_carslaw_jaeger_kernel,
        cost_s=0.5,
    ),
    Case(
        key="bie-eigenvalue",
        short=f"the paper's {BETA_PAPER}; collocation",
        title=f"Critical eigenvalue beta of the steady problem (the paper's {BETA_PAPER})",
        group="integral equations",
        reference=f"the paper's beta = {BETA_PAPER} (4 digits); an independent collocation "
        "discretisation of the same eigenproblem",
        source=f"the seed paper, section 3 (beta = {BETA_PAPER}, after Barber 1976); "
        "bie_solver.steady.eigenvalue_collocation",
        uncertainty="the published value is rounded: +-5e-4; the collocation value at "
        "N = 128 differs from the Galerkin one by 7e-10",
        method="bie_solver.steady.critical_eigenpair: spectral Petrov-Galerkin, "
        "N = 8 ... 128, Richardson extrapolation with the observed order",
        run=bie_cases.run_critical_eigenvalue,
        cost_s=1.0,
    ),
    Case(
        key="bie-isothermal-hertz",
        short="Hertz contact, closed form (Johnson 1985)",
        title="BIE without heating stays at the Hertz solution",
        group="integral equations",
        reference="Hertz: a = a0, Delta0 = 1, p = (3/(2 pi a0^2)) sqrt(1 - r^2/a0^2)",
        source=_JOHNSON,
        uncertainty=_EXACT,
        method="bie_solver.solve, fast scheme, thermal=False, a0 = 4, dt = 0.25, 8 basis "
        "functions, to t = 1",
        run=bie_cases.run_isothermal_hertz,
        cost_s=0.5,
    ),
    Case(
        key="hertz-shape-slope",
        short="-8/(3 beta), derived; the paper's -0.425",
        title="Hertz-shape model: initial slope -8/(3 beta) (the paper's -0.425)",
        group="integral equations",
        reference="da/dt(0) = -8/(3 beta) = -1.703 per k t/a_cr^2 (-0.425 per 4 k t/a_cr^2)",
        source="docs/formulation.md ('The Hertz-shape model'); the seed paper, section 3 "
        "(erratum 5 for its time unit)",
        uncertainty="closed form; the paper's -0.425 is rounded (+-5e-4)",
        method="bie_solver.hertz_shape, a0 = 5, to t = 0.2 with dt = 0.001 and 0.002",
        run=bie_cases.run_hertz_shape_slope,
        cost_s=0.5,
    ),
    Case(
        key="hertz-shape-limit",
        short="the model's steady root, derived; the paper's 0.783",
        title="Hertz-shape model: steady radius tends to beta/2 = 0.783 like a0^-3",
        group="integral equations",
        reference="root of 1/a^3 - 2/(beta a^2) = 1/a0^3; beta/2 for a0 -> inf",
        source="docs/formulation.md ('The Hertz-shape model'); Barber (1976); the seed "
        "paper's 0.783 ('22% error')",
        uncertainty="closed form; the paper's 0.783 is rounded (+-5e-4)",
        method="bie_solver.hertz_model.steady_radius_hertz_shape at a0 = 5 ... 100, inf",
        run=bie_cases.run_hertz_shape_limit,
        cost_s=0.2,
    ),
    Case(
        key="gci-celik",
        short="Celik et al. (2008) Table 1, published",
        title="The GCI procedure reproduces Celik et al. (2008), Table 1",
        group="harness",
        reference="the published p, phi_ext21, e_a21, e_ext21, GCI_fine21 of the first "
        "column; GCI_fine32 and the asymptotic ratio as quoted by pyGCS",
        source="I. B. Celik, U. Ghia, P. J. Roache, C. J. Freitas, H. Coleman, P. E. Raad, "
        "ASME J. Fluids Eng. 130, 078001 (2008), doi:10.1115/1.2960953",
        uncertainty="the published digits: half a unit of the last digit (one unit for "
        "the asymptotic ratio)",
        method="comparison.gci.celik_gci on N = 18000, 8000, 4500 cells (h = (A/N)^(1/2)), "
        "phi = 6.063, 5.972, 5.863",
        run=published.run_celik,
        cost_s=0.1,
    ),
)


def closed_form_cases() -> list[Case]:
    """The closed-form, published-number and self-convergence cases."""
    return list(CLOSED_FORM_CASES)


def all_cases() -> list[Case]:
    """Closed-form cases, the FE against the reference tables (those committed), then
    the shipped scenes."""
    return closed_form_cases() + table_cases() + scene_cases()
