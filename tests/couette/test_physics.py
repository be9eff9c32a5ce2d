"""Steady Couette physics: Newtonian limit, torque balance, convergence order, scale
invariance, radial balance and the dense-limit shear band (docs/physics/exact.rst, couette.rst)."""

from __future__ import annotations

import numpy as np
import pytest

from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.scenes.couette import Couette, Wall
from granpde.solvers.steady import SteadyStateError

from . import JJ, R_IN, R_OUT, RHO, SCENES, D, default_model, scene

# --- Newtonian limit ---------------------------------------------------------------------


def _constant_viscosity(nu, e, g0, par):
    return 1.0


def _high_conductivity(nu, e, g0, par):
    return 10.0


def _no_dissipation(nu, e, g0, par):
    return 0.0


T_WALL = 1.0  # m^2/s^2
V_NEWTON = 0.01  # m/s: Brinkman number F_mu V^2 / (F_kappa T_wall) = 1e-5


@pytest.fixture(scope="module")
def newtonian():
    """Constant F_mu, strong conduction to walls held at one temperature, no dissipation:
    T and nu uniform, so mu is a constant (rho d sqrt(T_wall) F_mu)."""
    model = models.ktgf(viscosity=_constant_viscosity, conductivity=_high_conductivity,
                        dissipation=_no_dissipation)
    wall = Wall(temperature="fixed", value=T_WALL)
    base = Couette(model, R_IN, R_OUT, V_NEWTON, D, RHO, fill=0.5, inner=wall, outer=wall)
    return {n: solve_couette(base.with_(cells=n)) for n in (32, 64, 128)}


def test_newtonian_limit_is_a_r_plus_b_over_r(newtonian):
    v, r_i, r_o = V_NEWTON, R_IN, R_OUT
    a = -v * r_i / (r_o**2 - r_i**2)
    b = v * r_i * r_o**2 / (r_o**2 - r_i**2)
    mu = RHO * D * np.sqrt(T_WALL) * 1.0
    tau_exact = 2.0 * mu * b / r_i**2  # |mu r d(u/r)/dr| at R_i
    u_err, tau_err = [], []
    for sol in newtonian.values():
        # the limit holds: T and nu uniform
        assert np.ptp(sol.temperature) / T_WALL < 5e-6
        assert np.all(sol.temperature >= T_WALL)  # shear heating conducted to the walls
        assert np.ptp(sol.nu) / 0.5 < 1e-6
        u_err.append(np.max(np.abs(sol.u_theta - (a * sol.r + b / sol.r))) / v)
        tau_err.append(abs(sol.shear_stress_inner / tau_exact - 1.0))
        assert sol.torque_per_height == pytest.approx(2 * np.pi * r_i**2 * tau_exact, rel=2e-4)
    u_err, tau_err = np.array(u_err), np.array(tau_err)
    assert u_err[-1] < 3e-5
    for err in (u_err, tau_err):
        ratio = err[:-1] / err[1:]
        assert np.all((ratio > 3.6) & (ratio < 4.5)), ratio


# --- torque balance ----------------------------------------------------------------------

# every family with no-slip and with Johnson-Jackson walls, both confinements
TORQUE_CASES = SCENES
PRESSURE_CENTRIFUGAL = "divergence/fixed|jj-adiabatic/pressure/centrifugal/counter"


@pytest.fixture(scope="module")
def torque_solutions():
    return {name: solve_couette(s, tol=1e-10) for name, s in TORQUE_CASES.items()}


@pytest.mark.parametrize("name", list(TORQUE_CASES))
def test_r2_tau_constant_across_faces(torque_solutions, name):
    """theta-momentum: r^2 tau_r_theta is the same on every face, to solver tolerance."""
    sol = torque_solutions[name]
    s = sol.scene
    g = sol.faces["torque"]
    assert np.all(np.isfinite(g))
    assert g[0] != 0
    assert np.all(np.sign(g) == np.sign(g[0]))
    # |G_k - G_0| <= sum_i r_i^2 h rho nu_i (V / t_s) |R_u,i| with t_s = gap / V
    bound = np.sum(sol.r**2 * sol.pde.h * s.density * sol.nu) * s.speed_scale**2 / s.gap
    bound = bound * sol.result.residual + 1e-13 * np.max(np.abs(g))
    assert np.max(np.abs(g - g[0])) <= bound
    assert np.max(np.abs(g - g[0])) <= 1e-7 * abs(g[0])
    if s.fill is not None:
        assert sol.inventory() == pytest.approx(s.fill, rel=1e-12)


