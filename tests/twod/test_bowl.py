"""The disc-impeller bowl: the Newtonian bowl against its exact Bessel series at second
order, rigid rotation and rest exact for every family, the mirror image of a split-bottom
cell, the slow mu(I) bowl against the minimum-dissipation surface, and the scene file
through ``granpde solve``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granpde import core, models
from granpde.analysis.cylinder import solve_cylinder
from granpde.analysis.min_dissipation import SplitBottomCell, minimum_dissipation_surface
from granpde.bench.exact_bowl import BowlSeries
from granpde.cli import EXIT_BAD_INPUT, main
from granpde.scenes.cylinder import CellWall, bowl, split_bottom

from . import JJ, SLIP

TOL = 1e-11
#: a bowl whose disc edge (60 of 80 mm) lies on a face of every grid below
GEOMETRY = dict(r_outer=0.08, r_disc=0.06, height=0.03)
#: a small kinetic bowl (1.2 m/s at the disc's edge)
KINETIC = dict(r_outer=0.04, height=0.02, diameter=2e-3, density=2500.0, p_top=200.0,
               cells_r=16, cells_z=8)


@pytest.mark.parametrize("wall", ["no_slip", "frictionless"])
def test_newtonian_bowl_matches_the_exact_series(wall):
    """Stokes flow over a turning disc under a stress-free lid, the outer wall holding the
    fluid or not: the surface angular velocity against the closed-form Bessel series
    (its term count checked), second order at fixed radii from near the axis to near the
    wall, and in the surface's r-weighted mean square."""
    series = BowlSeries(**GEOMETRY, omega=1.0, wall=wall, terms=60)
    more = BowlSeries(**GEOMETRY, omega=1.0, wall=wall, terms=120)
    probes = np.array([0.005, 0.02, 0.03, 0.07])  # away from the error's sign changes
    at_probes, mean_square = [], []
    for n in (8, 16, 32):
        scene = bowl(models.newtonian(), **GEOMETRY, omega=1.0, outer=CellWall(wall),
                     cells_r=2 * n, cells_z=n)
        sol = solve_cylinder(scene, tol=1e-12)
        assert abs(sol.torque_imbalance) < 1e-10, sol.torque
        exact = series.u_theta(sol.r, sol.z[-1])
        assert np.abs(exact - more.u_theta(sol.r, sol.z[-1])).max() < 1e-14  # terms enough
        error = sol.surface("omega") - exact / sol.r
        at_probes.append(np.interp(probes, sol.r, error))  # the error is smooth in r
        mean_square.append(np.sqrt(np.sum(error**2 * sol.r) / np.sum(sol.r)))
    at_probes = np.abs(at_probes)
    orders = np.log2(at_probes[:-1] / at_probes[1:])
    assert np.all((orders > 1.9) & (orders < 2.1)), (at_probes, orders)
    orders = np.log2(np.array(mean_square[:-1]) / mean_square[1:])
    assert np.all((orders > 1.95) & (orders < 2.05)), (mean_square, orders)
    assert mean_square[-1] < 2e-4
    if wall == "frictionless":  # the wall takes nothing: the ring brakes what the disc drives
        assert sol.torque["outer"] == 0.0
        assert sol.torque["bottom_ring"] == pytest.approx(-sol.torque["bottom_disc"],
                                                          rel=1e-10)


def test_exact_series_meets_its_conditions():
    """The series itself (independently of the solver): the floor's step, the lid's zero
    shear, the frictionless wall's zero shear, and the deep fluid's rigid part
    Omega (R_d / R)^4 at which the floor takes no torque."""
    r = np.array([0.01, 0.03, 0.05, 0.065, 0.075])
    for wall in ("no_slip", "frictionless"):
        fine = BowlSeries(**GEOMETRY, omega=2.0, wall=wall, terms=4000)
        floor = fine.u_theta(r, 0.0) / r
        np.testing.assert_allclose(floor, [2, 2, 2, 0, 0], atol=2e-3)  # Gibbs-free off the edge
        series = BowlSeries(**GEOMETRY, omega=2.0, wall=wall)
        h, z = 1e-6, np.linspace(0.005, 0.03, 6)
        lid = (series.u_theta(r, 0.03) - series.u_theta(r, 0.03 - h)) / h
        assert np.abs(lid).max() < 1e-3 * 2.0  # one-sided difference: O(h) u_zz
        big = GEOMETRY["r_outer"]
        if wall == "no_slip":
            assert np.abs(series.u_theta(big, z)).max() < 1e-14
        else:
            slope = (series.u_theta(big, z) / big
                     - series.u_theta(big - h, z) / (big - h)) / h
            assert np.abs(slope).max() < 1e-2  # d omega / dr = 0, to O(h)
    deep = BowlSeries(**GEOMETRY, omega=2.0, wall="frictionless")
    assert deep.rigid == pytest.approx(2.0 * (0.06 / 0.08) ** 4, rel=1e-15)
    tall = BowlSeries(0.08, 0.06, 0.5, omega=2.0, wall="frictionless")
    np.testing.assert_allclose(tall.u_theta(r, 0.5) / r, tall.rigid, rtol=1e-9)


