"""The fast CI subset of the hard cases (granpde.bench.cases).

Each case is solved on three grids (``case.cells``, x2, x4) with the suite's
tight tolerance; then: it converges (or, where the catalogue says so, stops
with a clear SteadyStateError), every state is physical (no NaN, T > 0,
0 < nu < nu_max), torque, inventory and energy balance close to tight
tolerances (and within what the remaining residual explains), and the
observed order of the inner-wall stress is ~2 where the case expects it.
Speed is never asserted.
"""

from __future__ import annotations

import functools
import math

import pytest

from granpde.bench import cases, suite

#: balance tolerances (relative); the torque spread is the solver residual times
#: rho nu V^2 / tau, up to ~1e-8 at the round-off floors of nearly jammed cells
RTOL = {"torque": 1e-7, "inventory": 1e-12, "mechanical_work": 1e-8, "thermal": 1e-9,
        "energy": 1e-8}
ROUNDOFF = 1e-11

#: (case, check) -> reason, for failures caused outside granpde.bench (strict xfail).
#: Empty now: dense_limit_wide was one, ("dense_limit_wide", "exact"), while the steady
#: solver's default floor_tol was 1e-3 -- it accepted stalled states 55 % (64 cells) and
#: 45 % (128 cells) off the exact tau_i; since floor_tol = 1e-6 it stops instead, and
#: test_against_exact_solution guards against the regression.
KNOWN: dict[tuple[str, str], str] = {}


@functools.cache
def result(name: str) -> suite.CaseResult:
    return suite.run_case(cases.get(name))


def _params(check: str, cases_=None):
    out = []
    for c in cases_ if cases_ is not None else cases.fast():
        marks = []
        if (c.name, check) in KNOWN:
            marks.append(pytest.mark.xfail(strict=True, reason=KNOWN[c.name, check]))
        out.append(pytest.param(c.name, id=c.name, marks=marks))
    return out


def test_fast_subset_covers_the_issue():
    names = {c.name for c in cases.fast()}
    assert {"near_jamming", "inelastic", "nearly_elastic", "speed_1e-3", "speed_1e2",
            "narrow_gap", "wide_gap", "friction_onset", "jj_specularity_1e-3",
            "jj_specularity_1", "divergence_beta_2.5", "pressure_dilute", "pressure_jammed",
            "spin_up"} <= names
    for c in cases.CASES.values():
        assert c.description
        assert "\n" not in c.description
        assert c.expect in ("converge", "converge_or_stop", "stop")


def test_unknown_case_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown hard case 'nope'; known: near_jamming"):
        cases.get("nope")


@pytest.mark.parametrize("name", _params("status"))
def test_converges_or_stops_clearly(name):
    case, r = cases.get(name), result(name)
    if case.expect == "converge":
        assert r.status == "converged", r.message
        assert len(r.cells) == (1 if case.transient else 3)
    elif case.expect == "stop":
        assert r.status == "stopped", f"expected a SteadyStateError, got {r.status}"
    else:
        assert r.status in ("converged", "stopped"), r.message
    if r.status == "stopped":
        # the message names the residual, the field and the cell that fail
        assert "residual" in r.message
        assert any(f in r.message for f in ("u_theta", "temperature", "nu"))
        assert "cell" in r.message


@pytest.mark.parametrize("name", _params("physical"))
def test_states_are_physical(name):
    r = result(name)
    for grid, checks in zip(r.cells, r.physical, strict=False):
        assert all(checks.values()), f"{grid} cells: {checks}"


@pytest.mark.parametrize("name", _params("conservation"))
def test_conservation(name):
    r = result(name)
    if not r.balances:
        pytest.skip(f"no steady state to check ({r.status})")
    for grid, b in zip(r.cells, r.balances, strict=False):
        for key, rtol in RTOL.items():
            value = b.get(key)
            if value is None:  # inventory of a pressure-confined cell
                continue
            assert value <= rtol, f"{grid} cells: {key} balance off by {value:.2e}"
            bound = b[f"{key}_residual_bound"]
            # the kernel is conservative: the mismatch is what the residual explains
            assert value <= bound * (1.0 + 1e-6) + ROUNDOFF, (
                f"{grid} cells: {key} mismatch {value:.2e} > residual bound {bound:.2e}")


@pytest.mark.parametrize(
    "name", _params("order", [c for c in cases.fast() if c.order]))
def test_observed_order_is_two(name):
    r = result(name)
    if r.status != "converged":
        pytest.skip(r.message)
    assert math.isfinite(r.order)
    assert abs(r.order - 2.0) < 0.3, f"observed order {r.order:.3f} on {r.cells} cells"


@pytest.mark.parametrize(
    "name", _params("exact", [c for c in cases.fast() if c.tau_exact is not None]))
def test_against_exact_solution(name):
    r = result(name)
    if r.status != "converged":
        pytest.skip(r.message)
    # coarsest grid first: second order gives ~1e-3 at 64 cells
    for grid, err in zip(r.cells, r.extra["exact_error"], strict=True):
        assert err < 1e-2, f"{grid} cells: tau_i off the exact solution by {err:.2e}"


def test_spin_up_reaches_the_steady_state():
    r = result("spin_up")
    assert r.status == "converged", r.message
    assert r.extra["stop_reason"] == "Reached stationary state"
    assert r.extra["tau_vs_steady"] < 1e-6
    assert r.extra["temperature_vs_steady"] < 1e-5
    # the implicit stepper conserves the solids inventory to round-off
    assert r.balances[0]["inventory"] < 1e-13


@pytest.mark.parametrize(("order", "cells", "low", "high"), [(4, None, 3.5, 4.5),
                                                           (6, None, 5.5, 7.5)])
def test_high_orders_on_a_hard_case_and_not_on_friction(order, cells, low, high):
    # T falls 4 decades across the gap
    r = suite.run_high_order(cases.get("inelastic"), order, cells=cells)
    assert r["status"] == "converged", r["message"]
    assert low < r["order"] < high
    assert r["physical"]
    assert r["torque"] < 1e-9
    friction = next(c for c in cases.CASES.values() if c.family == "ktgf_friction")
    assert suite.run_high_order(friction, order) == {"status": "n/a"}
