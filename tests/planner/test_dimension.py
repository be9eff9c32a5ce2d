"""The dimension reduction: an (r, z) cell uniform in z planned as its radial
cross-section, held against the (r, z) model's own solutions; every obstacle named; the
proof on the (r, z) model fails where the cell is not uniform."""

from __future__ import annotations

import math

import pytest

import granpde
from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.bench import planner_cells as cells
from granpde.planner import dimension
from granpde.planner.errors import Profiles, difference
from granpde.scenes.cylinder import CellWall, Patch, couette_depth, split_bottom

CELL = cells.CATALOGUE["cell_ktgf"].scene


@pytest.mark.parametrize("rtol", [1e-2, 1e-4])
def test_the_cross_section_meets_rtol_against_the_rz_model(rtol):
    """True error against the (r, z) model's reference (three grids of the 2-D solver)
    within rtol, bounded by the planned result's estimate, and the proof holds."""
    ref = cells.reference("cell_ktgf")
    assert ref.error.value <= 0.1 * rtol
    planned = granpde.plan(CELL, rtol).solve()
    assert planned.met
    assert planned.plan.decision("dimension").choice.startswith("1-D")
    assert planned.proofs["dimension"].residual <= dimension.ROUND_OFF
    true = difference(Profiles.of(planned.solution), ref.profiles)
    assert true.value <= rtol
    assert true.value <= planned.error.value + ref.error.value
    assert planned.to_dict()["scene"]["kind"] == "couette_depth"


def test_the_cross_section_is_the_radial_cell_of_the_same_data():
    section = dimension.cross_section(CELL, cells=64)
    assert section.pressure == CELL.p_top
    assert section.fill is None
    assert math.isclose(section.wall_speed, 1.0)
    assert section.outer_speed == 0.0
    assert not section.centrifugal
    assert (section.r_inner, section.r_outer, section.diameter) == (0.05, 0.07, 2e-3)


RZ = dict(r_inner=0.05, r_outer=0.07, height=0.01, omega=20.0, diameter=2e-3,
          density=2500.0, p_top=200.0, gravity=0.0, bottom=CellWall("frictionless"))


@pytest.mark.parametrize(("scene", "needle"), [
    (couette_depth(models.ktgf(), **RZ | {"gravity": 9.81}), "rho_s nu g H / p_top = 0.5"),
    (couette_depth(models.ktgf(), **RZ | {"bottom": CellWall()}), "bottom is not frictionless"),
    (couette_depth(models.ktgf(), **RZ | {"bottom": CellWall("frictionless", "fixed",
                                                              value=1e-3)}),
     "bottom is not frictionless and adiabatic"),
    (couette_depth(models.mu_i(), **RZ), "the mu_i family"),
    (split_bottom(models.ktgf(), r_inner=0.065, p_top=200.0, gravity=0.0),
     "the bottom is not frictionless"),
    (CELL.with_(patches=(Patch("inner", 0.0, 0.004, 20.0, name="low"),
                         Patch("inner", 0.004, 0.01, 10.0, name="high"), *CELL.patches[1:])),
     "inner cylinder's patches differ"),
    (split_bottom(models.ktgf(), r_inner=0.0, p_top=200.0, gravity=0.0),
     "full cylinder"),
])
def test_every_obstacle_to_the_reduction_is_named(scene, needle):
    assert needle in "; ".join(dimension.dependence(scene))
    with pytest.raises(ValueError, match="not uniform in z") as err:
        dimension.rule(scene)
    assert needle in str(err.value)
    if scene.model.is_kinetic:  # planned in (r, z) instead
        assert granpde.plan(scene, 1e-3).decisions[0].choice == "2-D (r, z)"
    else:
        with pytest.raises(ValueError, match="only where it is uniform in z"):
            granpde.plan(scene, 1e-3)


def test_patches_that_agree_are_one_wall():
    patches = (Patch("inner", 0.0, 0.004, 20.0, name="low"),
               Patch("inner", 0.004, 0.01, 20.0, name="high"), *CELL.patches[1:])
    assert dimension.obstacles(CELL.with_(patches=patches)) == []


@pytest.mark.parametrize("changes", [{"gravity": 9.81}, {"bottom": CellWall()}])
def test_the_proof_fails_where_the_cell_is_not_uniform(changes):
    """The radial solution extruded into a cell with weight or a rough floor: the (r, z)
    model's z-fluxes or its pressure are far from it."""
    sol = solve_couette(dimension.cross_section(CELL, cells=32))
    bad = couette_depth(models.ktgf(), **RZ | changes)
    proof = dimension.prove(bad, sol)
    assert not proof.linear
    assert proof.residual > 1e-3
    assert dimension.prove(CELL, sol).residual <= dimension.ROUND_OFF