def _rigid_walls(family):
    if models.build(family).is_kinetic:  # e = 1: walls at fixed temperature, no heat sink
        return (CellWall("frictionless", "fixed", value=1e-3),
                CellWall("no_slip", "fixed", value=1e-3))
    return SLIP, CellWall()


@pytest.mark.parametrize("family", ["newtonian", "mu_i", "ktgf", "divergence",
                                    "ktgf_friction"])
def test_whole_floor_turning_under_a_smooth_wall_is_rigid_rotation(family):
    """r_disc = r_outer, frictionless outer wall and lid: the bed turns with the floor as
    a rigid body, u = Omega r to round-off, no torque on any patch, and (the model has no
    centrifugal pressure) every field is that of the bed at rest: hydrostatic."""
    model = models.build(family)
    if model.is_kinetic:
        model = model.vary(restitution=1.0)
    outer, bottom = _rigid_walls(family)
    options = {**KINETIC, "r_disc": KINETIC["r_outer"], "cells_r": 8, "outer": outer,
               "bottom": bottom}
    rest, rigid = (solve_cylinder(bowl(model, omega=omega, **options), tol=TOL)
                   for omega in (0.0, 20.0))
    assert set(rigid.torque) == {"outer", "bottom_disc", "top"}
    assert all(t == 0.0 for t in rigid.torque.values()), rigid.torque
    np.testing.assert_allclose(rigid.omega, 20.0, rtol=1e-14)
    assert np.abs(rest.u_theta).max() == 0.0
    np.testing.assert_allclose(rigid.pressure, rest.pressure, rtol=1e-12)
    np.testing.assert_allclose(rigid.nu, rest.nu, rtol=1e-12)
    if model.is_kinetic:
        np.testing.assert_allclose(rigid.temperature, 1e-3, rtol=1e-12)
    else:
        s = rest.scene
        expected = s.p_top + s.density * s.hydrostatic_fraction * s.gravity * (s.height
                                                                              - rest.z)
        np.testing.assert_allclose(rest.pressure, np.broadcast_to(expected, s.shape),
                                   rtol=1e-14)


def test_resting_kinetic_bowl_is_the_column_balance():
    """The kinetic bed at rest in the full cylinder (e = 1, walls at a fixed temperature):
    every column, the axis column included, is dp/dz = -rho g nu(p) from p(H) = p_top,
    integrated to 1e-12; second order in the cells along z."""
    model = models.ktgf(restitution=1.0)
    outer, bottom = _rigid_walls("ktgf")
    errors = []
    for n in (16, 32):
        scene = bowl(model, **{**KINETIC, "cells_r": 4, "cells_z": n}, r_disc=0.03,
                     omega=0.0, outer=outer, bottom=bottom)
        sol = solve_cylinder(scene, tol=TOL)
        assert np.ptp(sol.nu, axis=0).max() < 1e-12

        def fraction(p, scene=scene):
            return core.fraction_at_pressure(*model.runtime, scene.density, 1e-3, p)[0]

        def weight(z, p, scene=scene, fraction=fraction):
            return [-scene.density * scene.gravity * fraction(p[0])]

        column = solve_ivp(weight,
                           (scene.height, 0.0), [scene.p_top], rtol=1e-12, atol=1e-12,
                           dense_output=True)
        errors.append(np.abs(sol.pressure[0] - column.sol(sol.z)[0]).max())
    order = np.log2(errors[0] / errors[1])
    assert 1.85 < order < 2.2, errors


@pytest.mark.parametrize("family", ["ktgf", "divergence", "mu_i"])
def test_bowl_is_the_mirror_image_of_a_split_bottom_cell(family):
    """omega -> Omega - omega maps the bowl (disc turning, ring and wall at rest) onto the
    split-bottom cell without an inner cylinder split at r_disc (disc at rest, ring and
    wall turning): the map keeps every shear rate and slip speed, so (Johnson-Jackson
    walls for the kinetic families, no slip for mu(I) at the same regularisation) T, nu
    and p are the same and the angular velocities add up to Omega."""
    model = models.build(family)
    omega, r_disc = 30.0, 0.03
    options = dict(KINETIC)
    if model.is_kinetic:
        walls, wall = {"outer": JJ, "bottom": JJ}, JJ
    else:  # the default regularisation follows each scene's fastest wall: give one
        walls, wall = {}, CellWall()
        options["shear_rate_reg"] = 1e-2
    cup = solve_cylinder(bowl(model, r_disc=r_disc, omega=omega, **walls, **options),
                         tol=TOL)
    cell = solve_cylinder(split_bottom(model, r_inner=0.0, r_split=r_disc, omega=omega,
                                       wall=wall, **options), tol=TOL)
    assert np.ptp(cup.omega) > 0.25 * omega  # a real shear flow, not a rigid one
    np.testing.assert_allclose(cup.omega + cell.omega, omega, rtol=1e-10)
    if model.is_kinetic:
        np.testing.assert_allclose(cup.temperature, cell.temperature, rtol=1e-9)
    np.testing.assert_allclose(cup.nu, cell.nu, rtol=1e-10)
    np.testing.assert_allclose(cup.shear_rate, cell.shear_rate, rtol=1e-8)
    assert abs(cup.torque_imbalance) < 1e-10, cup.torque
    assert cup.torque["bottom_disc"] < 0 < cup.torque["outer"]  # drives and is held back


