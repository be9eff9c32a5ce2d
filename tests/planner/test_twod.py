"""(r, z) cells that depend on z, planned in (r, z): the resampling, the estimate of each
direction, the choice of cells_r x cells_z, and one planned solve against a fine one."""

from __future__ import annotations

import numpy as np
import pytest

import granpde
from granpde import models
from granpde.analysis.cylinder import solve_cylinder
from granpde.planner import cost, twod
from granpde.planner.errors import SAFETY_THREE_GRIDS, Error, fields
from granpde.scenes.cylinder import couette_depth

NU_MAX = 0.64
DEPTH = dict(r_inner=0.05, r_outer=0.07, height=0.01, omega=20.0, diameter=2e-3,
             density=2500.0, p_top=200.0, gravity=9.81)


def _centres(lo, hi, n):
    h = (hi - lo) / n
    return lo + h * (np.arange(n) + 0.5)


def _unknowns(r, z):
    """Smooth unknowns (u, log T, logit nu/nu_max), degree 3 in r and z."""
    rr, zz = np.meshgrid(r, z, indexing="ij")
    x, y = (rr - 0.05) / 0.02, zz / 0.01
    return np.array([1.0 - x + 0.3 * x**3 * y, -4.0 + x**2 - 0.5 * y**3,
                     0.2 + 0.1 * x * y**2])


def _fields(nr, nz, offset=(0.0, 0.0), torque=1.0):
    """Fields on nr x nz cells: the smooth state plus ``offset`` (a, b) times
    (h_r^2, h_z^2) in every unknown, as a second-order solution would carry."""
    r, z = _centres(0.05, 0.07, nr), _centres(0.0, 0.01, nz)
    shift = offset[0] / nr**2 + offset[1] / nz**2
    data = fields(_unknowns(r, z) + shift, NU_MAX)
    return twod.Fields(np.array([-torque - shift, torque + shift]), r, z, data, NU_MAX, 1.0)


def test_resampling_is_exact_for_smooth_fields_in_both_directions():
    fine, coarse = _fields(32, 16), _fields(16, 8)
    assert np.allclose(fine.at(coarse.r, coarse.z), coarse.data, rtol=1e-12, atol=0.0)
    assert twod.difference(coarse, fine).value < 1e-12


@pytest.mark.parametrize("offset", [(0.3, 0.0), (0.0, 0.05), (0.3, 0.05)])
def test_each_direction_recovers_its_own_error(offset):
    """A state whose error is a h_r^2 + b h_z^2: each direction's three grids see the
    order 2, and the estimate is the safety factor times the true error of each."""
    fine = _fields(32, 16, offset)
    exact = _fields(32, 16)
    for k, axis in enumerate(twod.AXES):
        n = (32, 16)[k]
        grids = [_fields(*((n // m, 16) if axis == "r" else (32, n // m)), offset)
                 for m in (4, 2)] + [fine]
        err, reliable, _, observed = twod._direction(grids, axis)
        true = offset[k] / n**2  # in u, whose scale is 1
        assert reliable
        if offset[k]:
            assert observed == pytest.approx(2.0, abs=0.05)
            assert err.profiles == pytest.approx(SAFETY_THREE_GRIDS * true, rel=0.05)
        else:
            assert err.profiles < 1e-12
    assert twod.difference(fine, exact).value > 0


def test_the_choice_is_the_cheapest_grid_predicted_below_rtol():
    """An error carried by r alone doubles the radial cells only; the cost model ranks
    the candidates."""
    model = cost.CostModel({**cost.load().seconds,
                            "cylinder": {128: 0.01, 32768: 2.56}})  # linear in the cells
    est = twod.Estimate2D(Error(1e-2, 1e-2), {"r": Error(1e-2, 1e-2),
                                              "z": Error(1e-6, 1e-6)}, True, "",
                          {"r": 2.0, "z": 2.0}, (16, 8))
    shape, error, _, _, meets = twod.choose(est, 1e-4, model)
    assert meets
    assert error <= 1e-4
    assert shape == (256, 8)  # (16 * 16)^-2 * 1e-2 = 3.9e-5; 128 x 8 gives 1.6e-4
    assert twod.predicted(est, shape) == pytest.approx(1e-2 / 256 + 1e-6)
    refined = twod._refined((16, 8), est, 1e-4)
    assert refined == (256, 8)


def test_a_cell_with_weight_is_planned_in_rz_and_its_estimate_bounds_the_error():
    scene = couette_depth(models.ktgf(), **DEPTH)
    made = granpde.plan(scene, 1e-2)
    assert isinstance(made, twod.CylinderPlan)
    assert "rho_s nu g H / p_top" in made.decisions[0].reason
    planned = made.solve()
    assert planned.met, planned.why
    fine = solve_cylinder(scene.with_(cells_r=128, cells_z=32))
    true = twod.difference(twod.Fields.of(planned.solution), twod.Fields.of(fine))
    assert true.value <= planned.error.value <= 1e-2
    assert set(planned.estimate.parts) == {"r", "z"}
    assert planned.estimate.parts["z"].value > 0  # the weight makes z matter
    text = planned.explain()
    assert "along z stress" in text
    assert text.rstrip().endswith("met")
    assert planned.to_dict()["grids"][0] == list(made.pilot)


def test_a_tolerance_beyond_the_largest_grid_is_flagged(monkeypatch):
    monkeypatch.setattr(twod, "MAX_CELLS", 512)
    scene = couette_depth(models.ktgf(), **DEPTH)
    planned = granpde.plan(scene, 1e-6).solve()
    assert not planned.met
    assert "as fine as the plan goes" in planned.why or not planned.reliable
    assert np.prod(planned.solution.scene.shape) <= 512