def test_radial_balance_with_centrifugal_term(torque_solutions):
    """r-momentum: dp/dr = rho nu u^2 / r, and the outer pressure is the imposed one."""
    sol = torque_solutions[PRESSURE_CENTRIFUGAL]
    s, p, h = sol.scene, sol.pressure, sol.pde.h
    rf = sol.pde.r_faces[1:-1]
    nu_f = 0.5 * (sol.nu[1:] + sol.nu[:-1])
    u_f = 0.5 * (sol.u_theta[1:] + sol.u_theta[:-1])
    centripetal = s.density * nu_f * u_f**2 / rf
    np.testing.assert_allclose(np.diff(p) / h, centripetal, rtol=1e-6,
                               atol=1e-8 * np.max(centripetal))
    # the wall cell sits half a cell inside the outer wall, where p = s.pressure
    outer = s.density * sol.nu[-1] * sol.u_theta[-1] ** 2 / sol.r[-1]
    assert p[-1] + 0.5 * h * outer == pytest.approx(s.pressure, rel=1e-8)
    assert np.all(np.diff(p) > 0)


# --- observed order of convergence -------------------------------------------------------

ORDER_CASES = {
    "ktgf/no-slip": scene("ktgf"),
    "ktgf/jj": scene("ktgf", inner=JJ, outer=JJ),
    "divergence/no-slip": scene("divergence"),
}
REFINEMENTS = (128, 256, 512)


@pytest.mark.parametrize("name", list(ORDER_CASES))
def test_observed_order_is_two(name):
    """Richardson estimate p = log2((f1 - f2) / (f2 - f3)) on three grids for the torque and
    the integral of T over the gap (the grid is second order)."""
    values = []
    for n in REFINEMENTS:
        sol = solve_couette(ORDER_CASES[name].with_(cells=n), tol=1e-11)
        heat = float(np.sum(sol.r * sol.pde.h * sol.temperature))
        values.append((sol.torque_per_height, heat))
    f = np.array(values)
    d1, d2 = f[0] - f[1], f[1] - f[2]
    assert np.all(np.sign(d1) == np.sign(d2))  # monotone, asymptotic convergence
    assert np.all(np.abs(d2) > 1e3 * 1e-11 * np.abs(f[2]))  # above solver noise
    order = np.log2(d1 / d2)
    assert np.all(np.abs(order - 2.0) < 0.15), order


# --- scale invariance --------------------------------------------------------------------

SCALE_FREE = {
    "ktgf/no-slip": scene("ktgf"),
    "divergence/jj": scene("divergence", inner=JJ, outer=JJ),
}
SPEEDS = (0.01, 0.1, 1.0, 10.0)


@pytest.mark.parametrize("name", list(SCALE_FREE))
def test_profiles_scale_with_wall_speed(name):
    """Without friction, centrifugal term or imposed temperatures the equations are
    invariant under u -> lambda u, T -> lambda^2 T: u/V, T/V^2, nu and tau/(rho V^2) do
    not depend on V over three decades."""
    profiles = []
    for v in SPEEDS:
        sol = solve_couette(SCALE_FREE[name].with_(wall_speed=v))
        profiles.append((sol.u_theta / v, sol.temperature / v**2, sol.nu,
                         np.atleast_1d(sol.shear_stress_inner / (RHO * v**2))))
    ref = profiles[SPEEDS.index(1.0)]
    assert np.ptp(ref[0]) > 0.3  # a sheared,
    assert np.ptp(ref[2]) > 1e-3  # non-uniform cell
    for prof in profiles:
        for got, want in zip(prof, ref, strict=True):
            np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6 * np.max(np.abs(want)))


# --- dense-limit shear band (docs/physics/exact.rst) -----------------------------------

THIN_GAP_D = 28  # gap in grain diameters (r_inner = 1 m: gap / radius = 0.056)
# fit window, in d from the inner wall: dense (nu > 0.6), and 5 d clear of the adiabatic
# outer wall, where sqrt(T) turns to cosh((W - y) / l)
TAIL_START, TAIL_END_GAP = 10.0, 5.0


def thin_gap(beta: float, gap_d: float = THIN_GAP_D) -> Couette:
    model = default_model("divergence") if beta == 1.75 else models.divergence(beta=beta)
    return Couette(model, 1.0, 1.0 + gap_d * D, 1.0, D, RHO, fill=0.55, cells=128)


def dense_decay_length(model: models.Model) -> float:
    """l/d = sqrt(2 F_kappa / F_gamma) in the dense limit (g0 -> infinity)."""
    c = model.coefficients(model.nu_max * (1 - 1e-12))
    return float(np.sqrt(2 * c["F_kappa"] / c["F_gamma"]))


