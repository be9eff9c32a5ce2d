"""The fourth- and sixth-order discretisations (granpde.pdes.couette_high_order): their
stencils and quadrature, observed order against exact solutions and on shared scenes,
conservation, and the errors they raise."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from granpde.analysis.couette import solve_couette
from granpde.bench import exact
from granpde.pdes import couette_high_order as cf
from granpde.solvers.steady import solve_steady
from granpde.testing.strategies import log_uniform

from . import SCENES, scene

# two structures that together take every wall, temperature and confinement branch:
# JJ slip and JJ temperature on both walls with the fill and the centrifugal term; a
# no-slip wall at fixed temperature, a JJ-slip adiabatic counter-rotating wall, an outlet
BRANCHES = ("ktgf/jj/jj/fill/centrifugal",
            "divergence/fixed|jj-adiabatic/pressure/centrifugal/counter")


def test_interior_stencils_are_the_classical_ones():
    st = cf.stencils(4)
    for weights, scale, want in ((st.v_face, 16, [-1, 9, 9, -1]),
                                 (st.d_face, 24, [1, -27, 27, -1])):
        np.testing.assert_allclose(weights * scale, want, atol=1e-12)
    st6 = cf.stencils(6)
    np.testing.assert_allclose(st6.v_face * 256, [3, -25, 150, 150, -25, 3], atol=1e-10)
    np.testing.assert_allclose(st6.d_face * 1920, [-9, 125, -2250, 2250, -125, 9], atol=1e-9)
    for order in cf.HIGH_ORDERS:
        s = cf.stencils(order)
        assert s.gauss_weights.sum() == pytest.approx(1.0)
        assert s.gauss.size == order // 2


@pytest.mark.parametrize("order", cf.HIGH_ORDERS)
@given(data=st.data())
def test_wall_and_gauss_stencils_are_exact_for_polynomials_of_the_order(order, data):
    coeffs = data.draw(st.lists(st.floats(-3.0, 3.0), min_size=order + 1, max_size=order + 1))
    poly = np.polynomial.Polynomial(coeffs)
    s = cf.stencils(order)
    near = poly(s.near)
    for k in range(order // 2):  # faces next to the inner wall, at k cell widths
        assert s.d_near[k] @ near == pytest.approx(poly.deriv()(k), abs=1e-9)
        if k:
            assert s.v_near[k] @ near == pytest.approx(poly(k), abs=1e-9)
        for g, x in enumerate(k + 0.5 + s.gauss):  # Gauss points of the cells near the wall
            assert s.gv_near[k, g] @ near == pytest.approx(poly(x), abs=1e-9)
            assert s.gd_near[k, g] @ near == pytest.approx(poly.deriv()(x), abs=1e-9)
    cell = poly(np.arange(-(order // 2), order // 2 + 1))  # an inner cell's window
    for g, x in enumerate(s.gauss):
        assert s.gv[g] @ cell == pytest.approx(poly(x), abs=1e-9)
        assert s.gd[g] @ cell == pytest.approx(poly.deriv()(x), abs=1e-9)
    lower = np.polynomial.Polynomial(coeffs[:order])
    assert s.extrapolate @ lower(s.near[1:]) == pytest.approx(lower(0.0), abs=1e-9)


@pytest.mark.parametrize("order", cf.HIGH_ORDERS)
@given(data=st.data(), cells=st.integers(12, 40), h=log_uniform(1e-3, 1.0))
def test_stencil_sweeps_are_exact_for_polynomials_on_a_grid(order, data, cells, h):
    """face_values, face_slopes and gauss_values on the extended points (walls at 0 and
    cells, cell j at j + 1/2, in units of h) of a polynomial of degree order - 1."""
    coeffs = data.draw(st.lists(st.floats(-2.0, 2.0), min_size=order, max_size=order))
    poly = np.polynomial.Polynomial(coeffs)
    x = np.concatenate([[0.0], np.arange(cells) + 0.5, [cells]])
    s = cf.stencils(order)
    faces, slopes = np.full(cells + 1, np.nan), np.empty(cells + 1)
    cf.face_values(poly(x), s.v_near, s.v_face, faces)
    cf.face_slopes(poly(x), h, s.d_near, s.d_face, slopes)
    k = np.arange(cells + 1.0)
    np.testing.assert_allclose(faces[1:-1], poly(k[1:-1]), atol=1e-8)
    np.testing.assert_allclose(slopes * h, poly.deriv()(k), atol=1e-8)
    at = (np.arange(cells) + 0.5)[:, None] + s.gauss[None, :]
    values, derivs = np.empty((cells, order // 2)), np.empty((cells, order // 2))
    cf.gauss_values(poly(x), s.gv_near, s.gv, False, values)
    cf.gauss_values(poly(x), s.gd_near, s.gd, True, derivs)
    np.testing.assert_allclose(values, poly(at), atol=1e-8)
    np.testing.assert_allclose(derivs, poly.deriv()(at), atol=1e-8)


def test_stencils_refuse_other_orders_and_too_few_cells():
    with pytest.raises(ValueError, match="order must be one of"):
        cf.stencils(8)
    with pytest.raises(ValueError, match="needs cells >= 12"):
        solve_couette(scene("ktgf", cells=10), order=6, coarsest=None)


@pytest.mark.parametrize("order", cf.HIGH_ORDERS)
@given(log_uniform(1e-3, 1.0), log_uniform(1e-3, 0.5), st.integers(12, 200),
       st.lists(st.floats(-1.0, 1.0), min_size=5, max_size=5))
def test_fill_weights_integrate_polynomial_fractions_exactly(order, r_in, gap, cells, c):
    s = scene("ktgf", r_inner=r_in, r_outer=r_in + gap, cells=cells, diameter=gap / 10)
    x = (np.arange(cells) + 0.5) / cells  # nu(r) of degree order - 2 in (r - r_in)/gap
    coef = [0.3] + [0.05 * v for v in c[:order - 2]]
    nu = sum(ck * x**k for k, ck in enumerate(coef))
    # mean of nu over the annulus, exactly: int nu r dr / int r dr, r = r_in + gap x
    integral = gap * sum(ck * (r_in / (k + 1) + gap / (k + 2)) for k, ck in enumerate(coef))
    mean = integral / (0.5 * ((r_in + gap) ** 2 - r_in**2))
    assert cf.fill_weights(s, order) @ nu == pytest.approx(mean, rel=1e-12)


def _values(make, sizes, order=4, attr="shear_stress_inner"):
    return np.array([getattr(solve_couette(make(n), order=order), attr) for n in sizes])


def _orders(err, sizes):
    err, sizes = np.asarray(err), np.asarray(sizes, dtype=float)
    return np.log(err[:-1] / err[1:]) / np.log(sizes[1:] / sizes[:-1])


@pytest.mark.parametrize(("order", "sizes", "first", "low", "high"),
                         [(4, (32, 64, 128), 1e-7, 3.7, 5.0),
                          (6, (12, 16, 24), 1e-6, 5.3, 7.0)])
def test_newtonian_converges_at_the_order(order, sizes, first, low, high):
    case = exact.newtonian()
    err = np.abs(_values(case.scene, sizes, order) / case.tau_inner - 1.0)
    assert err[0] < first
    assert np.all((_orders(err, sizes) > low) & (_orders(err, sizes) < high))


def test_dense_limit_band_at_high_order_beats_second_order_by_far():
    case = exact.dense_limit()
    err4 = np.abs(_values(case.scene, (32, 64, 128)) / case.tau_inner - 1.0)
    err2 = abs(solve_couette(case.scene(128)).shear_stress_inner / case.tau_inner - 1.0)
    assert err4[0] < 2e-5
    assert err4[1] < err4[0] / 16
    assert err4[2] < max(10 * case.floor, 1e-3 * err2)  # at the curvature floor
    err6 = abs(_values(case.scene, (64,), 6)[0] / case.tau_inner - 1.0)
    assert err6 < min(10 * case.floor, err4[1] / 10)


@pytest.mark.parametrize("name", BRANCHES)
@pytest.mark.parametrize(("order", "sizes", "low", "high"),
                         [(4, (128, 256, 512), 3.5, 5.0), (6, (64, 128, 256), 4.8, 7.0)])
def test_every_wall_branch_converges_at_the_order(name, order, sizes, low, high):
    sols = [solve_couette(SCENES[name].with_(cells=n), order=order) for n in sizes]
    tau = np.array([s.shear_stress_inner for s in sols])
    d = np.diff(tau)
    assert low < np.log2(abs(d[0] / d[1])) < high
    fine = sols[-1]
    torque = fine.faces["torque"]
    assert np.ptp(torque) < 1e-10 * abs(torque[0])  # conservative: one torque, to the tol
    if fine.scene.fill is not None:
        assert fine.inventory() == pytest.approx(fine.scene.fill, abs=1e-13)
    assert np.all(fine.temperature > 0)
    assert np.all(fine.nu < fine.scene.model.nu_max)
    ext = fine.extrapolated()
    assert low < ext["order"] < high
    assert abs(ext["value"] - tau[-1]) < abs(d[-1])


@pytest.mark.parametrize("order", cf.HIGH_ORDERS)
def test_high_order_warm_start_and_sequence_agree(order):
    s = SCENES[BRANCHES[0]].with_(cells=64)
    cold = solve_couette(s, order=order)
    warm = solve_couette(s.with_(wall_speed=1.05), initial=cold, order=order)
    back = solve_couette(s, initial=warm, order=order)
    assert back.result.iterations <= 4
    assert back.shear_stress_inner == pytest.approx(cold.shear_stress_inner, rel=1e-10)
    one_grid = solve_couette(s, order=order, coarsest=None)
    assert one_grid.shear_stress_inner == pytest.approx(cold.shear_stress_inner, rel=1e-10)


def test_high_order_solves_converge_below_the_tolerance():
    """The high-order stage takes its residual 100x below tol (not below its round-off
    floor), so the state's own error stays far below the discretisation's."""
    s = SCENES["ktgf/no-slip/adiabatic/fill"].with_(cells=128)
    sol = solve_couette(s, order=6)
    assert sol.result.residual < 1e-10
    tight = solve_couette(s, order=6, tol=1e-11)
    assert sol.shear_stress_inner == pytest.approx(tight.shear_stress_inner, rel=3e-13)


@pytest.mark.parametrize("order", [3, 4.0001, "4", 8])
def test_unknown_orders_raise_clear_errors(order):
    with pytest.raises(ValueError, match="order must be one of"):
        solve_couette(SCENES[BRANCHES[0]], order=order)


@pytest.mark.parametrize("order", cf.HIGH_ORDERS)
def test_high_orders_refuse_friction_and_foreign_pdes(order):
    with pytest.raises(ValueError, match=f"order={order} is not available for models with "
                                         "frictional stress"):
        solve_couette(SCENES["friction/no-slip/adiabatic/fill"], order=order)
    from pde import DiffusionPDE, ScalarField, UnitGrid

    state = ScalarField.random_uniform(UnitGrid([8]))
    with pytest.raises(ValueError, match="high_order_kernel"):
        solve_steady(DiffusionPDE(), state, order=order)
