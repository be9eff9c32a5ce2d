"""Richardson extrapolation: the formula on exact error expansions, and on the grid sequence
of a Couette solve against exact solutions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from granpde.analysis.couette import solve_couette
from granpde.analysis.richardson import richardson
from granpde.bench import exact


@given(st.floats(-10, 10), st.floats(-5, 5).filter(lambda c: abs(c) > 1e-3),
       st.floats(1.2, 2.8))
def test_three_grids_recover_value_and_order(value, coeff, order):
    h = np.array([1.0, 0.5, 0.25])
    ext = richardson(value + coeff * h**order, [16, 32, 64])
    assert ext["order"] == pytest.approx(order, rel=1e-6)
    assert ext["value"] == pytest.approx(value, abs=1e-9 * (1 + abs(coeff)))


@pytest.mark.parametrize("noise", [(1e-13, -2e-13), (3e-13, 2.9e-13), (-1e-13, 4e-13)])
def test_round_off_values_get_at_least_their_last_difference_as_uncertainty(noise):
    # values that differ by noise show no order near the formal one
    vals = [264.0, 264.0 + noise[0], 264.0 + noise[1]]
    ext = richardson(vals, [256, 512, 1024], formal=6)
    assert not abs(ext["order"] - 6.0) < 1.0
    assert ext["uncertainty"] >= abs(vals[2] - vals[1])


def test_two_grids_assume_second_order():
    ext = richardson([3.0 + 0.7, 3.0 + 0.7 / 4], [32, 64])
    assert np.isnan(ext["order"])
    assert ext["value"] == pytest.approx(3.0)
    assert ext["uncertainty"] == pytest.approx(0.7 * (1 - 1 / 4) / 4 / 3)


@pytest.mark.parametrize(("values", "cells", "match"), [
    ([1.0], [16], "two or three"),
    ([1.0, 2.0], [16], "two or three"),
    ([1.0, 2.0], [16, 48], "double"),
])
def test_bad_input_is_refused(values, cells, match):
    with pytest.raises(ValueError, match=match):
        richardson(values, cells)


def test_sequence_extrapolation_beats_the_fine_grid_on_the_newtonian_cell():
    case = exact.newtonian()
    sol = solve_couette(case.scene(128))
    assert [c.scene.cells for c in sol.coarser()] == [32, 64]
    err_fine = abs(sol.shear_stress_inner / case.tau_inner - 1.0)
    ext = sol.extrapolated()
    err_ext = abs(ext["value"] / case.tau_inner - 1.0)
    assert ext["cells"] == [32, 64, 128]
    assert ext["order"] == pytest.approx(2.0, abs=0.05)
    assert err_ext < 0.05 * err_fine
    assert abs(ext["value"] - case.tau_inner) <= ext["uncertainty"] + 1e-12 * case.tau_inner


def test_sequence_extrapolation_on_the_dense_limit_band():
    """The band needs ~128 cells to be asymptotic (observed order 1.55, 1.82, 1.92 on the
    sequences ending at 128, 256, 512 cells)."""
    case = exact.dense_limit()
    sol = solve_couette(case.scene(512))
    ext = sol.extrapolated()
    assert 1.8 < ext["order"] < 2.1
    err_fine = abs(sol.shear_stress_inner / case.tau_inner - 1.0)
    err_ext = abs(ext["value"] / case.tau_inner - 1.0)
    assert err_ext < 0.1 * err_fine
    assert abs(ext["value"] - case.tau_inner) <= ext["uncertainty"]


def test_coarse_levels_are_converged_solutions_of_their_grids():
    case = exact.newtonian()
    sol = solve_couette(case.scene(64))
    (coarse,) = sol.coarser()
    direct = solve_couette(case.scene(32), coarsest=None)
    assert coarse.shear_stress_inner == pytest.approx(direct.shear_stress_inner, rel=1e-9)


def test_extrapolation_needs_a_sequence():
    sol = solve_couette(exact.newtonian().scene(64), coarsest=None)
    assert sol.coarser() == []
    with pytest.raises(ValueError, match="coarser grids"):
        sol.extrapolated()
    with pytest.raises(ValueError, match="quantity must be one of"):
        sol.extrapolated("nu")
