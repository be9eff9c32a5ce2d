"""The exact solutions of granpde.bench.exact against the finite-volume solver."""

from __future__ import annotations

import numpy as np
import pytest

from granpde.analysis.couette import solve_couette
from granpde.bench import conservation, exact


def _errors(case, sizes):
    out = []
    for n in sizes:
        sol = solve_couette(case.scene(n))
        out.append(abs(sol.shear_stress_inner / case.tau_inner - 1.0))
    return np.array(out)


def test_newtonian_converges_at_second_order():
    err = _errors(exact.newtonian(), (32, 64, 128))
    assert err[0] < 1e-3
    assert np.log2(err[:-1] / err[1:]) == pytest.approx([2.0, 2.0], abs=0.05)


def test_homogeneous_shear_is_reproduced_to_the_curvature():
    case = exact.homogeneous()
    sol = solve_couette(case.scene(16))
    assert abs(sol.shear_stress_inner / case.tau_inner - 1.0) < 5 * case.floor
    t_exact = case.profiles(sol.r)["temperature"]
    assert np.max(np.abs(sol.temperature / t_exact - 1.0)) < 1e-6


def test_dense_limit_band():
    case = exact.dense_limit()
    err = _errors(case, (64, 128))
    assert err[0] < 1e-3
    assert 1.7 < np.log2(err[0] / err[1]) < 2.3
    sol = solve_couette(case.scene(128))
    w_exact = np.sqrt(case.profiles(sol.r)["temperature"])
    assert np.max(np.abs(np.sqrt(sol.temperature) / w_exact - 1.0)) < 1e-3
    assert conservation.check_all(sol)["energy"].relative_error < 1e-10
