"""The nonlocal Couette reference solution: convergence, a second method, and its limits."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_bvp

from granpde.bench.nonlocal_couette import (
    NonlocalCouetteCell,
    local_couette,
    solve_nonlocal_couette,
)

HENANN = NonlocalCouetteCell()
#: a wide band inside the gap: q = mu_w / mu_s = 1.3 for the local law, r_c = 68.4 mm
WIDE = HENANN.with_(omega=1.55)
#: the local band fills the gap
FULL = HENANN.with_(omega=20.0)


@pytest.fixture(scope="module")
def reference():
    return solve_nonlocal_couette(points=64)


def max_omega_difference(solution, other, radii):
    return np.max(np.abs(solution.profiles(radii)["omega"] - other)) / solution.cell.omega


def test_collocation_converges_spectrally_and_the_estimate_bounds_the_error(reference):
    radii = np.linspace(HENANN.inner_radius, HENANN.outer_radius, 501)
    exact = reference.profiles(radii)["omega"]
    points = np.array([12, 14, 16, 18, 20])
    errors, estimates = [], []
    for n in points:
        solution = solve_nonlocal_couette(points=int(n))
        errors.append(max_omega_difference(solution, exact, radii))
        estimates.append(solution.error)
    errors = np.array(errors)
    # exponential convergence: log error falls by more than 0.8 per added point
    rate = -np.polyfit(points, np.log(errors), 1)[0]
    assert rate > 0.8, (rate, errors)
    assert errors[-1] < 1e-9
    assert np.all(errors <= np.array(estimates))
    assert reference.error < 1e-9
    assert reference.torque_error < 1e-10


def test_reference_cell_is_consistent(reference):
    cell, sol = HENANN, reference
    assert sol.omega[0] == pytest.approx(cell.omega, rel=1e-12)
    assert abs(sol.omega[-1]) <= 1e-14 * cell.omega
    assert np.all(np.diff(sol.omega) < 0)
    np.testing.assert_allclose(sol.u_theta, sol.r * sol.omega, rtol=1e-15)
    np.testing.assert_allclose(sol.mu, sol.wall_stress_ratio * (cell.inner_radius / sol.r) ** 2,
                               rtol=1e-14)
    assert sol.torque == pytest.approx(
        2 * math.pi * cell.inner_radius**2 * sol.wall_stress_ratio * cell.pressure, rel=1e-15)
    assert sol.band_edge == pytest.approx(
        cell.inner_radius * math.sqrt(sol.wall_stress_ratio / cell.mu_s), rel=1e-15)
    assert sol.band_edge in sol.r
    assert cell.inner_radius < sol.radius_at(0.5) < sol.radius_at(0.1) < cell.outer_radius
    # the fluidity spreads out of the thin local band, so the wall needs more stress than
    # the local law (a stronger, thinner band)
    assert sol.wall_stress_ratio > local_couette(cell).wall_stress_ratio


@pytest.mark.parametrize("cell", [HENANN, WIDE], ids=["henann", "wide"])
def test_agrees_with_solve_bvp(cell):
    # a second method: 4th-order collocation of (g, r g', omega) with mu_w as unknown
    # parameter (no shooting), on x = (r - R_i) / d with adaptive mesh refinement
    reference = solve_nonlocal_couette(cell, points=48)
    d, speed = cell.diameter, cell.velocity_scale

    def rhs(x, y, p):
        r = cell.inner_radius + d * x
        mu = p[0] * (cell.inner_radius / r) ** 2
        g_loc = np.where(mu > cell.mu_s, (1 - cell.mu_s / mu) / cell.b, 0.0)
        m = np.abs(mu - cell.mu_s)
        return np.vstack([y[1] * d / r, (r / d) * m * (y[0] - g_loc) / cell.A**2,
                          -speed * y[0] * mu / (r * cell.omega)])

    def bc(ya, yb, p):
        return np.array([ya[1], yb[1], ya[2] - 1.0, yb[2]])

    length = (cell.outer_radius - cell.inner_radius) / d
    x = np.linspace(0.0, length, 200)
    guess = np.vstack([1e-3 * np.exp(-x / 3), -0.02 * np.exp(-x / 3), np.exp(-x / 2)])
    bvp = solve_bvp(rhs, bc, x, guess, p=[1.05 * cell.mu_s], tol=1e-8, max_nodes=20000)
    assert bvp.status == 0, bvp.message
    assert bvp.p[0] == pytest.approx(reference.wall_stress_ratio, rel=1e-10)
    profiles = reference.profiles(cell.inner_radius + d * bvp.x)
    np.testing.assert_allclose(bvp.y[2], profiles["omega"] / cell.omega, rtol=0, atol=1e-8)
    g = bvp.y[0] * speed / d
    assert np.max(np.abs(g - profiles["fluidity"])) <= 1e-8 * np.max(g)


@pytest.mark.parametrize("cell", [HENANN, WIDE], ids=["henann", "wide"])
def test_zero_flux_balance(cell):
    # integrating the fluidity equation with g' = 0 at both walls:
    # integral of m(mu) (g - g_loc) r dr = 0, by quadrature of the interpolant
    sol = solve_nonlocal_couette(cell, points=48)

    def integrand(r, local=False):
        pr = sol.profiles(np.array([r]))
        mu = pr["mu"][0]
        g_loc = max(0.0, (1 - cell.mu_s / mu) / cell.b) * cell.velocity_scale / cell.diameter
        return abs(mu - cell.mu_s) * ((0.0 if local else pr["fluidity"][0]) - g_loc) * r

    limits = (cell.inner_radius, cell.outer_radius)
    opts = dict(points=[sol.band_edge], limit=200, epsrel=1e-12)
    scale = quad(lambda r: -integrand(r, local=True), *limits, epsabs=0.0, **opts)[0]
    balance = quad(integrand, *limits, epsabs=1e-12 * scale, **opts)[0]
    assert abs(balance) <= 1e-9 * scale


def local_omega_by_quadrature(cell, mu_w, r):
    """omega(r) of the local law mu = mu_s + b I, integrating I / r numerically."""

    def rate_over_r(x):
        mu = mu_w * (cell.inner_radius / x) ** 2
        return max(0.0, mu - cell.mu_s) / cell.b * cell.velocity_scale / cell.diameter / x

    edge = min(cell.outer_radius, cell.inner_radius * math.sqrt(mu_w / cell.mu_s))
    return quad(rate_over_r, r, max(r, edge), epsabs=0.0, epsrel=1e-13)[0]


@pytest.mark.parametrize("cell", [HENANN, WIDE, FULL], ids=["henann", "wide", "full"])
def test_local_closed_form_against_quadrature(cell):
    local = local_couette(cell)
    assert local_omega_by_quadrature(cell, local.wall_stress_ratio,
                                     cell.inner_radius) == pytest.approx(cell.omega, rel=1e-11)
    for r in np.linspace(cell.inner_radius, cell.outer_radius, 7):
        by_quadrature = local_omega_by_quadrature(cell, local.wall_stress_ratio, r)
        assert local.omega(r) == pytest.approx(by_quadrature, rel=1e-9, abs=1e-12 * cell.omega)
    inside = local.band_edge < cell.outer_radius
    assert inside == (cell is not FULL)


def local_limit_errors(cell, amplitudes):
    local = local_couette(cell)
    radii = np.linspace(cell.inner_radius, cell.outer_radius, 801)
    errors = []
    for a_coop in amplitudes:
        sol = solve_nonlocal_couette(cell.with_(A=a_coop), points=64)
        errors.append(max_omega_difference(sol, local.omega(radii), radii))
    return np.array(errors)


def test_vanishing_cooperativity_recovers_local_couette_band_inside():
    # band edge inside the gap: the internal layer at r_c has the width
    # (A d)^(2/3) r_c^(1/3) and g - g_loc ~ its width there, so omega converges as A^(4/3)
    amplitudes = 0.03 / 4.0 ** np.arange(3)
    errors = local_limit_errors(WIDE, amplitudes)
    orders = np.log(errors[:-1] / errors[1:]) / np.log(4.0)
    assert np.all(np.abs(orders - 4.0 / 3.0) < 0.06), orders
    assert errors[-1] < 2e-4


def test_vanishing_cooperativity_recovers_local_couette_full_gap():
    # no band edge: only the wall layers (width xi, zero flux against g_loc' != 0): A^2
    errors = local_limit_errors(FULL, 0.48 / 4.0 ** np.arange(3))
    orders = np.log(errors[:-1] / errors[1:]) / np.log(4.0)
    assert orders[-1] == pytest.approx(2.0, abs=0.1), orders
    assert errors[-1] < 1e-5


def test_narrow_gap_is_homogeneous_shear():
    # uniform-mu limit: W / R -> 0 makes mu uniform, the state homogeneous, g = g_loc,
    # and mu_w -> mu_s + b I at I = (Omega R_i / W) d / sqrt(p / rho_s), for any A;
    # the curvature leaves a first-order error in W / R
    inertial, radius, deviations = 0.01, 100.0, []
    widths = 16e-3 / 2.0 ** np.arange(4)
    for width in widths:
        cell = HENANN.with_(inner_radius=radius, outer_radius=radius + width)
        rate = inertial * cell.velocity_scale / cell.diameter
        sol = solve_nonlocal_couette(cell.with_(omega=rate * width / radius), points=24)
        deviations.append(sol.wall_stress_ratio - (cell.mu_s + cell.b * inertial))
    deviations = np.array(deviations)
    orders = np.log2(deviations[:-1] / deviations[1:])
    assert np.all(np.abs(orders - 1.0) < 0.01), orders
    assert abs(deviations[-1]) < 1e-3 * HENANN.b * inertial


def test_creep_tail_decays_over_the_cooperativity_length(reference):
    # beyond r_c, g_loc = 0 and (A d)^2 (r g')' / r = (mu_s - mu) g: WKB gives
    # d ln g / dr = -1/xi + xi' / (2 xi) - 1 / (2 r), xi = A d / sqrt(mu_s - mu(r));
    # checked from 8 to 15 grains out, where xi' is small and the outer wall's
    # reflection (exp(-2 int dr / xi) < 1e-4) is negligible
    cell = HENANN
    r = np.linspace(cell.inner_radius + 8e-3, cell.inner_radius + 15e-3, 200)
    pr = reference.profiles(r)
    xi = cell.A * cell.diameter / np.sqrt(cell.mu_s - pr["mu"])
    slope = np.gradient(np.log(pr["fluidity"]), r)
    wkb = -1.0 / xi + np.gradient(xi, r) / (2 * xi) - 1.0 / (2 * r)
    inner = slice(2, -2)  # np.gradient is first order at the ends
    assert np.max(np.abs(slope[inner] / wkb[inner] - 1.0)) < 1e-2
    # at leading order the local decay length is the cooperativity length
    assert np.all(np.abs(-slope[inner] * xi[inner] - 1.0) < 0.07)
    # and the local (A = 0) solution has no flow at all there
    assert local_couette(cell).band_edge < r[0]


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"outer_radius": 0.05}, "outer_radius must be > inner_radius"),
        ({"pressure": -1.0}, "pressure must be > 0"),
        ({"omega": 0.0}, r"omega must be > 0 \[rad/s\]"),
        ({"A": -1.0}, r"A must lie in \[0, inf\)"),
        ({"closure": "nope"}, "unknown nonlocal_fluidity closure 'nope'"),
    ],
)
def test_bad_cells_are_refused(changes, match):
    with pytest.raises(ValueError, match=match):
        HENANN.with_(**changes)


def test_bad_arguments_are_refused(reference):
    with pytest.raises(ValueError, match="A must be > 0 for the nonlocal solution"):
        solve_nonlocal_couette(HENANN.with_(A=0.0))
    with pytest.raises(ValueError, match="points must be an integer >= 12"):
        solve_nonlocal_couette(points=8)
    with pytest.raises(ValueError, match=r"fraction must lie in \(0, 1\)"):
        reference.radius_at(1.0)
    with pytest.raises(ValueError, match="r must lie in"):
        reference.profiles([0.05])