@pytest.mark.parametrize("fill", [0.5, 1.2])
def test_mu_i_bowl_follows_the_minimum_dissipation_surface(fill):
    """Local mu(I) turning slowly (I << 1 in the bulk) is near its rate-independent limit,
    whose band is the mirrored minimum-dissipation surface, computed independently
    (:mod:`granpde.analysis.min_dissipation`, no inner cylinder, split at r_disc): a
    shallow bowl's surface turns with the disc out to that surface's centre R_c (within
    one cell); a deep one's band closes over the disc below the lid (a covered band): the
    surface rests over a turning dome."""
    r_outer, r_disc, d = 0.04, 0.03, 1e-3
    height = fill * r_disc
    band = minimum_dissipation_surface(SplitBottomCell(
        fill=height, split_radius=r_disc, inner_radius=0.0, outer_radius=r_outer,
        lid_depth=0.1 * d), segments=128)
    cells = 32
    scene = bowl(models.mu_i(), r_outer=r_outer, r_disc=r_disc, height=height, omega=0.3,
                 diameter=d, density=1500.0, fraction=0.6, cells_r=cells,
                 cells_z=round(cells * height / r_outer))
    sol = solve_cylinder(scene)
    assert abs(sol.torque_imbalance) < 1e-10
    surface = sol.surface("omega") / 0.3
    assert band.covered == (fill > 1)
    if band.covered:
        assert surface.max() < 0.01, surface
        assert sol.omega[0, 0] / 0.3 > 0.9  # the dome turns with the disc
    else:
        assert surface[0] > 0.99
        centre = np.interp(0.5, surface[::-1], sol.r[::-1])
        assert abs(centre - band.centre) < r_outer / cells, (centre, band.centre)


# -- the scene file -------------------------------------------------------------------------
SCENE = """
[scene]
kind = "{kind}"
[geometry]
r_inner = {r_inner}
r_outer = 0.06
height = 0.02
{disc}
[drive]
omega = 20.0
[top]
pressure = 200.0
[material]
diameter = 2e-3
density = 2500.0
[model]
family = "{family}"
{extra}
[numerics]
cells_r = 12
cells_z = 6
{numerics}
"""
KINETIC_WALLS = """[walls.outer]
slip = "johnson_jackson"
temperature = "johnson_jackson"
[walls.bottom]
slip = "johnson_jackson"
temperature = "johnson_jackson"
"""


def _write(tmp_path, kind="bowl", r_inner=0.02, disc="r_disc = 0.04", family="ktgf",
           extra=KINETIC_WALLS, numerics=""):
    path = tmp_path / "bowl.toml"
    path.write_text(SCENE.format(kind=kind, r_inner=r_inner, disc=disc, family=family,
                                 extra=extra, numerics=numerics))
    return path


@pytest.mark.parametrize("r_inner", [0.0, 0.02])
def test_kinetic_bowl_solves_from_the_command_line(tmp_path, capsys, r_inner):
    path = _write(tmp_path, r_inner=r_inner)
    out, png = tmp_path / "bowl.json", tmp_path / "bowl.png"
    assert main(["solve", str(path), "--json", str(out), "--plot", str(png)]) == 0
    data = json.loads(out.read_text())
    patches = {"outer", "bottom_disc", "bottom_ring", "top"} | (
        {"inner"} if r_inner else set())
    assert set(data["torque"]) == patches == set(data["scene"]["patches"])
    assert data["scene"]["kind"] == "bowl"
    assert data["scene"]["patches"]["bottom_disc"]["omega"] == 20.0
    assert data["scene"]["patches"]["bottom_ring"]["omega"] == 0.0
    assert data["scene"]["patches"]["outer"]["wall"]["slip"] == "johnson_jackson"
    torques = np.array(list(data["torque"].values()))
    assert abs(torques.sum()) <= 1e-10 * np.abs(torques).max()
    assert data["torque"]["bottom_disc"] < 0  # the material holds the disc back
    assert np.shape(data["temperature"]) == (12, 6)
    assert np.min(data["temperature"]) > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "torque bottom_disc" in capsys.readouterr().out


def test_a_bowl_is_refused_what_it_does_not_have(tmp_path, capsys):
    """No planned solve (a bowl is never uniform in z), no inner wall on a full
    cylinder: exit 2, one line naming what is wrong."""
    cases = [(["--rtol", "1e-4"], {}, "--rtol is only available for"),
             ([], {"numerics": "rtol = 1e-4"}, "unknown key 'rtol' in [numerics]"),
             ([], {"r_inner": 0.0, "extra": "[walls.inner]\nslip = 'no_slip'"},
              "a full cylinder (r_inner = 0) has no inner wall")]
    for flags, changes, message in cases:
        assert main(["solve", str(_write(tmp_path, **changes)), *flags]) == EXIT_BAD_INPUT
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        assert message in err, err
