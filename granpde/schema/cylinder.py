"""The (r, z) scene kinds of the scene files: ``couette_depth``, ``split_bottom`` and ``bowl``
(:mod:`granpde.scenes.cylinder`), their sections declared once."""

from __future__ import annotations

import inspect
from dataclasses import replace

from .. import models
from .._checks import MAX_ITER, MAX_TOL, MIN_TOL
from ..planner.errors import RTOL_RANGE
from ..scenes.couette import MAX_RADIUS, MAX_SPEED, TEMPERATURE_CONDITIONS
from ..scenes.cylinder import FLUIDITY_CONDITIONS, MIN_CELLS, CellWall
from ..solvers.steady import solve_steady
from .types import (
    BOOLEAN,
    FRACTION,
    INTEGER,
    NONNEGATIVE,
    NUMBER,
    POSITIVE,
    STRING,
    Key,
    Kind,
    Range,
    Section,
)

KINETIC = models.KINETIC_FAMILIES
#: the families without a granular temperature: their walls stick or slip freely
VISCOUS = ("mu_i", "newtonian")
#: the families with a fluidity field
FLUIDITY = ("nonlocal",)
#: the families of the (r, z) cells
FAMILIES = (*KINETIC, *VISCOUS, *FLUIDITY)
#: most cells along r or z of a scene file
MAX_CELLS_2D = 1024
_RESTITUTION = inspect.signature(models.ktgf).parameters["restitution"].default


def _geometry(split: bool) -> Section:
    keys = [
        Key("r_inner", NUMBER, "radius of the inner cylinder (0: a full cylinder, its axis "
            "free)", "m", range=Range(0.0, MAX_RADIUS), example=0.06),
        Key("r_outer", NUMBER, "radius of the outer cylinder (> r_inner)", "m",
            range=Range(0.0, MAX_RADIUS, low_open=True), example=0.08),
        Key("height", NUMBER, "depth of the material, floor to lid", "m",
            range=Range(0.0, MAX_RADIUS, low_open=True), example=0.015),
    ]
    if split:
        keys.append(Key("r_split", NUMBER, "radius of the split in the floor (between "
                        "r_inner and r_outer)", "m", range=POSITIVE, example=0.07))
    names = tuple(k.name for k in keys)
    return Section("geometry", tuple(keys), "the cell: an annulus or a full cylinder with "
                   "depth", required=True, required_keys=names)


def _bowl_geometry() -> Section:
    """[geometry] of a bowl: the cell's and the disc's radius."""
    cell = _geometry(False)
    disc = Key("r_disc", NUMBER, "radius of the turning disc in the floor (r_inner < r_disc "
               "<= r_outer; r_outer: the whole floor turns)", "m",
               range=Range(0.0, MAX_RADIUS, low_open=True), example=0.07)
    return replace(cell, keys=(*cell.keys, disc), required_keys=(*cell.required_keys,
                                                                   "r_disc"))


def _drive(part: str) -> Section:
    return Section("drive", (
        Key("omega", NUMBER, f"angular velocity of {part}", "rad/s",
            range=Range(-MAX_SPEED, MAX_SPEED), example=0.5),
    ), "the turning walls", required=True, required_keys=("omega",))


GRAVITY = Section("gravity", (
    Key("g", NUMBER, "gravity along -z (0 allowed)", "m/s^2", default=9.81,
        range=NONNEGATIVE),
), "the body force")

TOP = Section("top", (
    Key("pressure", NUMBER, "pressure carried by the flat lid (default 0.1 phi rho_s g d)",
        "Pa", range=NONNEGATIVE, example=1.5),
), "the lid standing in for the free surface")

MATERIAL = Section("material", (
    Key("diameter", NUMBER, "grain diameter d", "m", range=POSITIVE, example=1e-3),
    Key("density", NUMBER, "grain (solid) density rho_s", "kg/m^3", range=POSITIVE,
        example=2450.0),
    Key("restitution", NUMBER, "coefficient of restitution e of grain collisions",
        default=_RESTITUTION, range=FRACTION, families=KINETIC),
    Key("fraction", NUMBER, "solids fraction of the hydrostatic pressure (default nu_max)",
        range=Range(0.0, models.NU_MAX_BOUND, low_open=True), families=VISCOUS,
        example=0.62),
), "the grains", required=True, required_keys=("diameter", "density"))


