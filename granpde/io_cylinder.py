"""Scene files of the (r, z) cells: ``kind = "couette_depth"`` or ``"split_bottom"``.

Sections: ``[scene]``, ``[geometry]`` (``r_inner`` (0: a full cylinder), ``r_outer``,
``height``, ``r_split`` for a split bottom), ``[drive]`` (``omega`` [rad/s] of the turning
part), ``[gravity]`` (``g``, default 9.81 m/s^2 along -z), ``[top]`` (``pressure`` [Pa]
on the lid), ``[walls.inner]``, ``[walls.outer]``, ``[walls.bottom]``, ``[walls.top]`` (as
the radial cell's walls, plus ``slip = "frictionless"``), ``[material]`` (``diameter``,
``density``, ``restitution``, ``fraction`` of the hydrostatic pressure), ``[model]`` (any
family, ``newtonian`` with ``viscosity`` [Pa s]) and ``[numerics]`` (``cells_r``,
``cells_z``, ``tol``, ``max_iter``, ``shear_rate_reg``, ``radial_mobility``).
"""

from __future__ import annotations

from .io import WALL_KEYS, SceneError, check_keys, model_from_table
from .scenes.cylinder import KINDS, CellWall, Cylinder

SECTIONS = {"scene", "geometry", "drive", "gravity", "top", "walls", "material", "model",
            "numerics"}
REQUIRED = {"scene", "geometry", "drive", "material", "model"}
NUMERICS = {"cells_r", "cells_z", "tol", "max_iter", "shear_rate_reg", "radial_mobility"}
SOLVER_OPTIONS = ("tol", "max_iter")
#: the kinds of :data:`granpde.scenes.cylinder.KINDS` that read a split radius
SPLIT = {"split_bottom"}


def _wall_options(kind: str, walls: dict) -> dict:
    """Builder keywords for the ``[walls.*]`` tables of a kind."""
    out = {}
    for side in ("inner", "outer", "bottom", "top"):
        if side not in walls:
            continue
        wall = CellWall(**check_keys(f"walls.{side}", walls[side], WALL_KEYS))
        if kind == "split_bottom" and side != "top":
            if "wall" in out and out["wall"] != wall:
                msg = ("a split_bottom scene has one wall condition for its cylinders and "
                       "floor: give the same [walls.inner], [walls.outer], [walls.bottom]")
                raise SceneError(msg)
            out["wall"] = wall
        else:
            out[side] = wall
    return out


def cylinder_from_dict(data: dict) -> tuple[Cylinder, dict]:
    """Scene and steady-solver options of an (r, z) scene file."""
    check_keys("top level", data, SECTIONS, REQUIRED)
    kind = data["scene"]["kind"]
    if kind not in KINDS:
        msg = f"unknown (r, z) scene kind {kind!r}; known: {', '.join(KINDS)}"
        raise SceneError(msg)
    allowed = {"r_inner", "r_outer", "height"} | ({"r_split"} if kind in SPLIT else set())
    if kind not in SPLIT and "r_split" in data["geometry"]:
        msg = f"r_split is for a split bottom; a {kind} scene has a whole floor"
        raise SceneError(msg)
    geom = check_keys("geometry", data["geometry"], allowed, allowed)
    drive = check_keys("drive", data["drive"], {"omega"}, {"omega"})
    gravity = check_keys("gravity", data.get("gravity", {}), {"g"})
    top = check_keys("top", data.get("top", {}), {"pressure"})
    material = check_keys("material", data["material"],
                          {"diameter", "density", "restitution", "fraction"},
                          {"diameter", "density"})
    walls = check_keys("walls", data.get("walls", {}), {"inner", "outer", "bottom", "top"})
    numerics = check_keys("numerics", data.get("numerics", {}), NUMERICS)
    model = model_from_table(data["model"], material)
    options = {**geom, **_wall_options(kind, walls), "omega": drive["omega"],
               "diameter": material["diameter"], "density": material["density"],
               "gravity": gravity.get("g", 9.81), "p_top": top.get("pressure")}
    if "fraction" in material:
        options["fraction"] = material["fraction"]
    options.update({k: v for k, v in numerics.items() if k not in SOLVER_OPTIONS})
    try:
        scene = KINDS[kind](model, **options)
    except TypeError as err:  # a wrong type of number reaches a comparison
        raise SceneError(f"bad value in the {kind} scene: {err}") from None
    return scene, {k: numerics[k] for k in SOLVER_OPTIONS if k in numerics}
