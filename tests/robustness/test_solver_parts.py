"""The parts of the robust Couette solve, each against an independent statement: the
round-off floor against measured round-off, the dense-branch first guess against the
homogeneous-shear pressure it is for, the least pressure of a sheared kinetic gas against
homogeneous shear, the packing gaps kept through the solver's transforms, the dense-layer
count and the continuation path's ends."""

from __future__ import annotations

import numpy as np
import pytest

from granpde import core, models
from granpde.analysis.diagnosis import dense_layers, least_pressure
from granpde.analysis.rescue import along, easy_neighbour
from granpde.bench import cases
from granpde.pdes.couette import CouettePDE
from granpde.scenes.couette import Wall
from granpde.scenes.simple_shear import SimpleShear, solve_simple_shear
from granpde.solvers._ptc import round_off_floor
from granpde.solvers.steady import SteadyProblem, solve_steady

#: a jammed cell: ktgf at 1e5 Pa (the hard case pressure_jammed), a few cells
JAMMED = cases.get("pressure_jammed").scene(16)


def test_round_off_floor_bounds_the_round_off_of_the_residual():
    """Perturbing every unknown by about one rounding error changes the scaled residual by
    what the floor estimates: the largest change seen lies within a factor of 3 below (the
    evaluation's own round-off adds to the linear estimate) and 100 above it."""
    res = solve_steady(CouettePDE(JAMMED), tol=1e-10)
    prob, y = res.problem, np.ascontiguousarray(res.unknowns)
    r = prob.residual(y)
    base = prob.scaled.copy()
    _x, dxdy = prob.transforms.to_x(y)
    floor = round_off_floor(prob.jacobian(y, r), prob.bw, y, prob.order_array, prob.kinds,
                            prob.transforms.upper, dxdy)
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(40):
        yp = y + 2.2e-16 * np.maximum(np.abs(y), 1.0) * rng.choice([-1.0, 1.0], y.shape)
        prob.residual(yp)
        worst = max(worst, float(np.max(np.abs(prob.scaled - base))))
    assert 0.0 < worst / 3.0 <= floor <= 100.0 * worst


def test_dense_first_guess_holds_the_pressure_to_full_precision():
    """A pressure too high for the fraction grid (nu_max - nu below 1e-6 nu_max): the
    guess is the homogeneous shear state at that pressure, p = rho T F_p + p_f evaluated
    at its packing gap, to 1e-9."""
    scene = JAMMED.with_(pressure=1e9)
    pde = CouettePDE(scene)
    _u, temp, nu, gap = pde.initial_data(gaps=True)
    assert gap[0] < 1e-6 * scene.model.nu_max
    assert nu[0] + gap[0] == pytest.approx(scene.model.nu_max, rel=1e-15)
    c = core.local(*scene.model.runtime, float(nu[0]), float(gap[0]))
    rate = scene.speed_scale / scene.gap
    assert temp[0] == pytest.approx((scene.diameter * rate) ** 2 * c[2] / c[4], rel=1e-12)
    assert scene.density * temp[0] * c[1] + c[5] == pytest.approx(1e9, rel=1e-9)


def test_least_pressure_is_the_minimum_of_homogeneous_shear():
    """The least pressure of a sheared ktgf gas (the hard case pressure_below_minimum's
    bound) is the pressure of homogeneous shear at its fraction, and neighbouring fractions
    need more."""
    scene = cases.get("pressure_below_minimum").scene(16)
    rate = scene.speed_scale / scene.gap
    p_min, nu = least_pressure(scene, rate)

    def pressure(fill):
        return solve_simple_shear(SimpleShear(scene.model, fill, rate, scene.diameter,
                                              scene.density)).pressure

    assert pressure(nu) == pytest.approx(p_min, rel=1e-9)
    assert pressure(0.8 * nu) > p_min
    assert pressure(1.25 * nu) > p_min
    assert scene.pressure < p_min  # the case's pressure has no steady state


def test_packing_gaps_survive_the_transforms():
    """The logit unknown of a cell jammed to 1e-26 of nu_max: its complement row gives the
    unknown back exactly, where nu itself has rounded onto nu_max."""
    prob = SteadyProblem(CouettePDE(JAMMED))
    y = np.array([[0.5] * 16, [-3.0] * 16, np.linspace(1.0, 60.0, 16)])
    x = prob.transforms.to_x(y, prob.complements)[0]
    assert x[2, -1] == JAMMED.model.nu_max
    np.testing.assert_allclose(prob.transforms.to_y(x), y, rtol=1e-14)


def test_dense_layers_counts_interior_maxima():
    x = np.linspace(0.0, 1.0, 200)
    assert dense_layers(0.3 + 0.2 * np.sin(6 * np.pi * x)) == 3
    assert dense_layers(0.6 - 0.3 * x) == 0  # dense at one wall
    assert dense_layers(0.3 + 0.3 * np.abs(x - 0.5)) == 0  # dense at both walls
    assert dense_layers(0.5 - 0.3 * np.abs(x - 0.5)) == 1
    assert dense_layers(0.5 + 1e-3 * np.sin(40 * np.pi * x) + 0.3 * x) == 0  # ripples


def test_continuation_path_ends_at_the_scene_and_starts_easy():
    model = models.ktgf(restitution=0.4)
    scene = cases.base(model, cells=32, r_outer=0.05 + 100 * 2e-3, fill=0.6,
                       inner=Wall("johnson_jackson", "fixed", specularity=1e-3, value=1e-6))
    easy = easy_neighbour(scene)
    assert along(scene, easy, 1.0) is scene
    start = along(scene, easy, 0.0)
    assert start.model.restitution == 0.9
    assert start.fill == 0.55
    assert start.gap_in_diameters() == pytest.approx(10.0)
    assert start.inner.specularity == 0.1
    assert start.inner.slip == "johnson_jackson"
    half = along(scene, easy, 0.5)
    assert half.inner.specularity == pytest.approx(np.sqrt(0.1 * 1e-3))
    assert half.model.restitution == pytest.approx(0.65)
