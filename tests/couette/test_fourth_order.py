"""The fourth-order discretisation (granpde.pdes.couette_fourth): its stencils and
quadrature, observed order against exact solutions and on shared scenes, conservation,
and the errors it raises."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from granpde.analysis.couette import solve_couette
from granpde.bench import exact
from granpde.pdes import couette_fourth as cf
from granpde.solvers.steady import solve_steady
from granpde.testing.strategies import log_uniform

from . import SCENES, scene

# two structures that together take every wall, temperature and confinement branch:
# JJ slip and JJ temperature on both walls with the fill and the centrifugal term; a
# no-slip wall at fixed temperature, a JJ-slip adiabatic counter-rotating wall, an outlet
BRANCHES = ("ktgf/jj/jj/fill/centrifugal",
            "divergence/fixed|jj-adiabatic/pressure/centrifugal/counter")


def test_interior_stencils_are_the_classical_ones():
    for weights, scale, want in ((cf.V_FACE, 16, [-1, 9, 9, -1]),
                                 (cf.D_FACE, 24, [1, -27, 27, -1]),
                                 (cf.D_CELL, 12, [1, -8, 0, 8, -1])):
        np.testing.assert_allclose(weights * scale, want, atol=1e-12)


NEAR = np.array([0.0, 0.5, 1.5, 2.5, 3.5])
FIVE = {"D_WALL": (0.0, 1), "V_FACE1": (1.0, 0), "D_FACE1": (1.0, 1), "D_CELL0": (0.5, 1),
        "D_CELL1": (1.5, 1), "D_CELL2": (2.5, 1)}


@given(st.lists(st.floats(-3.0, 3.0), min_size=5, max_size=5))
def test_wall_stencils_are_exact_for_quartics(coeffs):
    poly = np.polynomial.Polynomial(coeffs)
    for name, (x0, derivative) in FIVE.items():
        want = poly.deriv(derivative)(x0)
        assert getattr(cf, name) @ poly(NEAR) == pytest.approx(want, abs=1e-10), name
    cubic = np.polynomial.Polynomial(coeffs[:4])
    assert cf.EXTRAPOLATE @ cubic(NEAR[1:]) == pytest.approx(cubic(0.0), abs=1e-10)
    assert cf.S2_END @ cubic(NEAR[:4]) == pytest.approx(cubic.deriv(2)(0.5), abs=1e-10)


@given(log_uniform(1e-3, 1.0), log_uniform(1e-3, 0.5), st.integers(8, 200),
       st.floats(0.1, 0.4), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_fill_weights_integrate_quadratic_fractions_exactly(r_in, gap, cells, a, b, c):
    s = scene("ktgf", r_inner=r_in, r_outer=r_in + gap, cells=cells)
    x = (np.arange(cells) + 0.5) / cells  # nu(r) quadratic in (r - r_in)/gap
    nu = a + 0.1 * b * x + 0.1 * c * x**2
    # mean of nu over the annulus, exactly: int nu r dr / int r dr, r = r_in + gap x
    coef = (a, 0.1 * b, 0.1 * c)
    integral = gap * sum(ck * (r_in / (k + 1) + gap / (k + 2)) for k, ck in enumerate(coef))
    mean = integral / (0.5 * ((r_in + gap) ** 2 - r_in**2))
    assert cf.fill_weights(s) @ nu == pytest.approx(mean, rel=1e-12)


def _values(make, sizes, order=4, attr="shear_stress_inner"):
    return np.array([getattr(solve_couette(make(n), order=order), attr) for n in sizes])


def test_newtonian_converges_at_fourth_order():
    case = exact.newtonian()
    err = np.abs(_values(case.scene, (32, 64, 128)) / case.tau_inner - 1.0)
    assert err[0] < 1e-7
    assert np.all((np.log2(err[:-1] / err[1:]) > 3.7) & (np.log2(err[:-1] / err[1:]) < 5.0))


def test_dense_limit_band_at_fourth_order_beats_second_order_by_far():
    case = exact.dense_limit()
    err4 = np.abs(_values(case.scene, (64, 128)) / case.tau_inner - 1.0)
    err2 = abs(solve_couette(case.scene(128)).shear_stress_inner / case.tau_inner - 1.0)
    assert err4[0] < 2e-6
    assert err4[1] < max(10 * case.floor, 1e-3 * err2)  # at the curvature floor
    assert err4[1] < err4[0] / 16


@pytest.mark.parametrize("name", BRANCHES)
def test_every_wall_branch_converges_at_fourth_order(name):
    sizes = (128, 256, 512)
    sols = [solve_couette(SCENES[name].with_(cells=n), order=4) for n in sizes]
    tau = np.array([s.shear_stress_inner for s in sols])
    d = np.diff(tau)
    assert 3.5 < np.log2(abs(d[0] / d[1])) < 5.0
    fine = sols[-1]
    torque = fine.faces["torque"]
    assert np.ptp(torque) < 1e-7 * abs(torque[0])  # conservative: one torque, to the tol
    if fine.scene.fill is not None:
        assert fine.inventory() == pytest.approx(fine.scene.fill, abs=1e-13)
    assert np.all(fine.temperature > 0)
    assert np.all(fine.nu < fine.scene.model.nu_max)
    ext = fine.extrapolated()
    assert 3.5 < ext["order"] < 5.0
    assert abs(ext["value"] - tau[-1]) < abs(d[-1])


def test_fourth_order_warm_start_and_sequence_agree():
    s = SCENES[BRANCHES[0]].with_(cells=64)
    cold = solve_couette(s, order=4)
    warm = solve_couette(s.with_(wall_speed=1.05), initial=cold, order=4)
    back = solve_couette(s, initial=warm, order=4)
    assert back.result.iterations <= 3
    assert back.shear_stress_inner == pytest.approx(cold.shear_stress_inner, rel=1e-9)
    one_grid = solve_couette(s, order=4, coarsest=None)
    assert one_grid.shear_stress_inner == pytest.approx(cold.shear_stress_inner, rel=1e-9)


@pytest.mark.parametrize("order", [3, 4.0001, "4"])
def test_unknown_orders_raise_clear_errors(order):
    with pytest.raises(ValueError, match="order must be one of"):
        solve_couette(SCENES[BRANCHES[0]], order=order)


def test_fourth_order_refuses_friction_and_foreign_pdes():
    with pytest.raises(ValueError, match="frictional stress"):
        solve_couette(SCENES["friction/no-slip/adiabatic/fill"], order=4)
    from pde import DiffusionPDE, ScalarField, UnitGrid

    state = ScalarField.random_uniform(UnitGrid([8]))
    with pytest.raises(ValueError, match="high_order_kernel"):
        solve_steady(DiffusionPDE(), state, order=4)
