r"""The dimension of an (r, z) cell: solved as its radial cross-section where uniform in z.

An (r, z) cell of :mod:`granpde.scenes.cylinder` is uniform in z when nothing in it
depends on z: no gravity (the weight would raise the pressure with depth by
:math:`\Pi_g = \rho_s\bar\nu g H/p_{top}`), a floor and a lid that are frictionless and
adiabatic (a floor that grips, or one that exchanges heat, makes a layer next to it), and
one angular velocity and one wall condition along each cylinder. Then every layer is the
radial Couette cell under the lid pressure (:func:`cross_section`), and the planner solves
that 1-D cell (for the kinetic families; the (r, z) mu(I) cell's viscosity is regularised,
the radial mu(I) solution exact: not the same problem). The reduction is exact in the
continuum; :func:`prove` checks it on the discrete (r, z) model at the 1-D solution, which
it extrudes along z: the fluxes of momentum and heat through every z-face and of solids
between layers must vanish and the (r, z) pressure must be the radial one, so that the
(r, z) rates are the radial kernel's (held to 1e-12 in ``tests/twod``).
"""

from __future__ import annotations

import numpy as np

from ..scenes.couette import Couette, Wall
from ..scenes.cylinder import Cylinder
from .errors import ZERO, Error
from .groups import Decision, reference_fraction
from .proof import Proof

#: cells along z of the (r, z) grid the proof evaluates (z-uniform: any number shows it)
PROOF_LAYERS = 4
#: a z-flux (of momentum, heat) or a pressure difference this far below its scale is
#: round-off: the (r, z) model is uniform in z at the extruded solution
ROUND_OFF = 1e-12
#: the relative gravity number: the weight's pressure change over the depth against the lid
GRAVITY_GROUP = "rho_s nu g H / p_top"


def _one_condition(scene: Cylinder, side: str) -> tuple[float, Wall] | None:
    """The angular velocity and the wall of ``side`` if its patches share them."""
    parts = [p for p in scene.patches if p.side == side]
    if len({(p.omega, p.wall) for p in parts}) != 1:
        return None
    return parts[0].omega, parts[0].wall


def _radial_wall(wall) -> Wall:
    return Wall(wall.slip, wall.temperature, wall.specularity, wall.wall_restitution,
                wall.value)


def obstacles(scene: Cylinder) -> list[str]:
    """What makes ``scene`` depend on z, or stops its cross-section being a radial cell
    (gravity aside: :func:`gravity_number`); empty where it is uniform in z."""
    out = []
    if not scene.model.is_kinetic:
        out.append(f"the {scene.model.family} family (only the kinetic families' (r, z) "
                   "cells are the radial cell in the limit)")
    if scene.axis:
        out.append("a full cylinder (r_inner = 0) has no radial Couette cell")
    for side in ("bottom", "top"):
        walls = [p for p in scene.patches if p.side == side]
        if any(p.wall.slip != "frictionless" or p.wall.temperature != "adiabatic"
               for p in walls):
            out.append(f"the {side} is not frictionless and adiabatic")
    for side in ("inner", "outer"):
        if scene.axis and side == "inner":
            continue
        cond = _one_condition(scene, side)
        if cond is None:
            out.append(f"the {side} cylinder's patches differ (speed or wall) along z")
        elif cond[1].slip == "frictionless":
            out.append(f"the {side} cylinder is frictionless")
    return out


def cross_section(scene: Cylinder, cells: int = 128) -> Couette:
    """The radial Couette cell of every layer of ``scene`` (which must have no
    :func:`obstacles`): the same material, radii, walls and speeds, confined by the lid
    pressure, no centrifugal term (the (r, z) model has none)."""
    (w_in, inner), (w_out, outer) = (_one_condition(scene, s) for s in ("inner", "outer"))
    return Couette(scene.model, scene.r_inner, scene.r_outer, w_in * scene.r_inner,
                   scene.diameter, scene.density, pressure=scene.p_top,
                   inner=_radial_wall(inner), outer=_radial_wall(outer),
                   outer_speed=w_out * scene.r_outer, cells=cells,
                   radial_mobility=scene.radial_mobility)


