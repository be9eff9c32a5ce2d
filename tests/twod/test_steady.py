"""Steady (r, z) cells: the z-uniform limit is the radial cell, torques balance, the
resting bed is hydrostatic, gravity reshapes the band, and the Newtonian split-bottom cell
matches its exact series at second order."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granpde import core, models
from granpde.analysis.couette import solve_couette
from granpde.analysis.cylinder import solve_cylinder
from granpde.bench.exact_cylinder import SplitBottomSeries
from granpde.scenes.couette import Couette, Wall
from granpde.scenes.cylinder import CellWall, couette_depth, split_bottom

from . import HOT, JJ, SLIP, kinetic_cell

TOL = 1e-11


@pytest.mark.parametrize("family", ["ktgf", "divergence"])
def test_z_uniform_steady_state_is_the_radial_cell(family):
    """No gravity, frictionless floor and lid: every layer is the radial cell under the
    lid pressure (both confine by the same pressure; p uniform at steady state)."""
    scene = kinetic_cell(family, gravity=0.0, bottom=SLIP, inner=JJ, outer=HOT, cells_r=16,
                         cells_z=4)
    radial = Couette(scene.model, scene.r_inner, scene.r_outer, scene.speed_scale, scene.diameter,
                     scene.density, pressure=scene.p_top, cells=16,
                     inner=Wall("johnson_jackson", "johnson_jackson"),
                     outer=Wall(temperature="fixed", value=1e-3))
    one = solve_couette(radial, tol=TOL)
    two = solve_cylinder(scene, tol=TOL)
    for a, b in ((two.u_theta, one.u_theta), (two.temperature, one.temperature),
                 (two.nu, one.nu)):
        np.testing.assert_allclose(a, np.repeat(b[:, None], 4, axis=1), rtol=1e-8)
    assert abs(two.torque_imbalance) < 1e-10


def _henann(family="mu_i", **kw):
    """Henann and Kamrin's annular cell (16 x 12 cells unless given)."""
    kw = {"cells_r": 16, "cells_z": 12, **kw}
    return couette_depth(models.build(family), **kw)


SCENES = [kinetic_cell("ktgf", bottom=JJ), kinetic_cell("divergence", outer=HOT),
          kinetic_cell("ktgf_friction", bottom=CellWall()),
          _henann(), _henann(bottom=CellWall()), _henann("newtonian", p_top=0.0)]


@pytest.mark.parametrize("scene", SCENES, ids=lambda s: f"{s.model.family}-"
                         f"{s.patches[2].wall.slip}")
def test_torque_balance_closes(scene):
    sol = solve_cylinder(scene, tol=TOL)
    assert abs(sol.torque_imbalance) <= 1e-10, sol.torque
    assert np.all(np.isfinite(sol.u_theta))
    drive = sol.torque["inner"]
    assert drive < 0  # the material holds the turning cylinder back


def test_resting_kinetic_bed_is_hydrostatic():
    """Walls at rest, e = 1 and fixed wall temperature: T uniform, u = 0, and nu the
    column balance dp/dz = -rho g nu(p) from p(H) = p_top, p = rho T F_p(nu) + p_f:
    against that ODE integrated to 1e-12 (second order)."""
    t_wall = 1e-3
    model = models.ktgf(restitution=1.0)
    hot = CellWall("no_slip", "fixed", value=t_wall)
    errors = []
    for n in (16, 32):
        scene = kinetic_cell("ktgf", omega=0.0, inner=hot, outer=hot, bottom=hot,
                             cells_r=4, cells_z=n, p_top=50.0).with_(model=model)
        sol = solve_cylinder(scene, tol=TOL)
        np.testing.assert_allclose(sol.temperature, t_wall, rtol=1e-10)
        assert np.abs(sol.u_theta).max() < 1e-12
        assert np.ptp(sol.nu, axis=0).max() < 1e-12  # every column the same

        rho, g = scene.density, scene.gravity

        def fraction(p, rho=rho):
            return core.fraction_at_pressure(*model.runtime, rho, t_wall, p)[0]

        column = solve_ivp(lambda z, p, rho=rho, g=g: [-rho * g * fraction(p[0])],
                           (scene.height, 0.0), [scene.p_top], rtol=1e-12, atol=1e-12,
                           dense_output=True)
        exact = [fraction(column.sol(z)[0]) for z in sol.z]
        errors.append(np.abs(sol.nu[0] - np.array(exact)).max())
    order = np.log2(errors[0] / errors[1])
    assert 1.85 < order < 2.2, errors


