"""Isothermal Hertz contact (friction 0) against the closed form (docs/verification.md,
"Anchors")."""

from __future__ import annotations

import pytest

import fem_reference as fr
from comparison.verify import fe_cases
from comparison.verify.case import failures

BASE = fe_cases.HERTZ_BASE  # steel-like body, R = 1 m, P = 2e5 N: Hertz radius about 8.7 mm


def test_default_level_matches_hertz_within_one_percent():
    """Radius and approach within 1%, p within 1% L2 at level 2, the load to 1e-10, a disk
    and no pressure beyond 1.05 a: the dossier's case fe-hertz (comparison.verify)."""
    res = fe_cases.run_hertz(level=2)
    assert not failures(res), failures(res)


def test_radius_error_decreases_with_observed_order():
    """The edge estimate is first order in the radial node spacing (the nodal quantisation
    is reduced to a fraction of a spacing); measured worst cases 3.5e-3, 1.6e-3, 8.2e-4
    (orders 1.08, 1.00), slope taken on the two finest levels (case fe-hertz-order)."""
    res = fe_cases.run_hertz_order()
    errs = res["series"]["max_errors"]
    assert errs[-1] < errs[0], errs
    assert not failures(res), failures(res)


def test_far_boundary_truncation_is_small():
    """Clamped far boundaries at 300 Hertz radii (default) vs 600: radius and approach."""
    prm = fr.Parameters(**BASE)
    a = prm.hertz_radius
    near = fr.solve(prm, 0.0, level=1)
    far = fr.solve(prm, 0.0, level=1, r_out=600 * a, z_out=600 * a)
    assert abs(near.a[0] / far.a[0] - 1) < 2e-4, near.a[0] / far.a[0] - 1
    # the approach is the truncation-sensitive quantity (about 0.6 a / r_out)
    d = near.approach[0] / far.approach[0] - 1
    assert -3e-3 < d < 0.0, d


def test_active_set_bound_raises_solver_error_naming_the_step():
    prm = fr.Parameters(**{**BASE, "friction": 0.3})
    with pytest.raises(fr.SolverError, match="step 0"):
        fr.solve(prm, 0.0, level=0, max_active_set_iterations=1)
