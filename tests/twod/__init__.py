"""Tests of the (r, z) cells: scenes shared by the modules (each kernel compiles once per
installation; the scenes differ in numbers and patches only)."""

from __future__ import annotations

from granpde import models
from granpde.scenes.cylinder import CellWall, couette_depth

D, RHO = 2e-3, 2500.0
R_IN, R_OUT, HEIGHT = 0.05, 0.07, 0.01
JJ = CellWall("johnson_jackson", "johnson_jackson")
HOT = CellWall("no_slip", "fixed", value=1e-3)
SLIP = CellWall("frictionless")


def kinetic_cell(family: str = "ktgf", **changes):
    """A small kinetic cell with depth: inner cylinder at 1 m/s, p_top 200 Pa."""
    options = dict(r_inner=R_IN, r_outer=R_OUT, height=HEIGHT, omega=1.0 / R_IN, diameter=D,
                   density=RHO, p_top=200.0, gravity=9.81, cells_r=16, cells_z=8)
    options.update(changes)
    return couette_depth(models.build(family), **options)