@pytest.mark.parametrize("family", ["mu_i", "newtonian"])
def test_resting_viscous_bed(family):
    """The mu(I) and Newtonian cells at rest: u = 0 exactly, p = p_top + rho phi g (H - z)."""
    scene = _henann(family, omega=0.0, p_top=1.5)
    sol = solve_cylinder(scene, tol=TOL)
    assert np.abs(sol.u_theta).max() == 0.0
    phi = scene.hydrostatic_fraction
    expected = scene.p_top + scene.density * phi * scene.gravity * (scene.height - sol.z)
    np.testing.assert_allclose(sol.pressure, np.broadcast_to(expected, scene.shape), rtol=1e-14)


def _band(sol, level):
    """Radial position of omega / Omega = 0.5 and the 10-90 % width in layer ``level``."""
    w = sol.omega[:, level] / sol.scene.patches[0].omega
    r = sol.r
    falling = w[::-1]
    x = r[::-1]
    edges = [np.interp(q, falling, x) for q in (0.9, 0.5, 0.1)]
    return edges[1], edges[2] - edges[0]


def test_gravity_moves_and_narrows_the_mu_i_band_with_depth():
    """Local mu(I) in Henann's cell turning fast enough for a band of several cells
    (Omega = 0.5 rad/s): the band is widest under the lid (p -> p_top) and narrows and
    moves inward with depth as the pressure grows; without gravity every layer is the
    same."""
    sol = solve_cylinder(_henann(cells_r=32, cells_z=8, omega=0.5), tol=1e-10)
    centre, width = np.array([_band(sol, k) for k in range(8)]).T
    assert np.all(np.diff(width) > 0), width
    assert width[-1] > 1.1 * width[0], width
    assert np.all(np.diff(centre) > 0), centre
    flat = solve_cylinder(_henann(cells_r=32, cells_z=8, omega=0.5, gravity=0.0, p_top=50.0),
                          tol=1e-10)
    assert np.ptp(flat.omega, axis=1).max() < 1e-8 * flat.omega.max()


def test_newtonian_split_bottom_matches_the_exact_series():
    """Fenistein's radii, outer cylinder and outer ring turning, stress-free top: the
    surface angular velocity at the cells between 70 and 100 mm at second order against
    the Fourier-Bessel series (its term count checked)."""
    geometry = dict(r_inner=0.065, r_outer=0.105, r_split=0.085, height=0.02)
    omega = 0.16
    series = SplitBottomSeries(**geometry, omega=omega, terms=80)
    more = SplitBottomSeries(**geometry, omega=omega, terms=160)
    errors = []
    for n in (8, 16, 32):
        scene = split_bottom(models.newtonian(), **geometry, omega=omega, cells_r=2 * n,
                             cells_z=n)
        sol = solve_cylinder(scene, tol=1e-12)
        assert abs(sol.torque_imbalance) < 1e-10
        exact = series.u_theta(sol.r, sol.z[-1])
        assert np.abs(exact - more.u_theta(sol.r, sol.z[-1])).max() < 1e-12  # terms enough
        probes = (sol.r > 0.07) & (sol.r < 0.1)  # several radii, off the side walls
        errors.append(np.abs(sol.surface("omega") - exact / sol.r)[probes].max() / omega)
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all((orders > 1.9) & (orders < 2.1)), (errors, orders)
    assert errors[-1] < 1e-3


def test_warm_start_at_another_speed_is_exact_for_a_newtonian_fluid():
    """A Newtonian flow scales with the drive: the solution at one speed, rescaled, is
    the steady state at twice the speed (the start is steady; no Newton step)."""
    slow = _henann("newtonian", p_top=0.0, omega=0.5)
    fast = slow.with_(patches=tuple(replace(p, omega=2.0 * p.omega) for p in slow.patches))
    warm = solve_cylinder(fast, initial=solve_cylinder(slow, tol=TOL), tol=TOL)
    assert warm.result.iterations == 0
    cold = solve_cylinder(fast, tol=TOL)
    np.testing.assert_allclose(warm.u_theta, cold.u_theta, rtol=1e-9,
                               atol=1e-12 * fast.speed_scale)


@pytest.mark.parametrize("family", ["mu_i", "ktgf"])
def test_warm_start_at_another_speed_reaches_the_cold_solution(family):
    """A solution at one speed, rescaled, starts the same scene at twice the speed: it
    lands on the cold solve's state."""
    slow = _henann(family, omega=0.5) if family == "mu_i" else kinetic_cell(family, bottom=JJ)
    fast = slow.with_(patches=tuple(replace(p, omega=2.0 * p.omega) for p in slow.patches))
    warm = solve_cylinder(fast, initial=solve_cylinder(slow, tol=TOL), tol=TOL)
    cold = solve_cylinder(fast, tol=TOL)
    scale = np.abs(cold.u_theta).max()
    np.testing.assert_allclose(warm.u_theta / scale, cold.u_theta / scale, rtol=0, atol=1e-7)
