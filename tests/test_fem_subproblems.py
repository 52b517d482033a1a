"""Heat-only and thermoelastic-distortion sub-problems against closed forms
(docs/verification.md)."""

from __future__ import annotations

import numpy as np
import pytest

import fem_reference as fr
from comparison.verify import fe_cases
from comparison.verify.case import failures
from comparison.verify.references import carslaw_jaeger_centre
from fem_reference.prescribed import prescribed_flux

MAT = fe_cases.FLUX_MATERIAL
FLUX = fe_cases.FLUX  # W/m^2


@pytest.fixture(scope="module")
def flux_run():
    return fe_cases.flux_run(level=1)


def test_centre_temperature_matches_carslaw_jaeger(flux_run):
    """Within 1% after 5% of the run (the dossier's case fe-carslaw-jaeger)."""
    res = fe_cases.carslaw_jaeger_result(flux_run)
    assert not failures(res), failures(res)


@pytest.mark.parametrize("scheme", ["bdf2", "bdf3"])
def test_centre_temperature_converges_in_time(scheme):
    """Against Carslaw-Jaeger: halving dt reduces the error, order in 1.3-2.6 for BDF2 and
    2.0-3.6 for BDF3 (a sub-stepped start on a sqrt(t) solution plus a fixed mesh error;
    measured errors BDF2 3.5e-3, 1.7e-3, 4.7e-4, orders 1.03, 1.85; BDF3 2.2e-3, 4.5e-4,
    8.1e-5, orders 2.33, 2.46): cases fe-carslaw-jaeger-order(-bdf3)."""
    res = fe_cases.run_carslaw_jaeger_order(scheme=scheme)
    errs = res["series"]["errors"]
    assert errs[2] < errs[0], errs
    assert not failures(res), failures(res)


def test_surface_distortion_matches_kummer_integral(flux_run):
    """Within 2% of the peak at t_end/4 and t_end (case fe-kummer-bulge)."""
    res = fe_cases.kummer_result(flux_run)
    assert len(res["quantities"]) == 2
    assert not failures(res), failures(res)


def _bulge_error(r, uz, t, a, prm):
    return fe_cases.bulge_error(r, uz, t, a, prm)[0]


@pytest.mark.slow
def test_surface_distortion_converges_under_refinement():
    """Levels 0, 1, 2: measured errors 2.0e-3, 8.9e-4, 2.2e-4 of the peak (orders 1.1, 2.0)."""
    prm = fr.Parameters(**MAT)
    a = prm.hertz_radius
    t_end = a**2 / prm.diffusivity
    errs = []
    for level in (0, 1, 2):
        res = prescribed_flux(
            prm, FLUX, a, t_end, dt=t_end / 100, level=level, radii=[], times=[t_end]
        )
        r, uz = res["surface"][t_end]
        errs.append(_bulge_error(r, uz, t_end, a, prm))
    order = np.log2(errs[1] / errs[2])
    assert errs[2] < errs[1] < errs[0], errs
    assert 1.0 < order < 3.0, f"errors {errs}, order {order:.2f}"


@pytest.mark.parametrize("start_steps, bound", [(0, None), (3, 0.005)])
def test_centre_temperature_at_the_first_steps(start_steps, bound):
    """The flux is switched on at t = 0 and T(0, t) grows like sqrt(t): the first output
    steps must already match Carslaw-Jaeger (the harness compares every FE level).

    Measured (level 1, dt = 0.02 a_cr^2/k, steps 1..6): sub-stepped start (default,
    heat.step_plan) +0.15%, +0.02%, +0.01%, +0.16%, +0.21%, +0.20%; one backward-Euler start
    step (start_steps = 0) -11.7%, -2.6%, -0.9%, ...  The second case documents the old start
    and checks that the test can fail.
    """
    prm = fr.Parameters(**MAT)
    a = prm.hertz_radius
    dt = 0.02 * prm.time_scale
    res = prescribed_flux(
        prm, FLUX, a, 6 * dt, dt=dt, level=1, radii=[0.0], start_steps=start_steps
    )
    t, T = res["t"][1:], res["temperature"][0.0][1:]
    np.testing.assert_allclose(t, dt * np.arange(1, 7), rtol=1e-12)  # outputs only
    err = T / carslaw_jaeger_centre(FLUX, a, prm.diffusivity, prm.conductivity, t) - 1
    if bound is None:
        assert err[0] < -0.10, f"plain start: first-step error {err[0]:.3%}"
    else:
        assert np.abs(err).max() < bound, (
            f"errors at the first steps {np.array2string(100 * err, precision=3)} %"
        )
