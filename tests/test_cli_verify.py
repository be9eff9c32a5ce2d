"""The checks of a Couette result before it is reported (granpde.analysis.verify): they pass
on converged solutions of every family, confinement, wall kind and order, and each one
fails when its own quantity is wrong."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from couette import SCENES  # shared structures: their kernels compile once per test run

from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.analysis.verify import (
    FILL_TOL,
    TORQUE_FLOOR,
    Verification,
    verify_couette,
)
from granpde.scenes.couette import Couette
from granpde.solvers.mu_i_couette import MuICouetteError

SOLVED = {
    "divergence fill": (SCENES["divergence/no-slip/adiabatic/fill"], {}),
    "divergence fill order 6": (SCENES["divergence/no-slip/adiabatic/fill"], {"order": 6}),
    "divergence pressure centrifugal counter-rotating": (
        SCENES["divergence/fixed|jj-adiabatic/pressure/centrifugal/counter"], {}),
    "ktgf fill, Johnson-Jackson walls": (SCENES["ktgf/jj/jj/fill/centrifugal"], {}),
    "mu_i pressure": (Couette(models.mu_i(), 0.05, 0.07, 0.1, 2e-3, 2500.0, pressure=100.0,
                              cells=64), {}),
    "mu_i fill": (Couette(models.mu_i(), 0.05, 0.07, 0.1, 2e-3, 2500.0, fill=0.6, cells=64), {}),
}


@pytest.fixture(scope="module")
def solutions():
    return {name: solve_couette(scene, **options) for name, (scene, options) in SOLVED.items()}


@pytest.mark.parametrize("name", SOLVED)
def test_converged_solutions_pass(solutions, name):
    check = verify_couette(solutions[name])
    assert check.passed, check.summary()
    names = {c.name for c in check.checks}
    assert {"finite", "fraction"} <= names
    assert ("fill" in names) != ("pressure" in names)
    assert ("torque" in names) == (SOLVED[name][0].model.family != "mu_i")


class Proxy(SimpleNamespace):
    """A solution's public attributes, some replaced."""

    def inventory(self):
        return self._inventory


def proxy(sol, **changes) -> Proxy:
    fields = dict(scene=sol.scene, u_theta=sol.u_theta, temperature=sol.temperature, nu=sol.nu,
                  pressure=sol.pressure, shear_rate=sol.shear_rate, _inventory=sol.inventory())
    if hasattr(sol, "faces"):
        fields.update(faces=dict(sol.faces), result=sol.result)
    fields.update(changes)
    return Proxy(**fields)


def failed(check: Verification) -> set[str]:
    assert not check.passed
    assert "FAILED" in check.summary()
    return {c.name for c in check.failures}


def test_each_check_fails_on_its_own_quantity(solutions):
    sol = solutions["divergence fill"]
    assert verify_couette(proxy(sol)).passed  # the proxy itself changes nothing
    nan_u = sol.u_theta.copy()
    nan_u[3] = math.nan
    assert failed(verify_couette(proxy(sol, u_theta=nan_u))) == {"finite"}
    assert failed(verify_couette(proxy(sol, nu=np.where(np.arange(64) == 0, 0.63,
                                                        sol.nu)))) == {"fraction"}
    assert failed(verify_couette(proxy(sol, _inventory=0.55 + 10 * FILL_TOL))) == {"fill"}
    torque = dict(sol.faces)
    torque["torque"] = sol.faces["torque"] * (1 + 10 * TORQUE_FLOOR * np.linspace(0, 1, 65))
    assert failed(verify_couette(proxy(sol, faces=torque))) == {"torque"}
    stale = dataclasses.replace(sol.result, residual=46.0)  # tol = inf returned the guess
    assert failed(verify_couette(proxy(sol, result=stale))) == {"residual"}
    assert failed(verify_couette(proxy(sol, result=stale), tol=math.inf)) == {"residual"}
    p_sol = solutions["divergence pressure centrifugal counter-rotating"]
    assert failed(verify_couette(proxy(p_sol, pressure=p_sol.pressure * 1.05))) == {"pressure"}


def test_mu_i_checks(solutions):
    sol = solutions["mu_i fill"]
    assert np.any(sol.nu == sol.scene.model.nu_max)  # a static zone: nu_max where at rest
    moving = sol.shear_rate != 0
    assert failed(verify_couette(proxy(sol, nu=np.where(moving, sol.scene.model.nu_max,
                                                        sol.nu)))) >= {"fraction"}
    assert failed(verify_couette(proxy(sol, shear_rate=sol.shear_rate * 1.001))) == \
        {"dilatancy"}
    # the known wrong answer: the root search ends at a fill far from the one asked; a
    # solver that answers must answer right, or its answer must fail the check
    wrong = Couette(models.mu_i(dilatancy=0.06), r_inner=0.045, r_outer=0.115,
                    wall_speed=0.04, diameter=4e-3, density=2500.0, fill=0.29, cells=64)
    try:
        result = solve_couette(wrong)
    except MuICouetteError:
        return
    check = verify_couette(result)
    assert check.passed == (abs(result.inventory() - 0.29) <= FILL_TOL), check.summary()