def gravity_number(scene: Cylinder, section: Couette) -> float:
    """:math:`\\Pi_g = \\rho_s\\bar\\nu g H/p_{top}` at the cross-section's reference
    fraction."""
    nu = reference_fraction(section)
    return scene.density * nu * scene.gravity * scene.height / scene.p_top


def dependence(scene: Cylinder) -> list[str]:
    """Everything that stops ``scene`` being solved as its radial cross-section: the
    :func:`obstacles` and gravity; empty where it is uniform in z."""
    found = obstacles(scene)
    if not found and scene.gravity > 0:
        found.append(f"gravity g = {scene.gravity:g} m/s^2: {GRAVITY_GROUP} = "
                     f"{gravity_number(scene, cross_section(scene)):.2g} (the pressure "
                     "grows with depth)")
    elif scene.gravity > 0:
        found.append(f"gravity g = {scene.gravity:g} m/s^2")
    return found


def rule(scene: Cylinder) -> tuple[Decision, Couette]:
    """The dimension decision of ``scene`` and the 1-D cell to plan; a ValueError that
    names every obstacle where the cell is not uniform in z (planned in (r, z) instead:
    :mod:`~granpde.planner.twod`)."""
    found = dependence(scene)
    if found:
        msg = ("the cell is not uniform in z (no gravity, a frictionless adiabatic floor "
               "and lid, one speed and wall per cylinder); here: " + "; ".join(found))
        raise ValueError(msg)
    section = cross_section(scene)
    reason = ("no gravity, a frictionless adiabatic floor and lid, one speed and wall per "
              "cylinder: every layer is the radial cell under the lid pressure "
              f"(checked on the (r, z) model after the solve; {scene.cells_r} x "
              f"{scene.cells_z} cells of the scene not used)")
    return Decision("dimension", "1-D (radial cross-section)", GRAVITY_GROUP, 0.0, 0.0,
                    reason), section


def describe(scene: Cylinder) -> dict:
    """The scene's record for a JSON result: without gravity its lid numbers are
    infinite (no Froude number), recorded as null."""
    out = scene.describe()
    out["lid"] = {k: v if np.isfinite(v) else None for k, v in out["lid"].items()}
    return out


def prove(scene: Cylinder, sol) -> Proof:
    """The (r, z) model of ``scene`` at the 1-D solution ``sol`` extruded along z: its
    largest z-face flux of momentum and heat relative to the r-face ones, its solids flux
    between layers relative to that through the lid, and its pressure against the radial
    one (``residual``: the largest of these; the reduction's error is zero where it is
    round-off, unknown otherwise)."""
    from ..pdes.cylinder import CylinderPDE

    data = np.asarray(sol.result.data)
    cells = sol.scene.cells
    pde = CylinderPDE(scene.with_(cells_r=cells, cells_z=PROOF_LAYERS))
    layered = np.repeat(data[:, :, None], PROOF_LAYERS, axis=2).reshape(data.shape[0], -1)
    f = pde.fluxes(layered)
    stress_r = np.max(np.abs(f["r"]["torque"])) / sol.scene.r_inner**2  # r^2 tau -> tau
    solids = np.abs(f["z"]["solids_flux"])
    parts = [np.max(np.abs(f["z"]["stress"])) / max(stress_r, 1e-300),
             np.max(np.abs(f["z"]["heat_flux"]))
             / max(np.max(np.abs(f["r"]["heat_flux"])), 1e-300),
             # between layers against through the lid (which carries the radial cell's
             # own pressure error): the weight drives a flux between identical layers
             np.max(solids[:, 1:-1]) / max(np.max(solids), 1e-300),
             np.max(np.abs(f["pressure"] / np.asarray(sol.pressure)[:, None] - 1.0))]
    worst = float(max(parts))
    if not np.isfinite(worst):
        return Proof(worst, Error(np.inf, np.inf, "residual"), False, False)
    if worst <= ROUND_OFF:
        return Proof(worst, ZERO, False)
    return Proof(worst, Error(np.inf, np.inf, "z-flux"), False, False)