def _wall(side: str) -> Section:
    jj = (("slip", ("johnson_jackson",)), ("temperature", ("johnson_jackson",)))
    return Section(f"walls.{side}", (
        Key("slip", STRING, "no slip, Johnson-Jackson partial slip or frictionless (zero "
            "shear stress)", choices=CellWall.SLIPS, families=KINETIC),
        Key("frictionless", BOOLEAN, "zero shear stress (false: no slip)",
            families=(*VISCOUS, *FLUIDITY), example=True),
        Key("fluidity", STRING, "fluidity condition: zero flux (default) or the local "
            "fluidity at the wall; given alone it keeps the side's default slip",
            choices=FLUIDITY_CONDITIONS, families=FLUIDITY, example="local"),
        Key("temperature", STRING, "granular-temperature condition (kinetic families)",
            choices=TEMPERATURE_CONDITIONS, families=KINETIC),
        Key("specularity", NUMBER, "Johnson-Jackson specularity coefficient", default=0.5,
            range=FRACTION, families=KINETIC, when=jj),
        Key("wall_restitution", NUMBER, "particle-wall restitution", default=0.9,
            range=FRACTION, families=KINETIC, when=jj),
        Key("value", NUMBER, "the fixed wall temperature", "m^2/s^2", range=POSITIVE,
            families=KINETIC, when=(("temperature", ("fixed",)),), example=1e-3),
    ), f"conditions of the {side} patch (default: no slip and adiabatic; the floor of a "
        "couette_depth cell frictionless, the top a frictionless lid)")


NUMERICS = Section("numerics", (
    Key("cells_r", INTEGER, "cells along r", default=32, range=Range(MIN_CELLS, MAX_CELLS_2D)),
    Key("cells_z", INTEGER, "cells along z", default=32, range=Range(MIN_CELLS, MAX_CELLS_2D)),
    Key("tol", NUMBER, "steady residual threshold (max |rate| x time scale)", default=1e-10,
        range=Range(MIN_TOL, MAX_TOL)),
    Key("max_iter", INTEGER, "most pseudo-time steps per solve",
        default=solve_steady.__kwdefaults__["max_iter"], range=Range(1, MAX_ITER)),
    Key("shear_rate_reg", NUMBER, "regularisation of the mu(I) viscosity, the nonlocal "
        "flow rule's fluidity floor (default 1e-3 of the drive's shear rate)", "1/s",
        range=POSITIVE, families=("mu_i", *FLUIDITY), example=1e-3),
    Key("radial_mobility", NUMBER, "scale of the solids' column flux (pseudo-time only)",
        default=1.0, range=POSITIVE, families=KINETIC),
    Key("rtol", NUMBER, "planned solve of a cell uniform in z (no gravity, frictionless "
        "adiabatic floor and lid): solved as its radial cross-section for this relative "
        "tolerance (the planner's order and cells)", range=Range(*RTOL_RANGE),
        families=KINETIC, example=1e-4),
), "grids and steady solver")

_WALLS = tuple(_wall(side) for side in ("inner", "outer", "bottom", "top"))
#: a bowl is never uniform in z: no planned solve
_BOWL_NUMERICS = replace(NUMERICS, keys=tuple(k for k in NUMERICS.keys if k.name != "rtol"))
KINDS = (
    Kind("couette_depth", "an annular Couette cell with depth under gravity, the inner "
         "cylinder turning (Henann and Kamrin's cell by default)",
         (_geometry(False), _drive("the inner cylinder"), GRAVITY, TOP, MATERIAL, *_WALLS,
          NUMERICS), "couette_depth_mu_i.toml", FAMILIES),
    Kind("split_bottom", "a split-bottom cell: the outer cylinder and the bottom ring beyond "
         "r_split turning", (_geometry(True), _drive("the outer cylinder and ring"),
                             GRAVITY, TOP, MATERIAL, *_WALLS, NUMERICS),
         "split_bottom_newtonian.toml", FAMILIES),
    Kind("bowl", "a disc-impeller bowl: a disc of radius r_disc in the floor turning, the "
         "floor ring, the cylinders and the lid at rest",
         (_bowl_geometry(), _drive("the disc"), GRAVITY, TOP, MATERIAL, *_WALLS,
          _BOWL_NUMERICS), "bowl_mu_i.toml", FAMILIES),
)
