"""The FE time loop as a stepper object: its state after a few steps, its contract against
``solve``, the stats names shared with bie_solver and the printed form of the stats."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fem_reference as fr
from comparison.mapping import parameters_for_a0
from fem_reference import stepper as fr_stepper
from fem_reference import threads as fr_threads
from fem_reference.heat import START_STEPS, START_SUBSTEPS, history_vector
from fem_reference.model import default_geometry
from fem_reference.result import Stats

N_STEPS = 5  # START_STEPS = 3 sub-stepped levels, then two plain ones
DT = 0.05  # [a_cr^2/k]
#: mesh level of the stepper runs: on the surface mesh (fem_reference.mesh_surface) level 0
#: resolves the first start sub-steps' thermal layer (sqrt(k dt / 8) = 0.08 a_cr) with
#: 0.2 a_cr elements, and the first surface node beside the axis runs hotter than the axis
#: by 0.18% after step 1, 0.024% after step 3 (decaying); at level 1 the axis is the
#: hottest node from step 3 on (the tensor mesh's level 0 was monotone)
LEVEL = 1


@pytest.fixture(scope="module")
def prm():
    return fr.Parameters(**parameters_for_a0(5.0))


@pytest.fixture(scope="module")
def setup(prm):
    # the geometry solve() builds for t_end = N_STEPS dt (it depends on t_end)
    return fr.Setup.build(prm, default_geometry(prm, N_STEPS * (DT * prm.time_scale), LEVEL))


def test_stepper_state_after_a_few_steps(prm, setup):
    dt = DT * prm.time_scale
    st = fr.CoupledStepper(setup, "bdf2", N_STEPS, dt)
    s0 = st.state
    assert (s0.step, s0.t, st.status) == (0, 0.0, "running")
    assert s0.a / prm.hertz_radius == pytest.approx(1, abs=0.01) and s0.b == 0.0
    assert np.all(s0.T == 0.0) and st.contact_problems == 1
    found = [st.step() for _ in range(3)]
    assert [f.contact_problems for f in found] == [START_SUBSTEPS] * START_STEPS
    s3 = st.state
    assert s3 is found[-1].state and (s3.step, st.status) == (3, "running")
    assert s3.t == 3 * st.dt
    assert abs(s3.lam.sum() / prm.load - 1) < 1e-10
    assert np.all(s3.lam[setup.weights > 0] >= 0)
    assert np.all(s3.gap[~s3.active] >= -1e-12 * prm.hertz_approach)
    assert s3.a < s0.a and s3.region[-1][1] == s3.a  # shrinks as it heats
    assert s3.T.max() > 0 and s3.T[setup.nodes[0]] == s3.T.max()  # hottest at the centre
    plain = st.step()
    assert plain.contact_problems == 1 and plain.state.step == 4
    st.step()
    assert st.status == "finished" and st.state.t == pytest.approx(N_STEPS * dt, rel=1e-15)
    with pytest.raises(RuntimeError, match="finished"):
        st.step()


@pytest.mark.parametrize("a0", [5.0, 20.0])
def test_start_sub_step_on_a_proxy_equals_its_own_responses(a0, monkeypatch):
    """The start's backward-Euler sub-step, solved by the fixed point on the next
    coefficient's responses (``CoupledStepper._solve_by_proxy``), gives the forces,
    approach and temperature of the solve with its own ``n`` responses, up to round-off;
    a0 = 20 heats the most (the largest same-step thermal response)."""
    p = fr.Parameters(**parameters_for_a0(a0))
    dt = DT * p.time_scale
    su = fr.Setup.build(p, default_geometry(p, 2 * dt, 0))
    by_proxy = fr.CoupledStepper(su, "bdf3", 2, dt)
    assert len(by_proxy._proxy) == 1
    a = by_proxy.step().state
    assert by_proxy.responses_computed == 1 and by_proxy.proxy_iterations >= 2
    monkeypatch.setattr(fr_stepper, "_proxies", lambda plan: {})
    exact = fr.CoupledStepper(su, "bdf3", 2, dt)
    b = exact.step().state
    assert exact.responses_computed == 2 and exact.proxy_iterations == 0
    assert np.array_equal(a.active, b.active)
    np.testing.assert_allclose(a.lam, b.lam, rtol=0, atol=1e-11 * p.load)
    assert a.delta == pytest.approx(b.delta, rel=1e-11)
    np.testing.assert_allclose(a.T, b.T, rtol=0, atol=1e-11 * np.abs(b.T).max())


def test_proxy_fixed_point_with_a_history_equals_the_exact_solve(prm, setup):
    """The proxy path on a solve with a nonzero history (``M h`` from three accurate levels):
    the first BDF2 step after the start, its coefficient proxied by another one's responses
    (1.5 times it) instead of its own.  Forces, approach, active set, the true gap and the
    new temperature are the exact solve's.  (In a run the proxy serves only the first
    sub-step, whose history is zero.)"""
    st = fr.CoupledStepper(setup, "bdf2", N_STEPS, DT * prm.time_scale)
    for _ in range(START_STEPS):
        st.step()
    ps = st.plan[st._next]
    c = ps.rule.c
    Mh = history_vector(setup.model.M, ps.rule, st._history.past(ps))
    assert np.abs(Mh).max() > 0
    hs = setup.model.heat_solver(c)
    lam, delta, act, gap, _, _, T_none = st._solve_exact(ps, c, Mh)
    assert T_none is None
    T = hs.solve(Mh + st._heat_load(lam))
    st._proxy = {c: 1.5 * c}
    found = st._solve_by_proxy(ps, hs, Mh)
    assert found is not None and st.proxy_iterations >= 2
    lam_p, delta_p, act_p, gap_p, S_p, _, T_p = found
    assert S_p is st._S[1.5 * c] and np.array_equal(act_p, act)
    np.testing.assert_allclose(lam_p, lam, rtol=0, atol=1e-11 * prm.load)
    assert delta_p == pytest.approx(delta, rel=1e-11)
    scale = np.abs(gap).max()
    np.testing.assert_allclose(gap_p, gap, rtol=0, atol=1e-11 * scale)
    np.testing.assert_allclose(T_p, T, rtol=0, atol=1e-11 * np.abs(T).max())


def test_stepper_iterations_add_up(prm, setup):
    st = fr.CoupledStepper(setup, "bdf2", N_STEPS, DT * prm.time_scale)
    first = st.iterations  # the t = 0 Hertz problem
    found = [st.step() for _ in range(N_STEPS)]
    assert first >= 1 and st.iterations == first + sum(f.iterations for f in found)
    assert st.contact_problems == 1 + sum(f.contact_problems for f in found)
    assert st.contact_problems == 1 + len(st.plan)


def test_stepper_levels_are_solve_bitwise(prm, setup):
    """solve() is the loop around the stepper: same a, b, regions, temperature (a run on
    the same mesh; solve builds its own setup)."""
    res = fr.solve(
        prm,
        N_STEPS * (DT * prm.time_scale),
        level=LEVEL,
        dt=DT * prm.time_scale,
        temperature_radii=[0.0],
    )
    # the same BLAS thread count as solve() (its policy), or the last digits differ
    with fr_threads.limited(res.stats["blas_threads"]):
        st = fr.CoupledStepper(setup, fr.DEFAULT_SCHEME, N_STEPS, res.stats["dt_s"])
        found = [st.step() for _ in range(N_STEPS)]
        states = [fr.CoupledStepper(setup, fr.DEFAULT_SCHEME, N_STEPS, res.stats["dt_s"]).state]
    states += [f.state for f in found]
    assert [s.t for s in states] == res.t.tolist()
    assert [s.a for s in states] == res.a.tolist()
    assert [s.b for s in states] == res.b.tolist()
    assert [s.region for s in states] == res.regions
    assert [s.delta for s in states] == res.approach.tolist()
    centre = [float(s.T[setup.nodes[0]]) for s in states]
    assert centre == res.temperature[0.0].tolist()
    assert [f.iterations for f in found] == res.stats["per_step_iterations"]
    assert [e for f in found for e in f.events] == res.stats["events"]


def test_stepper_failure_sets_status(monkeypatch, prm, setup):
    from fem_reference import contact

    st = fr.CoupledStepper(setup, "bdf2", N_STEPS, DT * prm.time_scale)

    def chatter(*args, **kw):
        raise fr.SolverError("active set chatters at step 1")

    monkeypatch.setattr(contact, "active_set", chatter)
    with pytest.raises(fr.SolverError, match="step 1"):
        st.step()
    assert st.status == "failed"


# ------------------------------------------------------------------------------ stats
@pytest.fixture(scope="module")
def run(prm):
    ts = prm.time_scale
    return fr.solve(prm, 0.6 * ts, level=0, dt=0.05 * ts)


def test_stats_shared_names_and_aliases(run):
    st = run.stats
    for key in (
        "wall_s",
        "steps",
        "unknowns",
        "solves",
        "iterations",
        "condition_max",
        "events",
        "dt_s",
    ):
        assert key in st, key
    assert st["unknowns"] == st["displacement_dofs"] + st["temperature_dofs"]
    assert st["steps"] == len(st["per_step_iterations"]) == len(run.t) - 1
    assert st["iterations"] > sum(st["per_step_iterations"]) > 0  # + the Hertz problem
    assert st["solves"] >= st["contact_nodes"] * (1 + st["responses_computed"])
    # the start's backward-Euler sub-step is solved on the next coefficient's responses
    assert st["responses_computed"] == st["step_coefficients"] - 1 >= 1
    assert st["proxy_iterations"] >= 2
    assert "dofs" not in st and "active_set_iterations" not in st  # the former aliases
    assert "back_substitutions" not in st and "contact_solves" not in st


def test_stats_repr_summarises_long_series(run):
    st = run.stats
    assert isinstance(st, Stats) and len(st["per_step_iterations"]) == 12
    text = repr(st)
    assert "'per_step_iterations': <12 values>" in text
    assert "'steps': 12" in text and "'scheme': 'bdf3'" in text
    assert str(st) == text and len(text) < 2000
    full = dict(st)
    assert type(full) is dict and full["per_step_iterations"] == st["per_step_iterations"]
    doc = json.loads(json.dumps(run.to_json()))
    assert doc["stats"]["per_step_iterations"] == st["per_step_iterations"]
    assert doc["stats"]["unknowns"] == st["unknowns"]


def test_stats_repr_keeps_short_series():
    st = Stats({"events": [(1.0, "merge", 0.5)], "x": np.arange(11), "y": list(range(10))})
    assert repr(st) == (
        "{'events': [(1.0, 'merge', 0.5)], 'x': <11 values>, 'y': [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}"
    )
    assert len(dict(st)["x"]) == 11


def test_time_schemes_registry():
    assert set(fr.TIME_SCHEMES) == {"bdf2", "bdf3", "backward_euler"}
    assert not hasattr(fr, "SCHEMES")
    assert fr.MAX_STEPS == 200_000


def test_more_than_max_steps_is_an_input_error_naming_dt(prm):
    with pytest.raises(fr.InputError, match=r"^dt gives .* more than MAX_STEPS = 200000"):
        fr.solve(prm, 1.0, level=0, dt=1.0 / (fr.MAX_STEPS + 1))


def test_bdf3_plan_starts_on_bdf2_sub_steps_and_continues_from_three_levels():
    """BDF3 at dt reads T(3 dt), T(2 dt), T(dt) of the BDF2 start sub-steps (three step
    coefficients, as BDF2's plan); a start too short for its stencil restarts the count
    from T(dt); without a start the plain scheme climbs Euler, BDF2, BDF3."""
    from fem_reference.heat import START_SUBSTEPS as m
    from fem_reference.heat import step_plan

    dt = 0.5
    plan = step_plan("bdf3", 6, dt)
    coefficients = sorted({ps.rule.c for ps in plan})
    assert coefficients == pytest.approx([11 / (6 * dt), m / dt, 1.5 * m / dt])
    first = next(ps for ps in plan if ps.h == dt)
    assert first.output == 4 and first.history == (3 * m, 2 * m, m)
    assert first.rule.history == pytest.approx((3 / dt, -1.5 / dt, 1 / (3 * dt)))
    assert all(len(ps.rule.history) <= 2 for ps in plan if ps.h < dt)
    # coefficients of a BDF rule: c - sum(beta) = 0 (a constant is a steady state)
    assert first.rule.c == pytest.approx(sum(first.rule.history))
    short = step_plan("bdf3", 6, dt, start_steps=2)  # BDF2 from T(2 dt), T(dt), then BDF3
    assert [len(ps.rule.history) for ps in short if ps.h == dt] == [2, 3, 3, 3]
    assert [ps.history for ps in short if ps.h == dt][:2] == [(2 * m, m), (3 * m, 2 * m, m)]
    plain = step_plan("bdf3", 4, dt, start_steps=0)
    assert [len(ps.rule.history) for ps in plain] == [1, 2, 3, 3]
    assert [ps.history for ps in plain][2:] == [(2, 1, 0), (3, 2, 1)]


def test_default_step_follows_the_scheme(prm):
    """BDF3's default step (the default scheme) is twice BDF2's, at every level; every
    scheme has a default step and a stencil size."""
    from fem_reference import heat, inputs

    assert set(inputs.SCHEME_DT_LEVEL2) == set(fr.TIME_SCHEMES) == set(heat.STENCIL_LEVELS)

    assert fr.DEFAULT_SCHEME == "bdf3" and inputs.DT_LEVEL2 == 0.02
    for level in (0, 2, 3):
        d2, n2 = inputs.time_step(prm, 1.6 * prm.time_scale, level, None, "bdf2")
        d3, n3 = inputs.time_step(prm, 1.6 * prm.time_scale, level, None)
        assert d2 == pytest.approx(0.01 * prm.time_scale / 2 ** (level - 2))
        assert d3 == pytest.approx(2 * d2) and n3 == n2 // 2