def check_planar_tail(sol, beta: float):
    y = sol.distance
    tail = (y > TAIL_START) & (y < sol.scene.gap_in_diameters() - TAIL_END_GAP)
    assert tail.sum() > 40
    assert np.min(sol.nu[tail]) > 0.6  # dense: the simple pole of g0 dominates
    log_w = np.log(np.sqrt(sol.temperature[tail]))
    log_rate = np.log(np.abs(sol.shear_rate[tail]))
    slope_w, icpt_w = np.polyfit(y[tail], log_w, 1)
    slope_rate = np.polyfit(y[tail], log_rate, 1)[0]
    # exponential: sqrt(T) ~ exp(-y / l) over the window
    assert np.max(np.abs(log_w - (slope_w * y[tail] + icpt_w))) < 0.02
    assert -1.0 / slope_w == pytest.approx(dense_decay_length(sol.scene.model), rel=0.01)
    assert slope_rate / slope_w == pytest.approx(2 * beta - 1, abs=0.03)


@pytest.mark.parametrize("beta", [1.75, 2.0])
def test_divergence_thin_gap_matches_planar_dense_limit(beta):
    """Large radius, thin gap: the shear rate decays (2 beta - 1) times faster than sqrt(T),
    and sqrt(T) decays over l = d sqrt(2 F_kappa / F_gamma) (2.51 d for e = 0.9)."""
    sol = solve_couette(thin_gap(beta))
    assert dense_decay_length(sol.scene.model) == pytest.approx(2.51, abs=0.01)
    check_planar_tail(sol, beta)


@pytest.mark.parametrize(("beta", "gap_d"), [(1.75, 30), (2.0, 30)])
def test_divergence_long_jammed_tail(beta, gap_d):
    """30-grain gaps, jammed to within ~1e-9 of nu_max far from the wall: reached by grid
    sequencing, accepted at the round-off floor."""
    check_planar_tail(solve_couette(thin_gap(beta, gap_d=gap_d)), beta)


@pytest.mark.xfail(strict=True, raises=SteadyStateError, reason=(
    "solve_steady does not converge on this jammed tail (r_inner = 1 m, fill 0.55, "
    "beta 1.75, 40 d gap, 128 cells): no cold solve succeeds on 32, 64 or 128 cells "
    "(on 128: residual ~0.95 in temperature at cell 100 after 300 iterations)"))
def test_divergence_longer_jammed_tail():
    check_planar_tail(solve_couette(thin_gap(1.75, gap_d=40)), 1.75)


def test_walls_slip_only_where_partial_slip_is_set(torque_solutions):
    """No-slip walls: zero slip and the one-sided wall shear rate 2 (u_w - V) / h;
    Johnson-Jackson walls: a finite slip speed."""
    for name, sol in torque_solutions.items():
        s, h, rf, r = sol.scene, sol.pde.h, sol.pde.r_faces, sol.r
        walls = (
            (s.inner, sol.slip_speed[0], 0, rf[0] * sol.u_theta[0] / r[0] - s.wall_speed),
            (s.outer, sol.slip_speed[1], -1, s.outer_speed - rf[-1] * sol.u_theta[-1] / r[-1]),
        )
        for wall, slip, k, arg in walls:
            if wall.slips:
                assert slip > 1e-4 * s.speed_scale, name
            else:
                assert slip == 0.0, name
                assert sol.faces["shear_rate"][k] == pytest.approx(2 * arg / h, rel=1e-12)


@pytest.mark.parametrize("fill", [0.58, 0.6])
def test_frictional_work_heats_only_when_switched_into_the_source(fill):
    """The default KTGF + friction cell (MFiX's and OpenFOAM's choice) against the same
    cell with the frictional work switched into the energy source: in the plug, where
    the frictional work is thousands of times the kinetic heating, the switch warms the
    material (T 1.3-1.7 times higher in these cells, conduction from the sheared band
    still dominating), and each run closes its own energy balance, the frictional work
    counted as lost in one and as heat in the other."""
    from granpde.bench.conservation import check_all

    cold = scene("ktgf_friction", fill=fill, cells=64)
    warm = cold.with_(model=cold.model.vary(frictional_heating=True))
    off, on = solve_couette(cold), solve_couette(warm)
    works = np.asarray(off.faces["friction_work"])
    plug = 0.5 * (works[1:] + works[:-1]) > 10 * 0.5 * (
        np.asarray(off.faces["heating"])[1:] + np.asarray(off.faces["heating"])[:-1])
    assert plug.sum() >= 16
    assert np.min(on.temperature[plug] / off.temperature[plug]) > 1.2
    for sol in (off, on):
        balances = check_all(sol)
        for name in ("mechanical_work", "thermal", "energy"):
            assert balances[name].relative_error < 1e-8, (name, balances[name])
